"""Plain PPO in the home scenario at 20 times the local plan's budget: does more training alone get it
anywhere? Writes docs/results/home/budget.png and prints the table of docs/results.md ("Plain PPO at
200,000 decisions") from the JSON files in budget/ beside this script.

Each seed's run (`python docs/results/home/budget.py --run SEED`, about 14 minutes of training and 8 of
evaluation on one core here) is the home-study-local plan's plain-ppo variant at moderate sparsity:

    twin --threads 1 train home --no-intent --constant-entropy --constant-discount --steps 200000 --envs 1 \\
        --seed SEED --config docs/results/home/home-interruptible.toml --checkpoint-every 25000 \\
        --eval-episodes 0 --out OUT

then the checkpoints at 25,000, 50,000 and 100,000 decisions and the final model each play the plan's
evaluation, 25 episodes from seed 100,000, scored by the plan's analysis (policies.experiments.home).
`--run-warm SEED` is the same agent cloned from 8 episodes of the scripted robot first (`--warm-start
--demo-episodes 8`), 20,480 decisions, checkpoints every 512: the clone (512, before the first update),
10,240 and 20,480 play the same evaluation.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

import matplotlib
import numpy as np
from scipy import stats

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
BUDGETS = (25_000, 50_000, 100_000, 200_000)
WARM_BUDGETS = (512, 10_240, 20_480)
# the home-study-local plan's cells at moderate sparsity (docs/results/home-study.md), 50 episodes each
PLAN_CELLS = {"plain PPO, 10,240 decisions": "plain-ppo", "scripted": "scripted", "random": "random"}


def run(seed: int, out: Path, warm: bool = False) -> None:
    from policies.agents.evaluate import episodes_of
    from policies.experiments.home import cell_of

    name, budgets = ("warm", WARM_BUDGETS) if warm else ("plain", BUDGETS)
    agent = out / f"{name}-seed{seed}"
    subprocess.run(["twin", "--threads", "1", "train", "home", "--no-intent", "--constant-entropy",
                    "--constant-discount", *(["--warm-start", "--demo-episodes", "8"] if warm else []),
                    "--steps", str(budgets[-1]), "--envs", "1", "--seed", str(seed),
                    "--config", str(HERE / "home-interruptible.toml"),
                    "--checkpoint-every", str(budgets[0] if warm else 25_000),
                    "--eval-episodes", "0", "--out", str(agent)], check=True)
    for k in budgets:
        at = out / f"{name}-seed{seed}-{k}"
        at.mkdir(parents=True, exist_ok=True)
        for file in ("agent.json", "config.toml"):
            shutil.copy(agent / file, at / file)
        model = agent / "model.zip" if k == budgets[-1] else agent / "checkpoints" / f"model_{k}_steps.zip"
        shutil.copy(model, at / "model.zip")
        cell = cell_of([episodes_of("home", str(at.resolve()), str(at / "config.toml"), 25, 100_000)])
        (HERE / "budget" / f"{name}-seed{seed}-{k}.json").write_text(json.dumps(cell, indent=1, default=str))


def pooled(cells: list[dict]) -> tuple[float, float, float, int]:
    """The mean and 95 % t interval over every episode of the cells, from each cell's n, mean and sd."""
    n = sum(c["n"] for c in cells)
    mean = sum(c["n"] * c["mean"] for c in cells) / n
    ss = sum((c["n"] - 1) * c["sd"] ** 2 + c["n"] * (c["mean"] - mean) ** 2 for c in cells)
    half = stats.t.ppf(0.975, n - 1) * np.sqrt(ss / (n - 1) / n)
    return mean, mean - half, mean + half, n


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--run", type=int, metavar="SEED", help="train and evaluate this seed first")
    parser.add_argument("--run-warm", type=int, metavar="SEED", help="train and evaluate the warm start first")
    parser.add_argument("--out", type=Path, default=Path("runs/home-budget"), help="where --run trains")
    args = parser.parse_args()
    if args.run is not None:
        run(args.run, args.out)
    if args.run_warm is not None:
        run(args.run_warm, args.out, warm=True)
    figure, ax = plt.subplots(figsize=(6.4, 4))
    plot(ax, "plain", BUDGETS, "C0", "plain PPO")
    plot(ax, "warm", WARM_BUDGETS, "C3", "plain PPO cloned from the scripted robot first")
    cells = json.loads((HERE.parent / "home-study" / "results.json").read_text())["home"]["cells"]
    for (name, cell), style in zip(PLAN_CELLS.items(), (":", "--", "-.")):
        value = cells[cell]["moderate"]["completion"]["mean"]
        ax.axhline(100 * value, color="grey", linestyle=style, label=f"{name} (the plan): {100 * value:.1f} %")
    ax.set_xscale("log")
    ax.set_xlabel("training decisions")
    ax.set_ylabel("task completion per episode (%)")
    ax.set_title("home, moderate sparsity: plain PPO by training budget", fontsize=9)
    ax.legend(fontsize=7, loc="center right")
    figure.tight_layout()
    figure.savefig(HERE / "budget.png", dpi=120)
    print(f"wrote {HERE / 'budget.png'}", file=sys.stderr)


def plot(ax, name: str, budgets: tuple[int, ...], colour: str, label: str) -> None:
    """Prints the table of one agent's budgets and draws its points: each seed's and both seeds' (95 % CI)."""
    seeds = sorted({int(p.name.split("-")[1][4:]) for p in (HERE / "budget").glob(f"{name}-seed*-*.json")})
    cells = {k: [json.loads((HERE / "budget" / f"{name}-seed{s}-{k}.json").read_text()) for s in seeds]
             for k in budgets}
    print(f"\n{label}\n")
    print("| decisions | completion, both seeds | by seed | navigation | question | delivery | tasks |")
    print("|---|---|---|---|---|---|---|")
    rows = []
    for k, by_seed in cells.items():
        mean, low, high, n = pooled([c["completion"] for c in by_seed])
        tasks = {t: pooled([c["completion_by_task"][t] for c in by_seed])[0] for t in ("navigation", "question",
                                                                                      "delivery")}
        print(f"| {k:,} | {100 * mean:.1f} % [{100 * low:.1f}, {100 * high:.1f}] ({n} episodes) | "
              + ", ".join(f"{100 * c['completion']['mean']:.1f}" for c in by_seed) + " | "
              + " | ".join(f"{100 * v:.1f} %" for v in tasks.values())
              + f" | {sum(c['completed'] for c in by_seed)} / {sum(c['requested'] for c in by_seed)} |")
        rows.append((k, mean, low, high))
        for c in by_seed:
            ax.plot(k, 100 * c["completion"]["mean"], "o", color=colour, alpha=0.3)
    k, mean, low, high = (np.array(col) for col in zip(*rows))
    ax.errorbar(k, 100 * mean, yerr=[100 * (mean - low), 100 * (high - mean)], color=colour, marker="s",
                capsize=3, label=f"{label}: both seeds (95 % CI), each seed (dots)")


if __name__ == "__main__":
    main()
