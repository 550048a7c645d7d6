"""The demonstrator itself closed loop, for comparison with `twin eval`, on the seeds `twin eval` uses (a
run's seed, as `twin run --seed` takes it): its sounds from the FMU's ground truth
(twin.scenarios.hallway.demonstrator), the scripted baseline's motion, as `twin record` drives it. (A
reward's own argmax sound, the other reference, is a policy: `twin eval --policy REWARD_DIR`.)

    python -m policies.agents.dqn.reference CONFIG.toml --episodes N --seed S --json FILE
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Callable

from policies.agents.evaluate import SKIP, _interval, aggregate
from policies.scripted.hallway import HallwayBaseline
from twin import scenarios
from twin.scenarios.hallway.demonstrator import Demonstrator


def demonstrator_sounds(config) -> Callable[[object], int]:
    """The demonstrator's sound at each step of one episode (env -> sound)."""
    demonstrator = Demonstrator.of(config)
    return lambda env: demonstrator.label(env.master.outputs["user"], env.master.outputs["world"])


def summaries(config, seeds: list[int]) -> list[dict]:
    """The run summaries of one episode a seed, the demonstrator's sound, the baseline's motion."""
    from twin.scenarios.hallway.env import HallwayEnv

    env = HallwayEnv(config=config)
    runs = []
    for seed in seeds:
        env.reset(options={"run_seed": seed})
        sound_of, navigator = demonstrator_sounds(config), HallwayBaseline(config)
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
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    config = scenarios.get("hallway").configure(args.config)
    seeds = [args.seed + n for n in range(args.episodes)]
    runs = summaries(config, seeds)
    result = {"policy": "demonstrator", "seeds": seeds,
              "mean": aggregate(runs), "ci95": _interval([{k: v for k, v in r.items() if k not in SKIP} for r in runs]),
              "runs": runs}
    text = json.dumps(result, indent=2) + "\n"
    if args.json:
        Path(args.json).write_text(text)
    print(json.dumps({"mean": result["mean"], "ci95": result["ci95"]}, indent=1))


if __name__ == "__main__":
    main()
