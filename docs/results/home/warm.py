"""A cloned-first home plan (home-warm-local, home-warm-slow-local, home-warm-long-local,
home-warm-dagger-local): each agent's clone (after DAgger's rounds, if any) against what PPO made of it.
Prints the table of docs/results.md ("Cloned first") and draws docs/results/home/warm/PLAN.png.

    python docs/results/home/warm.py OUT

OUT is the plan's folder after `twin experiment run configs/experiments/PLAN.toml --out OUT`.
Every run's checkpoint at 512 decisions is its clone: saved before PPO's first update, with no automaton
state yet (the automaton is first built after 2 updates). Each clone plays the plan's evaluation (25
episodes from seed 100,000 at its run's sparsity; policies.experiments.home.play), two at a time; the
cells are kept in warm/PLAN/ beside this script, and only missing ones are played again. The trained agents'
cells are the plan's own evaluations (OUT/evaluations), the scripted and random robots' too.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import matplotlib
import numpy as np

from policies.agents.common.automaton import CounterexampleAutomaton
from policies.agents.store import AUTOMATON_FILE, AgentInfo
from policies.experiments import plan as plans
from policies.experiments.home import (
    BASELINES,
    SPARSITIES,
    cell_of,
    evaluations_folder,
    method_of,
    percent,
    play,
    sparsity_of,
)

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
CLONE = 512  # decisions at the first checkpoint: the first rollout, before any update
LEFT_BEHIND = {"checkpoints", "monitor", "tb", "model.zip", "progress.json"}


def clone_folder(run: Path, into: Path) -> Path:
    """An agent folder of the run's clone: the run's files, the 512-decision checkpoint as its model, and an
    automaton with no states (the one it acted with then)."""
    if into.exists():
        shutil.rmtree(into)
    into.mkdir(parents=True)
    for item in run.iterdir():
        if item.name not in LEFT_BEHIND:
            (shutil.copytree if item.is_dir() else shutil.copy)(item, into / item.name)
    shutil.copy(run / "checkpoints" / f"model_{CLONE}_steps.zip", into / "model.zip")
    info = AgentInfo.load(run)
    if info.automaton:
        CounterexampleAutomaton.emptied(run / AUTOMATON_FILE).save(into / AUTOMATON_FILE)
    return into


def play_clones(plan, out: Path) -> None:
    kept = HERE / "warm" / plan.name
    kept.mkdir(parents=True, exist_ok=True)
    todo = [(run, kept / f"{run.name}.json") for run in plan.runs() if not (kept / f"{run.name}.json").exists()]
    with ProcessPoolExecutor(2) as pool:
        jobs = [pool.submit(play, str(clone_folder(out / "runs" / run.name, out / "clones" / run.name)), None, None,
                            plan.evaluation["episodes"], sparsity_of(run), str(path), CLONE) for run, path in todo]
        for job in jobs:
            print(f"played {Path(job.result()).name}", file=sys.stderr)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("out", type=Path, help="the plan's folder")
    args = parser.parse_args()
    plan = plans.load(args.out / "plan.toml")
    levels = [level for level in SPARSITIES if level in plan.conditions["sparsity"]]
    play_clones(plan, args.out)
    summaries = lambda path: json.loads(path.read_text())["summaries"]  # noqa: E731
    rows: dict[str, dict[str, list]] = {}
    for run in plan.runs():
        clone = f"the clone after {run.train['dagger_rounds']} DAgger rounds" if run.train.get("dagger_rounds") \
            else "the clone"
        for label, path in ((f"{method_of(run)}, {clone}", HERE / "warm" / plan.name / f"{run.name}.json"),
                            (f"{method_of(run)}, after {run.steps:,} decisions",
                             evaluations_folder(args.out) / f"{run.name}.json")):
            rows.setdefault(label, {}).setdefault(sparsity_of(run), []).append(summaries(path))
    for policy in BASELINES:
        rows[policy] = {level: [summaries(evaluations_folder(args.out) / f"{policy}-sparsity={level}.json")]
                        for level in levels}
    cells = {label: {level: cell_of(groups) for level, groups in by_level.items()} for label, by_level in rows.items()}
    (HERE / "warm" / f"{plan.name}.json").write_text(json.dumps(cells, indent=1) + "\n")
    print("| method | " + " | ".join(levels) + " |\n|---|" + "---|" * len(levels))
    for label, by_level in cells.items():
        print(f"| {label} | " + " | ".join(
            f"{percent(c['completion'])} ({', '.join(f'{100 * s:.0f}' for s in c['completion_by_seed'])})"
            for c in (by_level[level] for level in levels)) + " |")
    figure, ax = plt.subplots(figsize=(7.5, 4))
    width = 0.8 / len(cells)
    for i, (label, by_level) in enumerate(cells.items()):
        means = np.array([100 * by_level[level]["completion"]["mean"] for level in levels])
        low = np.array([100 * max(0.0, by_level[level]["completion"]["ci"][0]) for level in levels])
        high = np.array([100 * min(1.0, by_level[level]["completion"]["ci"][1]) for level in levels])
        ax.bar(np.arange(len(levels)) + (i - len(cells) / 2 + 0.5) * width, means, width,
               yerr=[means - low, high - means], capsize=2, label=label)
    ax.axhline(78.14, color="grey", linestyle=":", label="the study at heavy sparsity: 78.14 %")
    ax.set_xticks(range(len(levels)), levels)
    ax.set_ylabel("task completion per episode (%, 95 % CI)")
    ax.set_title(f"{plan.name}: cloned from the scripted robot, then PPO", fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1, 1))
    figure.tight_layout()
    figure.savefig(HERE / "warm" / f"{plan.name}.png", dpi=120)
    print(f"wrote {HERE / 'warm' / plan.name}.png", file=sys.stderr)


if __name__ == "__main__":
    main()
