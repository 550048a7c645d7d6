"""A cloned-first home plan (home-warm-local, home-warm-slow-local, home-warm-long-local,
home-warm-dagger-local): each agent's clone (after DAgger's rounds, if any) against what PPO made of it.
Prints the table of docs/results.md ("Cloned first") and draws docs/results/home/warm/PLAN.png.

    python docs/results/home/warm.py OUT [--at DECISIONS ...]

OUT is the plan's folder after `twin experiment run configs/experiments/PLAN.toml --out OUT`.
Every run's checkpoint at 512 decisions is its clone: saved before PPO's first update, with no automaton
state yet (the automaton is first built after 2 updates). Each clone plays the plan's evaluation (25
episodes from seed 100,000 at its run's sparsity; policies.experiments.home.play), two at a time; the
cells are kept in warm/PLAN/ beside this script, and only missing ones are played again. The trained agents'
cells are the plan's own evaluations (OUT/evaluations), the scripted and random robots' too.

--at plays the checkpoints at those decisions as well (cells warm/PLAN/RUN@DECISIONS.json), for the trend
over training, drawn with the clone and the final agents in warm/PLAN-curve.png. A checkpoint plays with
an automaton of no states: the run saves its automaton only at the end (the final automata of
home-warm-dagger-local mask nothing, automaton_off.py, so this is how those agents act as well).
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
from policies.agents.info import AUTOMATON_FILE, AgentInfo
from policies.experiments import plan as plans
from policies.experiments.home import (
    BASELINES,
    SPARSITIES,
    STUDY,
    STUDY_HEAVY_COMPLETION,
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


def agent_copy(run: Path, into: Path, model: Path) -> Path:
    """An agent folder in `into`: the run's files with `model` as its model and an automaton with no states
    (it masks nothing, shapes nothing; the one a clone acted with). automaton_off.py plays these too."""
    if into.exists():
        shutil.rmtree(into)
    into.mkdir(parents=True)
    for item in run.iterdir():
        if item.name not in LEFT_BEHIND:
            (shutil.copytree if item.is_dir() else shutil.copy)(item, into / item.name)
    shutil.copy(model, into / "model.zip")
    if AgentInfo.load(run).automaton:
        CounterexampleAutomaton.emptied(run / AUTOMATON_FILE).save(into / AUTOMATON_FILE)
    return into


def clone_folder(run: Path, into: Path, decisions: int = CLONE) -> Path:
    """An agent folder of the run's checkpoint at `decisions` (default its clone)."""
    checkpoint = run / "checkpoints" / f"model_{decisions}_steps.zip"
    if not checkpoint.is_file():
        sys.exit(f"warm.py: {run.name} has no checkpoint at {decisions:,} decisions ({checkpoint.name})")
    return agent_copy(run, into, checkpoint)


def played_name(run, decisions: int) -> str:
    """A checkpoint's name in warm/PLAN/ and OUT/clones/: the run's own for its clone, RUN@DECISIONS else."""
    return run.name if decisions == CLONE else f"{run.name}@{decisions}"


def cell_file(plan, run, decisions: int) -> Path:
    return HERE / "warm" / plan.name / f"{played_name(run, decisions)}.json"


def play_checkpoints(plan, out: Path, checkpoints: list[int]) -> None:
    (HERE / "warm" / plan.name).mkdir(parents=True, exist_ok=True)
    todo = [(run, n) for n in checkpoints for run in plan.runs() if not cell_file(plan, run, n).exists()]
    folders = [clone_folder(out / "runs" / run.name, out / "clones" / played_name(run, n), n) for run, n in todo]
    with ProcessPoolExecutor(2) as pool:
        jobs = [pool.submit(play, str(folder), None, None, plan.evaluation["episodes"], sparsity_of(run),
                            str(cell_file(plan, run, n)), n) for (run, n), folder in zip(todo, folders)]
        for job in jobs:
            print(f"played {Path(job.result()).name}", file=sys.stderr)


def plot_curve(plan, cells: dict, points: list[tuple[int, str]], path: Path) -> None:
    """Completion (mean and 95 % CI over the seeds' episodes) at each decision count played, of the plan's
    first run's method and sparsity, with the scripted robot's (and at heavy sparsity the study's)."""
    level = sparsity_of(plan.runs()[0])
    x = np.array([n for n, _ in points])
    cs = [cells[label][level]["completion"] for _, label in points]
    mean = np.array([100 * c["mean"] for c in cs])
    low, high = np.array([100 * c["ci"][0] for c in cs]), np.array([100 * c["ci"][1] for c in cs])
    figure, ax = plt.subplots(figsize=(7, 4))
    ax.fill_between(x, low, high, alpha=0.25)
    ax.plot(x, mean, marker="o", label=f"{method_of(plan.runs()[0])}: the clone, then PPO")
    scripted = cells["scripted"][level]["completion"]
    ax.axhline(100 * scripted["mean"], color="green", linestyle="--",
               label=f"scripted robot: {percent(scripted)}")
    if level == "heavy":
        ax.axhline(100 * STUDY_HEAVY_COMPLETION, color="grey", linestyle=":",
                   label=f"the study at heavy sparsity: {STUDY['completion']['heavy']}")
    ax.set_xlabel("PPO decisions (512: the clone, before the first update)")
    ax.set_ylabel("task completion per episode (%, 95 % CI)")
    ax.set_title(f"{plan.name}: over training, {level} sparsity", fontsize=9)
    ax.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    print(f"wrote {path}", file=sys.stderr)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("out", type=Path, help="the plan's folder")
    parser.add_argument("--at", type=int, nargs="+", default=[], metavar="DECISIONS",
                        help="checkpoints to play as well, for the trend over training")
    args = parser.parse_args()
    plan = plans.load(args.out / "plan.toml")
    levels = [level for level in SPARSITIES if level in plan.conditions["sparsity"]]
    at = sorted(set(args.at) - {CLONE})
    play_checkpoints(plan, args.out, [CLONE, *at])
    summaries = lambda path: json.loads(path.read_text())["summaries"]  # noqa: E731
    rows: dict[str, dict[str, list]] = {}
    points: list[tuple[int, str]] = []  # (decisions, row label) of one method, for the curve
    for run in plan.runs():
        clone = f"the clone after {run.train['dagger_rounds']} DAgger rounds" if run.train.get("dagger_rounds") \
            else "the clone"
        played = [(CLONE, f"{method_of(run)}, {clone}", cell_file(plan, run, CLONE))]
        played += [(n, f"{method_of(run)}, checkpoint at {n:,} decisions", cell_file(plan, run, n)) for n in at]
        played += [(run.steps, f"{method_of(run)}, after {run.steps:,} decisions",
                    evaluations_folder(args.out) / f"{run.name}.json")]
        for n, label, path in played:
            rows.setdefault(label, {}).setdefault(sparsity_of(run), []).append(summaries(path))
            if run.name == plan.runs()[0].name:
                points.append((n, label))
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
    ax.axhline(100 * STUDY_HEAVY_COMPLETION, color="grey", linestyle=":",
               label=f"the study at heavy sparsity: {STUDY['completion']['heavy']}")
    ax.set_xticks(range(len(levels)), levels)
    ax.set_ylabel("task completion per episode (%, 95 % CI)")
    ax.set_title(f"{plan.name}: cloned from the scripted robot, then PPO", fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1, 1))
    figure.tight_layout()
    figure.savefig(HERE / "warm" / f"{plan.name}.png", dpi=120)
    print(f"wrote {HERE / 'warm' / plan.name}.png", file=sys.stderr)
    if at:
        plot_curve(plan, cells, points, HERE / "warm" / f"{plan.name}-curve.png")


if __name__ == "__main__":
    main()
