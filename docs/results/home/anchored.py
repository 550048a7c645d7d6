"""The anchored plans side by side by sparsity: the DAgger clone, PPO held to it by the KL term, the scripted
robot and the study; the rows of docs/results.md's "Issue 14's numbers side by side" that come from them.
Prints the table and draws docs/results/home/anchored.png.

    python docs/results/home/anchored.py

It reads the cells warm.py wrote (warm/PLAN.json) for the three anchored plans (configs/experiments/
home-warm-dagger-anchored-{light-,moderate-,}local.toml); a plan not played yet is left out, so run warm.py
on each plan's folder first.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib
import numpy as np

from policies.experiments.home import STUDY, STUDY_COMPLETION, percent

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent
PLANS = {"light": "home-warm-dagger-anchored-light-local", "moderate": "home-warm-dagger-anchored-moderate-local",
         "heavy": "home-warm-dagger-anchored-local"}
ROWS = {"full, the clone after 2 DAgger rounds": "the DAgger clone",  # warm.py's row -> this table's
        "full, after 40,960 decisions": "PPO held to its clone", "scripted": "scripted"}


def rows() -> dict[str, dict[str, dict]]:
    """This table's row -> sparsity -> warm.py's cell, of the plans played."""
    table: dict[str, dict[str, dict]] = {}
    for level, name in PLANS.items():
        path = HERE / "warm" / f"{name}.json"
        if not path.is_file():
            print(f"anchored.py: {path.name} not there yet (warm.py on {name}'s folder): left out", file=sys.stderr)
            continue
        cells = json.loads(path.read_text())
        for label, row in ROWS.items():
            table.setdefault(row, {})[level] = cells[label][level]
    return table


def main() -> None:
    table = rows()
    if not table:
        raise SystemExit("anchored.py: no anchored plan played yet (python docs/results/home/warm.py OUT)")
    levels = [level for level in PLANS if level in table["scripted"]]
    print("| task completion | " + " | ".join(levels) + " |\n|---|" + "---|" * len(levels))
    print("| study | " + " | ".join(STUDY["completion"][level] for level in levels) + " |")
    for label, cells in table.items():
        print(f"| {label} | " + " | ".join(f"{percent(cells[level]['completion'])} ({cells[level]['episodes']} "
                                           f"episodes)" for level in levels) + " |")
    figure, ax = plt.subplots(figsize=(7, 4))
    width = 0.8 / len(table)
    for i, (label, cells) in enumerate(table.items()):
        c = [cells[level]["completion"] for level in levels]
        mean = np.array([100 * v["mean"] for v in c])
        errors = [mean - [100 * v["ci"][0] for v in c], [100 * v["ci"][1] for v in c] - mean]
        x = np.arange(len(levels)) + (i - len(table) / 2 + 0.5) * width
        ax.errorbar(x, mean, yerr=errors, fmt="o", capsize=3, label=label)  # points: the axis starts at 50
    for j, level in enumerate(levels):
        low, high = (100 * v for v in STUDY_COMPLETION[level])
        ax.fill_between([j - 0.45, j + 0.45], low, high, color="black", alpha=0.5, linewidth=2,
                        edgecolor="black", label="the study" if j == 0 else None)  # a line where it gives one figure
    ax.set_xticks(range(len(levels)), levels)
    ax.set_ylim(50, 95)
    ax.set_ylabel("task completion per episode (%, 95 % CI)")
    ax.set_title("The anchored plans by sparsity: DAgger clone, then 40,960 decisions of PPO", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    figure.tight_layout()
    figure.savefig(HERE / "anchored.png", dpi=120)
    print(f"wrote {HERE / 'anchored.png'}", file=sys.stderr)


if __name__ == "__main__":
    main()
