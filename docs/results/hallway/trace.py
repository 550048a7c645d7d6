"""Where a hallway sound agent misses an event, step by step (docs/results.md, "Where the misses come from").

    python docs/results/hallway/trace.py AGENT SEED [SEED ...]

AGENT: a DQN folder (`twin dqn`) or a reward folder (`twin irl`, played by its argmax). Each SEED is the
run's seed of `twin run --seed` / `twin eval --seed` (the same episode). For every event the agent misses, the
steps of the event where something was played or due: the actor's state, the demonstrator's label (its sound
for the next step), the agent's sound, the reward's argmax, whether the speaker plays, the reward's history
features (s) if it reads any, and the DQN's Q-values.
"""

import sys
from pathlib import Path

import numpy as np

from policies.agents.dqn.sound import DqnSoundPolicy, GreedyRewardPolicy, standardised
from twin import scenarios
from twin.scenarios.hallway.demonstrator import Demonstrator
from twin.scenarios.hallway.env import HallwayEnv
from twin.scenarios.user_behaviour import EVENTS


def q_values(policy, columns):
    import torch

    with torch.no_grad():
        return policy.model.q_net(torch.as_tensor(standardised(policy.reward, columns)[None])).numpy()[0]


def trace(folder: Path, seed: int) -> None:
    cls = scenarios.get("hallway")
    config = cls.configure(str(folder / "config.toml")) if (folder / "config.toml").exists() else cls.config_class()
    policy = DqnSoundPolicy(folder, config) if (folder / "model.zip").exists() else GreedyRewardPolicy(folder, config)
    env = HallwayEnv(config=config)
    env.reset(seed=seed, options={"run_seed": seed})
    policy.reset(seed)
    demonstrator = Demonstrator.of(config)
    rows, done = [], False
    while not done:
        observation = env.last_observation
        columns = policy.reward.features_of(observation.vector, policy.past)
        sound = policy.sound(columns)
        argmax = int(np.argmax(policy.reward.rewards(columns[None])[0]))
        q = q_values(policy, columns) if hasattr(policy, "model") else None
        _, _, terminated, truncated, info = env.step(np.array([sound, policy.baseline.act(observation)["motion"]]))
        user, world = env.master.outputs["user"], env.master.outputs["world"]
        past = " ".join(f"{name} {x:.1f}" for name, x in zip(policy.reward.history,
                                                             columns[len(columns) - len(policy.reward.history):]))
        rows.append((info["tick"], int(user["hallway.event"]), int(info["actor_state"]),
                     demonstrator.label(user, world), sound, argmax, int(world["speaking"]), q, past))
        done = terminated or truncated
    env.close()
    handled = {e: int(user[f"hallway.events_handled_{e}"]) for e in EVENTS}
    presented = {e: int(user[f"hallway.events_presented_{e}"]) for e in EVENTS}
    print(f"seed {seed}: handled {handled} of {presented}")
    for number, event in enumerate(EVENTS, start=1):
        steps = [k for k, row in enumerate(rows) if row[1] == number]
        if handled[event] >= presented[event] or not steps:
            continue
        for tick, _, state, label, sound, argmax, speaking, q, past in rows[steps[0]:steps[-1] + 1]:
            if label or sound or argmax:
                shown = "" if q is None else "  Q " + " ".join(f"{x:+.2f}" for x in q)
                print(f"  {event} t{tick} state {state} label {label} agent {sound} argmax R {argmax} "
                      f"speaking {speaking}{'  ' + past if past else ''}{shown}")


if __name__ == "__main__":
    for seed in sys.argv[2:]:
        trace(Path(sys.argv[1]), int(seed))
