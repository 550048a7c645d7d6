"""A home plan's trained agents against the scripted robot, episode by episode: each run's evaluation
episodes (seeds 100,000 on) and the scripted robot's on the same seeds, at the run's sparsity, paired. Prints
per run the mean difference in task completion (points) with its 95 % t interval's half-width, as
docs/results.md ("Cloned first") quotes it.

    python docs/results/home/paired.py OUT [--at DECISIONS] [--against scripted|clone]

OUT is the plan's folder after `twin experiment run configs/experiments/PLAN.toml --out OUT`. With --at, the
runs' checkpoints at DECISIONS as warm.py played them (warm/PLAN/RUN@DECISIONS.json) instead of the final
agents. --against clone pairs them with each run's own clone as warm.py played it (warm/PLAN/RUN.json):
what PPO changed. An episode in which either robot was asked nothing has no completion rate and drops out of the pairs.
After the runs, a line per cell of several seeds: the mean of its runs' differences with the t interval over
seeds (one value a run), and over episodes (on each evaluation seed, the runs' mean difference).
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


def points(c: dict) -> str:
    """A difference's mean ± its 95 % interval's half-width, in points."""
    half = (c["ci"][1] - c["ci"][0]) / 2 if c["ci"] else float("nan")
    return f"{c['mean']:+.1f} ± {half:.1f}"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("out", type=Path, help="the plan's folder")
    parser.add_argument("--at", type=int, metavar="DECISIONS", help="the checkpoints warm.py --at played")
    parser.add_argument("--against", choices=("scripted", "clone"), default="scripted",
                        help="the scripted robot (default) or each run's clone")
    args = parser.parse_args()
    plan = plans.load(args.out / "plan.toml")
    whom = "the scripted robot" if args.against == "scripted" else "its clone"
    cells: dict[str, list[list[float | None]]] = {}
    for run in plan.runs():
        played = HERE / "warm" / plan.name / f"{run.name}@{args.at}.json" if args.at else \
            evaluations_folder(args.out) / f"{run.name}.json"
        if not played.is_file():
            raise SystemExit(f"paired.py: {played} is missing (warm.py {args.out} --at {args.at} plays it)")
        other = HERE / "warm" / plan.name / f"{run.name}.json" if args.against == "clone" else \
            evaluations_folder(args.out) / f"scripted-sparsity={sparsity_of(run)}.json"
        if not other.is_file():
            raise SystemExit(f"paired.py: {other} is missing (warm.py {args.out} plays it)")
        by_episode = [100 * (a - s) if a is not None and s is not None else None
                      for a, s in zip(rates(played), rates(other))]
        c = mean_ci(by_episode)
        print(f"{run.name}: {points(c)} points from {whom} over {c['n']} paired episodes")
        cells.setdefault(run.name.rpartition("-seed")[0], []).append(by_episode)
    for cell, runs in cells.items():
        if len(runs) > 1:
            seeds = mean_ci([mean_ci(r)["mean"] for r in runs])
            episodes = mean_ci([mean_ci(e)["mean"] for e in zip(*runs) if any(d is not None for d in e)])
            print(f"{cell}, {len(runs)} seeds: {points(seeds)} points from {whom} over seeds, "
                  f"{points(episodes)} over {episodes['n']} episodes (each the seeds' mean)")


if __name__ == "__main__":
    main()
