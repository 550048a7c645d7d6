"""The scripted policy's demonstrations, recorded as the agent would observe them.

They feed π_safe of the KL penalty (eq. 8; its state and action only) and
the warm start (common/warm_start.py: observations, actions and the
discounted return from each step, for the value function), and seed an
off-policy learner's replay buffer.

With a driver (an agent), the agent drives and the scripted policy labels
each state it visits with the decision it would have made there: DAgger's
data aggregation (Ross, Gordon & Bagnell 2011, Algorithm 3.1, with β = 0
after the first round). A clone errs, its errors take it to states no
demonstration shows, and the labels there teach it the way back.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from policies.agents.common.context import DEFAULT_VIEW, View
from policies.agents.common.inference import act
from policies.agents.common.view import agent_env
from policies.scripted import baseline
from twin.errors import TwinError


@dataclass
class Demonstrations:
    """The scripted policy's safe steps (those that drew no negative feedback): observations and next
    observations (dicts of stacked arrays), actions, rewards, episode ends (terminations), and the
    discounted return from each step to its episode's end."""

    observations: dict[str, np.ndarray]
    actions: np.ndarray
    rewards: np.ndarray
    next_observations: dict[str, np.ndarray]
    ends: np.ndarray
    returns: np.ndarray

    def __add__(self, other: "Demonstrations") -> "Demonstrations":
        def joined(a, b):
            if isinstance(a, dict):
                return {key: np.concatenate([a[key], b[key]]) for key in a}
            return np.concatenate([a, b])

        return Demonstrations(*(joined(getattr(self, f), getattr(other, f)) for f in (
            "observations", "actions", "rewards", "next_observations", "ends", "returns")))

    def seed_replay_buffer(self, buffer) -> None:
        """Puts the steps into an off-policy learner's replay buffer, as many at a time as it has envs."""
        n = buffer.n_envs
        for i in range(0, len(self.actions) - n + 1, n):
            rows = slice(i, i + n)
            buffer.add({k: v[rows] for k, v in self.observations.items()},
                       {k: v[rows] for k, v in self.next_observations.items()},
                       self.actions[rows], self.rewards[rows], self.ends[rows], [{}] * n)


def discounted_returns(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """G_t = r_t + γ G_{t+1} over one episode (nothing after its last step)."""
    returns = np.zeros(len(rewards))
    following = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        following = returns[t] = rewards[t] + gamma * following
    return returns


def demonstrations(scenario: str, config, episodes: int, seed: int, gamma: float, belief: Path | None = None,
                   kl_weight: float | None = None, view: View = DEFAULT_VIEW, driver=None,
                   first_episode: int = 0) -> Demonstrations:
    """The scripted policy's safe steps over `episodes` episodes on run seeds seed + 50000 + first_episode + i
    (belief, kl_weight, view: see agent_env); returns discounted by `gamma`.

    driver: a Stable-Baselines3 model that drives instead, deterministically; then every step is kept, its
    action the scripted policy's label (what it would have decided there), its reward and return the
    driver's; the scripted policy must be one that can label (policies.scripted.can_label)."""
    env = agent_env(scenario, config, belief, kl_weight, view)
    scripted = baseline(scenario, config)
    kept = []
    try:
        for episode in tqdm(range(first_episode, first_episode + episodes), unit="episode", leave=False,
                            desc="demonstrations" if driver is None else "the agent drives, scripted labels"):
            run_seed = seed + 50_000 + episode
            scripted.reset(run_seed)
            obs, _ = env.reset(options={"run_seed": run_seed})
            steps, done = [], False
            while not done:
                cosim = env.unwrapped
                if driver is None:
                    label = action = cosim.controller.to_action(scripted.act(cosim.last_observation))
                else:
                    label = cosim.controller.to_action(scripted.advise(cosim.last_observation))
                    action = act(driver, [obs])[0]
                    scripted.carried_out(cosim.controller.from_action(action))
                next_obs, reward, terminated, truncated, info = env.step(action)
                keep = driver is not None or env.task.safe(reward, info)
                steps.append((obs, label, reward, next_obs, terminated, keep))
                obs, done = next_obs, terminated or truncated
            returns = discounted_returns(np.array([s[2] for s in steps]), gamma)
            kept += [(*step[:5], g) for step, g in zip(steps, returns) if step[5]]
    finally:
        env.close()
    if not kept:
        raise TwinError("the scripted demonstrations had no safe step to clone")
    obs, actions, rewards, next_obs, ends, returns = zip(*kept)

    def stacked(dicts):
        return {key: np.array([d[key] for d in dicts]) for key in dicts[0]}

    return Demonstrations(stacked(obs), np.array(actions), np.array(rewards, dtype=np.float32), stacked(next_obs),
                          np.array(ends), np.array(returns, dtype=np.float32))
