"""The scripted policy's demonstrations, recorded as the agent would observe them.

They feed π_safe of the KL penalty (eq. 8; its state and action only) and
the warm start (common/warm_start.py: observations, actions and the
discounted return from each step, for the value function), and seed an
off-policy learner's replay buffer.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from policies.agents.common.context import DEFAULT_VIEW, View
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
                   kl_weight: float | None = None, view: View = DEFAULT_VIEW) -> Demonstrations:
    """The scripted policy's safe steps over `episodes` episodes on run seeds seed + 50000 + i (belief,
    kl_weight, view: see agent_env); returns discounted by `gamma`."""
    env = agent_env(scenario, config, belief, kl_weight, view)
    scripted = baseline(scenario, config)
    kept = []
    try:
        for episode in tqdm(range(episodes), desc="demonstrations", unit="episode", leave=False):
            run_seed = seed + 50_000 + episode
            scripted.reset(run_seed)
            obs, _ = env.reset(options={"run_seed": run_seed})
            steps, done = [], False
            while not done:
                cosim = env.unwrapped
                action = cosim.controller.to_action(scripted.act(cosim.last_observation))
                next_obs, reward, terminated, truncated, info = env.step(action)
                steps.append((obs, action, reward, next_obs, terminated, env.task.safe(reward, info)))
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
