"""The anchored plans side by side by sparsity: the DAgger clone, PPO held to it by the KL term, the scripted
robot and the study. Prints the table of docs/results.md ("Cloned first") and draws
docs/results/home/anchored.png.

    python docs/results/home/anchored.py

It reads the cells warm.py wrote (warm/PLAN.json) for the three anchored plans (configs/experiments/
home-warm-dagger-anchored-{light-,moderate-,}local.toml); a plan not played yet is left out. Run warm.py
on each plan's folder first.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib
import numpy as np

from policies.experiments.home import percent

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).parent
PLANS = {"light": "home-warm-dagger-anchored-light-local", "moderate": "home-warm-dagger-anchored-moderate-local",
         "heavy": "home-warm-dagger-anchored-local"}
STUDY = {"light": (87.27, 90.08), "moderate": (84.0, 84.0), "heavy": (78.14, 78.14)}  # its section 5.2


def rows() -> dict[str, dict[str, dict]]:
    """label -> sparsity -> cell, of the plans played (the clone, after PPO, scripted)."""
    table: dict[str, dict[str, dict]] = {}
    for level, name in PLANS.items():
        path = HERE / "warm" / f"{name}.json"
        if not path.is_file():
            print(f"anchored.py: {path.name} not there yet (warm.py on {name}'s folder): left out", file=sys.stderr)
            continue
        for label, cells in json.loads(path.read_text()).items():
            if label != "random":
                short = "the DAgger clone" if "clone" in label else ("PPO held to its clone" if "after" in label
                                                                     else label)
                table.setdefault(short, {})[level] = cells[level]
    return table


def main() -> None:
    table = rows()
    levels = [level for level in PLANS if any(level in cells for cells in table.values())]
    print("| task completion | " + " | ".join(levels) + " |\n|---|" + "---|" * len(levels))
    print("| study | " + " | ".join(f"{low:.2f}–{high:.2f} %" if low != high else f"{low:g} %"
                                   for low, high in (STUDY[level] for level in levels)) + " |")
    for label, cells in table.items():
        print(f"| {label} | " + " | ".join(
            f"{percent(cells[level]['completion'])} ({cells[level]['episodes']} episodes)"
            if level in cells else "" for level in levels) + " |")
    figure, ax = plt.subplots(figsize=(7, 4))
    width = 0.8 / len(table)
    for i, (label, cells) in enumerate(table.items()):
        x = np.array([j for j, level in enumerate(levels) if level in cells]) + (i - len(table) / 2 + 0.5) * width
        c = [cells[level]["completion"] for level in levels if level in cells]
        mean = np.array([100 * v["mean"] for v in c])
        errors = [mean - [100 * v["ci"][0] for v in c], [100 * v["ci"][1] for v in c] - mean]
        ax.errorbar(x, mean, yerr=errors, fmt="o", capsize=3, label=label)  # points: the axis starts at 50
    for j, level in enumerate(levels):
        low, high = STUDY[level]
        ax.fill_between([j - 0.45, j + 0.45], low, high + (0.3 if low == high else 0), color="black", alpha=0.6,
                        label="the study" if j == 0 else None)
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
