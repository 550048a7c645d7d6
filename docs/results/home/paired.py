"""A home plan's trained agents against the scripted robot, episode by episode: each run's evaluation
episodes (seeds 100,000 on) and the scripted robot's on the same seeds, at the run's sparsity, paired. Prints
per run the mean difference in task completion (points) with its 95 % t interval's half-width, as
docs/results.md ("Cloned first") quotes it.

    python docs/results/home/paired.py OUT [--at DECISIONS] [--against scripted|clone]

OUT is the plan's folder after `twin experiment run configs/experiments/PLAN.toml --out OUT`. With --at, the
runs' checkpoints at DECISIONS as warm.py played them (warm/PLAN/RUN@DECISIONS.json) instead of the final
agents. --against clone pairs them with each run's own clone as warm.py played it (warm/PLAN/RUN.json):
what PPO changed. An episode in which either robot was asked nothing has no completion rate and drops out of the pairs.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from policies.experiments import plan as plans
from policies.experiments.analysis import mean_ci
from policies.experiments.home import episode_rates, evaluations_folder, sparsity_of

HERE = Path(__file__).resolve().parent


def rates(path: Path) -> list[float | None]:
    """Per episode in seed order, tasks completed over requested, or None where none was requested."""
    return [rate[0] if rate else None for rate in
            (episode_rates([summary], None) for summary in json.loads(path.read_text())["summaries"])]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("out", type=Path, help="the plan's folder")
    parser.add_argument("--at", type=int, metavar="DECISIONS", help="the checkpoints warm.py --at played")
    parser.add_argument("--against", choices=("scripted", "clone"), default="scripted",
                        help="the scripted robot (default) or each run's clone")
    args = parser.parse_args()
    plan = plans.load(args.out / "plan.toml")
    for run in plan.runs():
        played = HERE / "warm" / plan.name / f"{run.name}@{args.at}.json" if args.at else \
            evaluations_folder(args.out) / f"{run.name}.json"
        if not played.is_file():
            raise SystemExit(f"paired.py: {played} is missing (warm.py {args.out} --at {args.at} plays it)")
        other = HERE / "warm" / plan.name / f"{run.name}.json" if args.against == "clone" else \
            evaluations_folder(args.out) / f"scripted-sparsity={sparsity_of(run)}.json"
        if not other.is_file():
            raise SystemExit(f"paired.py: {other} is missing (warm.py {args.out} plays it)")
        differences = [100 * (a - s) for a, s in zip(rates(played), rates(other)) if a is not None and s is not None]
        c = mean_ci(differences)
        half = (c["ci"][1] - c["ci"][0]) / 2 if c["ci"] else float("nan")
        whom = "the scripted robot" if args.against == "scripted" else "its clone"
        print(f"{run.name}: {c['mean']:+.1f} ± {half:.1f} points from {whom} over {c['n']} paired episodes")


if __name__ == "__main__":
    main()
