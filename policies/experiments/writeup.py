"""An experiment's analysis and write-up: results.json, the figures and results.md in its folder.

Every plan gets its returns over training and at the end. The `home` and `hallway` analyses add seed
000's and seed 001's, each from its own module (STUDIES). The `centering` analysis adds seed 002's:
hand x at the ISI end over training per condition (mean and 95 % CI across seeds: its Figures 5 and 7),
final x against p with the regression slope, its CI and R² (Figure 6/8), the ANOVA across conditions, the
Euclidean distance to the optimal centre (9(2p − 1), 9, 0) (eq. 17) with a one-sided Welch t-test SAC vs
PPO, and the returns SAC vs PPO. A run's final numbers are those of the plan's last `final_fraction` of
training, as the study read them off the end of its training runs.
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from policies.agents.info import AgentInfo
from policies.agents.train import episodes
from policies.experiments import hallway, home
from policies.experiments.analysis import anova, mean_ci, regression, welch
from policies.experiments.figures import ci, number, pyplot, save_figure
from policies.experiments.plan import Plan, Run

BINS = 20  # points of the over-training curves
# analyses with a module of their own: evaluate (after training), analyse, plot and markdown
STUDIES = {"home": home, "hallway": hallway}
# Seed 002's results (Results; Tables 2-4), to print beside ours.
STUDY = {"sac": {"slope": 0.121, "r2": 0.80, "distance": 3.35, "return": 48.49, "steps": 2_000_000, "runs": 20},
         "ppo": {"slope": 0.074, "r2": 0.24, "distance": 8.84, "return": 23.81, "steps": 4_000_000, "runs": 20}}


def _series(run: Run) -> str:
    """The run's group without its p_right condition and seed: one line of the figures."""
    return "-".join([run.algo] + [f"{k}={v}" for k, v in run.condition if k != "p_right"])


def _p(run: Run) -> float:
    return float(dict(run.condition).get("p_right", run.config.get("p_right", 0.5)))


def _measures(folder: Path) -> np.ndarray:
    """measures.csv as rows (step, env, hand_x, hand_y, hand_z, p_x); empty when it has none."""
    path = folder / "measures.csv"
    if not path.is_file() or path.stat().st_size == 0:
        return np.zeros((0, 6))
    return np.atleast_2d(np.loadtxt(path, delimiter=",", skiprows=1))


def run_numbers(plan: Plan, run: Run, folder: Path) -> dict[str, Any]:
    """A run's final return, and with the centering analysis its final hand x and distance to the optimum."""
    info = AgentInfo.load(folder)
    since = (1 - plan.final_fraction) * info.steps
    ends, returns = episodes(folder)
    final_returns = returns[ends >= since] if len(returns) else returns
    numbers: dict[str, Any] = {"series": _series(run), "algo": run.algo, "seed": run.seed, "steps": info.steps,
                               "wall_time_s": info.wall_time_s,
                               "final_return": float(final_returns.mean()) if len(final_returns) else None,
                               "episodes": int(len(returns))}
    if plan.analysis == "centering":
        p = _p(run)
        rows = _measures(folder)
        late = rows[rows[:, 0] >= since] if len(rows) else rows
        optimum = np.array([9 * (2 * p - 1), 9.0, 0.0])
        numbers.update({
            "p_right": p, "isi_ends": int(len(rows)), "final_isi_ends": int(len(late)),
            "final_x": float(late[:, 2].mean()) if len(late) else None,
            "final_distance": float(np.linalg.norm(late[:, 2:5] - optimum, axis=1).mean()) if len(late) else None,
            "over_training": _binned(rows, info.steps)})
    return numbers


def _binned(rows: np.ndarray, steps: int) -> list[float | None]:
    """Mean hand x at the ISI ends in each of BINS equal spans of training (None where there were none)."""
    edges = np.linspace(0, steps, BINS + 1)
    out = []
    for low, high in zip(edges[:-1], edges[1:]):
        inside = rows[(rows[:, 0] > low) & (rows[:, 0] <= high)] if len(rows) else rows
        out.append(float(inside[:, 2].mean()) if len(inside) else None)
    return out


def analyse(plan: Plan, out: Path, record: dict[str, Any]) -> dict[str, Any]:
    runs = [r for r in plan.runs() if r.name in record["runs"]]
    numbers = {r.name: {**run_numbers(plan, r, out / "runs" / r.name), "node": record["runs"][r.name].get("node"),
                        "host": record["runs"][r.name].get("host")} for r in runs}
    series = sorted({n["series"] for n in numbers.values()})
    results: dict[str, Any] = {"plan": plan.name, "fingerprint": plan.fingerprint(), "budget": plan.budget,
                               "seeds": list(plan.seeds), "runs_planned": len(plan.runs()), "runs_done": len(runs),
                               "nodes": len({n["node"] for n in numbers.values()}),
                               "hosts": len({n["host"] for n in numbers.values()}), "runs": numbers, "series": {}}
    for s in series:
        mine = [n for n in numbers.values() if n["series"] == s]
        entry: dict[str, Any] = {"final_return": mean_ci([n["final_return"] for n in mine]),
                                 "steps_per_second": mean_ci([n["steps"] / n["wall_time_s"] for n in mine
                                                              if n["wall_time_s"]])}
        if plan.analysis == "centering":
            ok = [n for n in mine if n["final_x"] is not None]
            by_p: dict[float, list[float]] = {}
            for n in ok:
                by_p.setdefault(n["p_right"], []).append(n["final_x"])
            entry.update({
                "final_x_by_p": {str(p): mean_ci(v) for p, v in sorted(by_p.items())},
                # the study regresses on P(x = +9) in per cent
                "regression": regression([100 * n["p_right"] for n in ok], [n["final_x"] for n in ok]),
                "anova": anova(by_p),
                "final_distance": mean_ci([n["final_distance"] for n in ok]),
                "over_training": {str(p): [mean_ci([n["over_training"][b] for n in ok if n["p_right"] == p])
                                           for b in range(BINS)] for p in sorted(by_p)}})
        results["series"][s] = entry
    results["comparisons"] = _comparisons(plan, numbers)
    if plan.analysis in STUDIES:
        results[plan.analysis] = STUDIES[plan.analysis].analyse(plan, out)
    return results


def _comparisons(plan: Plan, numbers: dict[str, dict]) -> list[dict[str, Any]]:
    """SAC against PPO in every series that differs only in its algorithm: the study's one-sided tests."""
    found = []
    for s in sorted({n["series"] for n in numbers.values()}):
        if not s.startswith("sac"):
            continue
        other = "ppo" + s[3:]
        sac = [n for n in numbers.values() if n["series"] == s]
        ppo = [n for n in numbers.values() if n["series"] == other]
        if not ppo:
            continue
        row = {"sac": s, "ppo": other,
               "return": welch([n["final_return"] for n in sac if n["final_return"] is not None],
                               [n["final_return"] for n in ppo if n["final_return"] is not None], "greater")}
        if plan.analysis == "centering":
            row["distance"] = welch([n["final_distance"] for n in sac if n["final_distance"] is not None],
                                    [n["final_distance"] for n in ppo if n["final_distance"] is not None], "less")
        found.append(row)
    return found


# --- figures --------------------------------------------------------------------------------------------

def plot_over_training(plan: Plan, results: dict[str, Any], path: Path) -> None:
    """Figures 5 and 7: mean hand x at the ISI end over training per condition, 95 % CI across seeds."""
    plt = pyplot()
    names = list(results["series"])
    figure, axes = plt.subplots(1, len(names), figsize=(5.5 * len(names), 4), squeeze=False, sharey=True)
    colours = plt.cm.coolwarm
    for ax, s in zip(axes[0], names):
        steps = plan.budget[s.split("-")[0]]
        centres = (np.arange(BINS) + 0.5) * steps / BINS
        for p, cells in results["series"][s]["over_training"].items():
            mean = np.array([np.nan if c["mean"] is None else c["mean"] for c in cells])
            low = np.array([np.nan if c["ci"] is None else c["ci"][0] for c in cells])
            high = np.array([np.nan if c["ci"] is None else c["ci"][1] for c in cells])
            colour = colours(float(p))
            ax.plot(centres, mean, "-", color=colour, label=f"p = {float(p):.1f}")
            ax.fill_between(centres, low, high, color=colour, alpha=0.2)
        if plan.curriculum:
            ax.axvline(plan.curriculum["until"] * steps, color="k", ls=":", lw=1, label="curriculum switch")
        ax.set_title(s)
        ax.set_xlabel("training steps")
    axes[0][0].set_ylabel("hand x at the ISI end (su)")
    axes[0][-1].legend(fontsize=7)
    save_figure(figure, path)


def plot_final_x(results: dict[str, Any], path: Path) -> None:
    """Figures 6, 8 and 9: each run's final hand x against p, the regression line and the optimum."""
    plt = pyplot()
    figure, ax = plt.subplots(figsize=(6.5, 4.5))
    p = np.linspace(0, 1, 11)
    ax.plot(p, 9 * (2 * p - 1), "k--", label="optimal 9(2p − 1)")
    for i, (s, entry) in enumerate(results["series"].items()):
        mine = [n for n in results["runs"].values() if n["series"] == s and n["final_x"] is not None]
        colour = f"C{i}"
        ax.plot([n["p_right"] + 0.01 * (i - 0.5) for n in mine], [n["final_x"] for n in mine], "o", color=colour,
                alpha=0.5)
        fit = entry["regression"]
        if fit:
            ax.plot(p, fit["intercept"] + fit["slope"] * 100 * p, "-", color=colour,
                    label=f"{s}: slope {fit['slope']:.3f}/%, R² {fit['r2']:.2f}")
        else:
            ax.plot([], [], "o", color=colour, label=s)
    ax.set_xlabel("P(x = +9) in the second half of training")
    ax.set_ylabel("final hand x at the ISI end (su)")
    ax.legend(fontsize=8)
    save_figure(figure, path)


def plot_returns(plan: Plan, out: Path, results: dict[str, Any], path: Path) -> None:
    """Episode returns over training, mean across each series' runs (Figure 3)."""
    plt = pyplot()
    figure, ax = plt.subplots(figsize=(7, 4))
    for i, s in enumerate(results["series"]):
        curves = []
        steps = plan.budget[s.split("-")[0]]
        grid = np.linspace(0, steps, BINS + 1)[1:]
        for name, n in results["runs"].items():
            if n["series"] != s:
                continue
            ends, returns = episodes(out / "runs" / name)
            if len(returns):
                curves.append(np.interp(grid, ends, returns, left=np.nan))
        if curves:
            with warnings.catch_warnings():  # spans before any run's first episode ended: no point, no warning
                warnings.simplefilter("ignore", RuntimeWarning)
                mean = np.nanmean(curves, axis=0)
            ax.plot(grid, mean, "-", color=f"C{i}", label=f"{s} ({len(curves)} runs)")
    ax.set_xlabel("training steps")
    ax.set_ylabel("episode return")
    if ax.lines:
        ax.legend(fontsize=8)
    save_figure(figure, path)


# --- the Markdown ---------------------------------------------------------------------------------------

def _verdict(fit: dict[str, Any] | None, study_slope: float | None) -> str:
    if fit is None:
        return "no regression (fewer than 3 runs or one p)"
    low, high = fit["slope_ci"]
    if low > 0:
        if study_slope and high < 0.5 * study_slope:
            return (f"positive, its 95 % CI excludes 0, but at most {high / study_slope:.0%} of the study's slope: "
                    f"the direction of the effect is reproduced at this budget, not its size")
        return "positive, its 95 % CI excludes 0: centering towards the likely side is reproduced at this budget"
    if high < 0:
        return "negative, its 95 % CI excludes 0: the opposite of the study's effect"
    return "its 95 % CI includes 0: the study's effect is not reproduced at this budget"


def _trend(plan: Plan, series: str, entry: dict[str, Any]) -> str | None:
    """Where a series' slope points, for a budget smaller than the study's: the budget at which the slope
    would reach the study's if it grew in proportion to training (a crude extrapolation, said as such), or
    why there is nothing to extrapolate."""
    algo = series.split("-")[0]
    study, fit, steps = STUDY.get(algo), entry.get("regression"), plan.budget.get(algo, 0)
    if not study or steps >= study["steps"] or fit is None:
        return None
    low, high = fit["slope_ci"]
    if low > 0:
        at = lambda slope: f"{steps * study['slope'] / slope / 1e6:.2g} M"  # noqa: E731
        return (f"- {series}: slope {fit['slope']:.3f} per % after {steps:,} steps. Growing in proportion to "
                f"training, it would reach the study's {study['slope']:.3f} at about {at(fit['slope'])} steps "
                f"({at(high)} to {at(low)} over the slope's 95 % CI; the study trained "
                f"{study['steps'] / 1e6:g} M).")
    ret = entry["final_return"]
    learned = f"final return {ret['mean']:.2f} against the study's {study['return']:.2f}" if ret else "no return"
    return (f"- {series}: no trend to extrapolate (the slope's 95 % CI includes 0 after {steps:,} steps; "
            f"{learned}). Whether centering appears needs the study's budget of {study['steps']:,} steps.")


def markdown(plan: Plan, results: dict[str, Any], at: Path, figures: dict[str, Path], wall_time_s: float) -> str:
    """The write-up, its figure links relative to `at` (the page's folder)."""
    rel = lambda p: Path(os.path.relpath(p, at)).as_posix()  # noqa: E731
    budget = ", ".join(f"{a.upper()} {s:,} steps" for a, s in plan.budget.items())
    conditions = len(plan.runs()) // (len(plan.seeds) * len(plan.algorithms))
    lines = [f"# Experiment `{plan.name}`", "", plan.description.strip(), "",
             f"Plan: `{plan.name}` ({results['runs_done']} of {results['runs_planned']} runs done; budgets {budget}; "
             f"seeds {', '.join(map(str, plan.seeds))}; {conditions} condition(s) per algorithm); "
             f"ran on {results.get('hosts', '?')} machine(s) as {results['nodes']} Ray node(s) (a node a Ray "
             f"session), {wall_time_s / 60:.1f} min of wall time in all. Every "
             f"number below is in [results.json]({rel(figures['json'])}).", ""]
    if plan.analysis == "centering":
        smaller = [f"{a.upper()} {steps:,} steps a run, {steps / STUDY[a]['steps']:.1%} of the study's "
                   f"{STUDY[a]['steps']:,}" for a, steps in plan.budget.items() if steps < STUDY[a]["steps"]]
        if smaller:
            lines += [f"**Budget smaller than the study's:** {'; '.join(smaller)}; {len(plan.seeds)} seed(s) per "
                      f"condition against its 20. Read every number below as what this budget gives.", ""]
    if plan.deviations:
        lines += ["Where this differs from the study's design:", "", *[f"- {d}" for d in plan.deviations], ""]
    if plan.curriculum:
        lines += [f"Curriculum: {', '.join(f'{k} = {v}' for k, v in plan.curriculum['overrides'].items())} for the "
                  f"first {plan.curriculum['until']:.0%} of each run's training, then the run's condition. Final "
                  f"numbers: the last {plan.final_fraction:.0%} of training.", ""]
    lines += ["## Returns", "", "| series | final return (mean, 95 % CI) | study | training steps/s (95 % CI) |",
              "|---|---|---:|---|"]
    for s, entry in results["series"].items():
        study = STUDY.get(s.split("-")[0], {}).get("return") if plan.analysis == "centering" else None
        lines.append(f"| {s} | {ci(entry['final_return'])} | {number(study)} | {ci(entry['steps_per_second'], 1)} |")
    lines += ["", f"![returns over training]({rel(figures['returns'])})", ""]
    if plan.analysis == "centering":
        lines += ["## Centering: final hand x against p", "",
                  "| series | slope per % [95 % CI] | R² | F | p | ANOVA F (df) p | study slope, R² | verdict |",
                  "|---|---|---:|---:|---:|---|---|---|"]
        for s, entry in results["series"].items():
            fit, test = entry["regression"], entry["anova"]
            study = STUDY.get(s.split("-")[0], {})
            slope = (f"{fit['slope']:.3f} [{fit['slope_ci'][0]:.3f}, {fit['slope_ci'][1]:.3f}]" if fit else "n/a")
            significance = f"{fit['p']:.2g}" if fit else "n/a"
            between = f"{test['f']:.2f} ({test['df'][0]}, {test['df'][1]}) {test['p']:.2g}" if test else "n/a"
            verdict = _verdict(fit, study.get("slope"))
            lines.append(f"| {s} | {slope} | {number(fit and fit['r2'])} | {number(fit and fit['f'])} | "
                         f"{significance} | {between} | {number(study.get('slope'), 3)}, {number(study.get('r2'))} | "
                         f"{verdict} |")
        lines += ["", "| series | p | final hand x (mean, 95 % CI) | optimum |", "|---|---:|---|---:|"]
        for s, entry in results["series"].items():
            for p, cell in entry["final_x_by_p"].items():
                lines.append(f"| {s} | {float(p):.1f} | {ci(cell)} | {9 * (2 * float(p) - 1):+.1f} |")
        lines += ["", f"![final hand x against p]({rel(figures['final_x'])})", "",
                  "## Centering over training", "",
                  f"![hand x at the ISI end over training]({rel(figures['over_training'])})", ""]
        trends = [t for t in (_trend(plan, s, e) for s, e in results["series"].items()) if t]
        if trends:
            lines += ["## Where the trend points", "", *trends, "",
                      "The study's design at its budgets is `configs/experiments/reaching-centering.toml`: "
                      "`twin experiment run` with `--dry-run` prints its runs and core-hours from the throughput "
                      "measured here, and with `--address HOST:PORT` runs it on a Ray cluster "
                      "(docs/experiments.md).", ""]
        lines += ["## Distance to the optimal centre (9(2p − 1), 9, 0)", "",
                  "| series | final distance (mean, 95 % CI) | study |", "|---|---|---:|"]
        for s, entry in results["series"].items():
            lines.append(f"| {s} | {ci(entry['final_distance'])} | "
                         f"{number(STUDY.get(s.split('-')[0], {}).get('distance'))} |")
    if plan.analysis in STUDIES:
        lines += STUDIES[plan.analysis].markdown(plan, results[plan.analysis], figures, rel)
    if results["comparisons"]:
        lines += ["", "## SAC against PPO (one-sided Welch t-tests)", "",
                  "| SAC | PPO | measure | SAC mean | PPO mean | t (df) | p |", "|---|---|---|---:|---:|---|---:|"]
        for row in results["comparisons"]:
            for measure in ("return", "distance"):
                test = row.get(measure)
                if test:
                    lines.append(f"| {row['sac']} | {row['ppo']} | {measure} ({test['alternative']}) | "
                                 f"{test['mean_a']:.2f} | {test['mean_b']:.2f} | {test['t']:.2f} ({test['df']:.1f}) | "
                                 f"{test['p']:.2g} |")
                elif measure in row:
                    lines.append(f"| {row['sac']} | {row['ppo']} | {measure} | n/a | n/a | fewer than 2 runs a side | "
                                 f"n/a |")
    return "\n".join(lines) + "\n"


# A page's own sections below this line (docs/results.md's hallway study) survive a render into it.
KEPT = "<!-- kept: twin experiment render writes only what is above this line -->"


def keep_below(written: str, before: str) -> str:
    """The rendered page `written`, followed by what the page held from the KEPT line on, if it had one."""
    return written if KEPT not in before else written.rstrip("\n") + "\n\n" + before[before.index(KEPT):]


def write(plan: Plan, out: Path, record: dict[str, Any], into: Path | None = None) -> Path:
    """Analyses the experiment in `out` and writes results.md, results.json and the figures there; or the
    Markdown to `into` (e.g. docs/results.md) with the rest in the folder beside it (docs/results/)."""
    results = analyse(plan, Path(out), record)
    runs_at = Path(out)
    page = Path(into) if into else runs_at / "results.md"
    out = page.with_suffix("") if into else runs_at
    out.mkdir(parents=True, exist_ok=True)
    figures = {"json": out / "results.json", "returns": out / "returns.png"}
    figures["json"].write_text(json.dumps(results, indent=2) + "\n")
    plot_returns(plan, runs_at, results, figures["returns"])
    if plan.analysis == "centering":
        figures["final_x"], figures["over_training"] = out / "final-x.png", out / "over-training.png"
        plot_final_x(results, figures["final_x"])
        plot_over_training(plan, results, figures["over_training"])
    if plan.analysis in STUDIES:
        figures.update(STUDIES[plan.analysis].plot(results[plan.analysis], out))
    written = markdown(plan, results, page.parent, figures, record.get("wall_time_s", 0.0))
    page.write_text(keep_below(written, page.read_text() if page.is_file() else ""))
    return page
