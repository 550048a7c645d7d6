"""Reference policies closed loop, for comparison with `twin eval`, on the seeds `twin eval` uses (a run's
seed, as `twin run --seed` takes it); the scripted baseline moves the robot, as `twin record` drives it:

- the demonstrator itself: its sounds from the FMU's ground truth (twin.scenarios.hallway.demonstrator);
- with --greedy REWARD: a reward's own choice, argmax_a R(s, a) at every step, no learning. It is what a
  learner on that reward would do if its sound did not change what comes next, so it tells whether the
  reward or the learner limits a DQN on it.

    python -m policies.agents.dqn.reference CONFIG.toml --episodes N --seed S [--greedy REWARD] --json FILE
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Callable

import numpy as np

from policies.agents.evaluate import SKIP, _interval, aggregate
from policies.scripted.hallway import HallwayBaseline
from twin import scenarios
from twin.scenarios.hallway.demonstrator import Demonstrator

Sounds = Callable[[object], Callable[[object], int]]  # config -> (env -> this step's sound), one an episode


def demonstrator_sounds(config) -> Callable[[object], int]:
    demonstrator = Demonstrator(config.control_step)
    return lambda env: demonstrator.label(env.master.outputs["user"], env.master.outputs["world"])


def greedy_sounds(reward) -> Sounds:
    """argmax_a R(s, a) of `reward` (a policies.irl.reward.Reward) at every step of an episode."""
    def episode(config) -> Callable[[object], int]:
        past = reward.past(config.control_step)
        return lambda env: int(np.argmax(reward.rewards(reward.features_of(env.last_observation.vector, past)[None])))
    return episode


def summaries(config, seeds: list[int], sounds: Sounds = demonstrator_sounds) -> list[dict]:
    """The run summaries of one episode a seed, the sound from `sounds`, the motion from the baseline."""
    from twin.scenarios.hallway.env import HallwayEnv

    env = HallwayEnv(config=config)
    runs = []
    for seed in seeds:
        env.reset(options={"run_seed": seed})
        sound_of, navigator = sounds(config), HallwayBaseline(config)
        done = False
        while not done:
            sound = sound_of(env)
            motion = navigator.act(env.last_observation)["motion"]
            _, _, terminated, truncated, _ = env.step(env.controller.to_action({"sound": sound, "motion": motion}))
            done = terminated or truncated
        runs.append(env.metrics.summary(env.master))
    env.close()
    return runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--greedy", default=None, metavar="REWARD", help="a reward folder (twin irl --out): its "
                                                                        "argmax sound, not the demonstrator's")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    config = scenarios.get("hallway").configure(args.config)
    seeds = [args.seed + n for n in range(args.episodes)]
    if args.greedy:
        from policies.irl import reward
        from twin.errors import TwinError

        try:
            sounds = greedy_sounds(reward.load(Path(args.greedy)))
        except TwinError as error:
            raise SystemExit(f"reference: {error}") from None
    runs = summaries(config, seeds, sounds if args.greedy else demonstrator_sounds)
    result = {"policy": f"greedy {args.greedy}" if args.greedy else "demonstrator", "seeds": seeds,
              "mean": aggregate(runs), "ci95": _interval([{k: v for k, v in r.items() if k not in SKIP} for r in runs]),
              "runs": runs}
    text = json.dumps(result, indent=2) + "\n"
    if args.json:
        Path(args.json).write_text(text)
    print(json.dumps({"mean": result["mean"], "ci95": result["ci95"]}, indent=1))


if __name__ == "__main__":
    main()
