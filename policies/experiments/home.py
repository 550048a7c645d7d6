"""Seed 000's analysis of a home plan (`[analysis] kind = "home"`), from evaluation episodes played after
training: every trained agent on `evaluation.episodes` episodes of its own sparsity, and the scripted and
random robots on `evaluation.baseline_episodes` at each sparsity, all on the same seeds (EVAL_SEED on).

    completion      tasks completed over tasks requested, per episode, per task type and in all, for each
                    method and sparsity: mean and 95 % t interval over the cell's episodes (every seed's),
                    and each seed's mean (the study's Table/Figure 5: 87.27-90.08 %, 84 %, 78.14 %)
    latency         every intent change's response delay (twin.scenarios.home.metrics): its distribution
                    per method, median and quartiles, per task type (Figure 3: 1.17-1.56 s)
    policy score    the probability the agent gave each action it chose, its standard deviation over an
                    episode's decisions, mean over episodes (Figure 4: sigma = 0.031)
    recognition     the home belief over the five behaviour categories, fitted on scripted episodes and
                    judged on a balanced sample of RECOGNITION_PER_CLASS held-out ticks per category:
                    confusion matrix and per-class recall (Figure 6: 0.90 on request_help)

`evaluate` plays what is missing (Ray tasks, one CPU each) and keeps each result in the experiment's
evaluations/ folder, so that a write-up is rendered again without playing again; `analyse` reads them.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from policies.experiments.analysis import mean_ci
from policies.experiments.figures import ci, number, pyplot, save_figure
from policies.experiments.plan import Plan, Run
from twin import config as configuration
from twin import scenarios
from twin.scenarios.user_behaviour import CATEGORIES, TASKS

EVAL_SEED = 100_000  # evaluation episodes' first seed: far from every training seed
BASELINES = ("scripted", "random")
SPARSITIES = ("light", "moderate", "heavy")
RECOGNITION = {"episodes": 16, "held_out": 8}  # scripted episodes the category belief is fitted and judged on
RECOGNITION_PER_CLASS = 50  # the study's balanced sample: 50 instances of each of the five categories
# Seed 000's results (section 5), to print beside ours.
STUDY_COMPLETION = {"light": (0.8727, 0.9008), "moderate": (0.84, 0.84), "heavy": (0.7814, 0.7814)}  # its range
STUDY_HEAVY_COMPLETION = STUDY_COMPLETION["heavy"][0]  # the goal of issue 14


def _span(low: float, high: float) -> str:
    return f"{100 * low:g} %" if low == high else f"{100 * low:g}-{100 * high:g} %"


STUDY = {"completion": {level: _span(*span) for level, span in STUDY_COMPLETION.items()},
         "latency_s": {"navigation": 1.38, "question": 1.56, "delivery": 1.17}, "latency_median_s": 1.44,
         "score_sd": 0.031, "recall_request_help": 0.90}


def evaluations_folder(out: Path) -> Path:
    return Path(out) / "evaluations"


def method_of(run: Run) -> str:
    return dict(run.condition).get("variant", run.algo)


def sparsity_of(run: Run) -> str:
    return dict(run.condition).get("sparsity", run.config.get("sparsity", "moderate"))


def _slim(summary: dict[str, Any]) -> dict[str, Any]:
    """What the analysis reads of an episode's run summary."""
    keys = ("episode_return", "tasks_requested", "tasks_completed", "intent_change_latencies_s",
            "intent_changes_already_served", "policy_score", "policy_decisions")
    return {key: summary.get(key) for key in keys}


def play(folder: str | None, policy: str | None, config: str | None, episodes: int, sparsity: str,
          path: str, steps: int | None) -> str:
    """One evaluation job, in a Ray worker: plays the episodes and writes what the analysis reads to path."""
    import torch

    from policies.agents.evaluate import evaluate

    torch.set_num_threads(1)
    result = evaluate(folder and Path(folder), episodes, seed=EVAL_SEED, policy=policy, progress=False,
                      scenario="home", config=config, overrides={"sparsity": sparsity})
    Path(path).write_text(json.dumps({"episodes": episodes, "seed": EVAL_SEED, "agent_steps": steps,
                                      "sparsity": sparsity, "summaries": [_slim(s) for s in result["runs"]]}) + "\n")
    return path


def _recognise(path: str, steps: int | None) -> str:
    """The recognition job: fits the category belief on episodes of `steps` (None: the scenario's) and
    judges it on a balanced held-out sample."""
    from policies.belief.fit import believed, fit_belief, held_out_episodes

    belief = fit_belief("home", "category", episodes=RECOGNITION["episodes"], held_out=1, seed=0, steps=steps)
    truth, guess = believed(belief, held_out_episodes("home", "category", RECOGNITION["held_out"], steps=steps))
    rng = np.random.default_rng(0)
    confusion = np.zeros((len(CATEGORIES), len(CATEGORIES)), dtype=int)
    available = []
    for c in range(len(CATEGORIES)):
        ticks = np.flatnonzero(truth == c)
        available.append(int(len(ticks)))
        for t in rng.choice(ticks, size=min(RECOGNITION_PER_CLASS, len(ticks)), replace=False):
            confusion[c, guess[t]] += 1
    Path(path).write_text(json.dumps({**RECOGNITION, "per_class": RECOGNITION_PER_CLASS, "names": list(CATEGORIES),
                                      "held_out_ticks": available, "confusion": confusion.tolist(),
                                      "all_ticks_accuracy": float(np.mean(truth == guess))}) + "\n")
    return path


def _jobs(plan: Plan, out: Path) -> dict[str, tuple]:
    """Every evaluation job of the plan: file name -> (function, arguments)."""
    folder = evaluations_folder(out)
    config_file = folder / "config.toml"  # the plan's configuration, which the baselines play in (_write_config)
    jobs: dict[str, tuple] = {"recognition.json": (_recognise, (str(folder / "recognition.json"),
                                                                plan.config.get("steps")))}
    for run in plan.runs():
        agent = out / "runs" / run.name
        jobs[f"{run.name}.json"] = (play, (str(agent), None, None, plan.evaluation["episodes"], sparsity_of(run),
                                            str(folder / f"{run.name}.json"), run.steps))
    for policy in BASELINES:
        for level in plan.conditions.get("sparsity", [plan.config.get("sparsity", "moderate")]):
            name = f"{policy}-sparsity={level}.json"
            jobs[name] = (play, (None, policy, str(config_file), plan.evaluation["baseline_episodes"], level,
                                  str(folder / name), None))
    return jobs


def _write_config(plan: Plan, out: Path) -> None:
    """The plan's configuration, which the baselines play in: written before their tasks start."""
    cls = scenarios.get("home")
    folder = evaluations_folder(out)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "config.toml").write_text(configuration.dump(configuration.replace(cls.config_class(), **plan.config),
                                                           cls.name, cls.title))


def _current(path: Path, function, args: tuple) -> bool:
    """Whether the kept result at path is this job's (same episodes, seed and agent steps)."""
    if not path.is_file():
        return False
    if function is _recognise:
        return True
    kept = json.loads(path.read_text())
    return (kept.get("episodes"), kept.get("seed"), kept.get("agent_steps")) == (args[3], EVAL_SEED, args[6])


def missing(plan: Plan, out: Path) -> list[str]:
    """The evaluation jobs not played yet (or played for other episodes), by file name."""
    return [name for name, (function, args) in _jobs(plan, out).items()
            if not _current(evaluations_folder(out) / name, function, args)]


def evaluate(plan: Plan, out: Path, address: str | None = None, progress: bool = True) -> list[str]:
    """Plays every evaluation job not kept yet, for the runs that are trained; returns what is still
    missing (the jobs of runs not trained)."""
    from policies.experiments.engine import map_calls, ray_session, trained_runs

    trained = trained_runs(plan, out)
    jobs = _jobs(plan, out)
    todo = [(name, *jobs[name]) for name in missing(plan, out)
            if jobs[name][0] is not play or jobs[name][1][0] is None or Path(jobs[name][1][0]).name in trained]
    if todo:
        _write_config(plan, out)
        with ray_session(address):
            map_calls(todo, "evaluating", progress=progress)
    return missing(plan, out)


# --- the analysis -----------------------------------------------------------------------------------

def episode_rates(summaries: list[dict], task: str | None) -> list[float]:
    """Per episode, tasks completed over requested (of one type, or all); episodes with none requested
    have no rate."""
    rates = []
    for s in summaries:
        kinds = [task] if task else list(TASKS)
        requested = sum(s["tasks_requested"][t] for t in kinds)
        if requested:
            rates.append(sum(s["tasks_completed"][t] for t in kinds) / requested)
    return rates


def cell_of(groups: list[list[dict]]) -> dict[str, Any]:
    """A (method, sparsity) cell from its seeds' episode summaries."""
    summaries = [s for group in groups for s in group]
    cell: dict[str, Any] = {"episodes": len(summaries), "completion": mean_ci(episode_rates(summaries, None)),
                            "completion_by_task": {t: mean_ci(episode_rates(summaries, t)) for t in TASKS},
                            "completion_by_seed": [mean_ci(episode_rates(g, None))["mean"] for g in groups],
                            "return": mean_ci([s["episode_return"] for s in summaries]),
                            "requested": sum(sum(s["tasks_requested"].values()) for s in summaries),
                            "completed": sum(sum(s["tasks_completed"].values()) for s in summaries)}
    scores = [s["policy_score"]["sd"] for s in summaries if s.get("policy_score")]
    cell["score_sd"] = mean_ci(scores) if scores else None
    return cell


def _latencies(groups: list[list[dict]]) -> dict[str, Any]:
    """The response delays of a method's episodes: every one, per task type, and their summary."""
    by_task = {t: [x for g in groups for s in g for x in s["intent_change_latencies_s"][t]] for t in TASKS}
    every = [x for values in by_task.values() for x in values]

    def quartiles(values):
        return {"n": len(values), "median": float(np.median(values)) if values else None,
                "q1": float(np.percentile(values, 25)) if values else None,
                "q3": float(np.percentile(values, 75)) if values else None}

    return {"all": quartiles(every), "by_task": {t: quartiles(v) for t, v in by_task.items()}, "values": every,
            "already_served": sum(s["intent_changes_already_served"] for g in groups for s in g)}


def analyse(plan: Plan, out: Path) -> dict[str, Any]:
    """The home results from the kept evaluations; cells whose evaluations are missing are left out and
    listed."""
    folder = evaluations_folder(out)
    kept = lambda name: json.loads((folder / name).read_text())["summaries"] if (folder / name).is_file() else None  # noqa: E731
    cells: dict[str, dict[str, list]] = {}
    for run in plan.runs():
        summaries = kept(f"{run.name}.json")
        if summaries is not None:
            cells.setdefault(method_of(run), {}).setdefault(sparsity_of(run), []).append(summaries)
    for policy in BASELINES:
        for level in SPARSITIES:
            summaries = kept(f"{policy}-sparsity={level}.json")
            if summaries is not None:
                cells.setdefault(policy, {})[level] = [summaries]
    results: dict[str, Any] = {
        "episodes": plan.evaluation, "eval_seed": EVAL_SEED, "missing": missing(plan, out),
        "cells": {m: {level: cell_of(groups) for level, groups in by.items()} for m, by in cells.items()},
        "latency": {m: _latencies([g for groups in by.values() for g in groups]) for m, by in cells.items()}}
    if (folder / "recognition.json").is_file():
        recognition = json.loads((folder / "recognition.json").read_text())
        confusion = np.array(recognition["confusion"], dtype=float)
        sampled = confusion.sum(axis=1)
        recall = [float(confusion[c, c] / n) if n else None for c, n in enumerate(sampled)]  # none seen: none
        recognition.update(recall=dict(zip(recognition["names"], recall)), sampled=sampled.astype(int).tolist(),
                           accuracy=float(np.trace(confusion) / max(1, confusion.sum())))
        results["recognition"] = recognition
    return results


# --- figures and Markdown ---------------------------------------------------------------------------

def plot(results: dict[str, Any], folder: Path) -> dict[str, Path]:
    """Completion by sparsity per method (95 % CI), the latency distributions, the category confusion."""
    plt, figures = pyplot(), {}
    methods = list(results["cells"])
    if methods:
        figure, ax = plt.subplots(figsize=(9, 4.2))
        width = 0.8 / len(methods)
        for i, method in enumerate(methods):
            x, mean, err = [], [], []
            for j, level in enumerate(SPARSITIES):
                cell = results["cells"][method].get(level)
                if cell and cell["completion"]["mean"] is not None:
                    c = cell["completion"]
                    x.append(j + (i - (len(methods) - 1) / 2) * width)
                    mean.append(100 * c["mean"])
                    low, high = c["ci"] or (c["mean"], c["mean"])
                    err.append([100 * (c["mean"] - max(0.0, low)), 100 * (min(1.0, high) - c["mean"])])
            ax.bar(x, mean, width, yerr=np.transpose(err) if err else None, capsize=2, label=method, color=f"C{i}")
        ax.set_xticks(range(len(SPARSITIES)), SPARSITIES)
        ax.set_xlabel("feedback sparsity (trained and evaluated at)")
        ax.set_ylabel("task completion per episode (%)")
        ax.legend(fontsize=7, ncol=4)
        figures["completion"] = folder / "home-completion.png"
        save_figure(figure, figures["completion"])
        figure, ax = plt.subplots(figsize=(9, 4))
        values = [results["latency"][m]["values"] for m in methods]
        ax.boxplot([v if v else [np.nan] for v in values], showfliers=False)
        ax.set_xticks(range(1, len(methods) + 1), [f"{m}\n(n = {len(v)})" for m, v in zip(methods, values)], fontsize=7)
        ax.axhline(STUDY["latency_median_s"], color="k", ls=":", lw=1, label="study's median 1.44 s")
        ax.set_ylabel("intent-change response delay (s)")
        ax.legend(fontsize=8)
        figures["latency"] = folder / "home-latency.png"
        save_figure(figure, figures["latency"])
    if "recognition" in results:
        from policies.belief.fit import plot_matrix

        r = results["recognition"]
        figures["recognition"] = folder / "home-recognition.png"
        plot_matrix(r["confusion"], r["names"], f"behaviour category, {r['per_class']} held-out ticks a class: "
                                                f"accuracy {r['accuracy']:.2f}", figures["recognition"])
    return figures


def _verdict(results: dict[str, Any]) -> str:
    """Whether the study's heavy-sparsity completion is reproduced by a learnt method, said plainly."""
    learnt = {m: by["heavy"]["completion"]["mean"] for m, by in results["cells"].items()
              if m not in BASELINES and by.get("heavy") and by["heavy"]["completion"]["mean"] is not None}
    if not learnt:
        return ("**The study's heavy-sparsity completion:** no learnt method of this plan was evaluated at heavy "
                "sparsity.")
    best = max(learnt, key=learnt.get)
    scripted = results["cells"].get("scripted", {}).get("heavy")
    against = f", the scripted robot's {100 * scripted['completion']['mean']:.1f} %" if scripted else ""
    reached = learnt[best] >= STUDY_HEAVY_COMPLETION
    return (f"**The study's heavy-sparsity completion ({STUDY['completion']['heavy']}) is "
            f"{'reached' if reached else 'not reproduced'} at this budget:** the best learnt method ({best}) "
            f"completes {100 * learnt[best]:.1f} %{against}.")


def percent(c: dict[str, Any] | None) -> str:
    """A completion rate and its interval in %, the interval clipped to [0, 100] % where a rate cannot go."""
    if not c or c["mean"] is None:
        return "n/a"
    if c["ci"] is None:
        return f"{100 * c['mean']:.1f} %"
    return f"{100 * c['mean']:.1f} % [{max(0.0, 100 * c['ci'][0]):.1f}, {min(100.0, 100 * c['ci'][1]):.1f}]"


def markdown(plan: Plan, results: dict[str, Any], figures: dict[str, Path], rel) -> list[str]:
    """The home sections of the write-up; rel: a figure's path as the page links it."""
    e = results["episodes"]
    lines = ["## Task completion", "",
             f"Each trained agent played {e['episodes']} evaluation episodes at the sparsity it was trained at, the "
             f"scripted and random robots {e['baseline_episodes']} at each; every policy on the same seeds "
             f"({results['eval_seed']:,} on). A cell's figure is the mean over its episodes (every seed's) of the "
             f"tasks completed over those requested, with its 95 % t interval; the seeds' own means follow.", ""]
    if results["missing"]:
        lines += [f"**Not evaluated yet:** {len(results['missing'])} job(s) ({', '.join(results['missing'][:4])}"
                  f"{', ...' if len(results['missing']) > 4 else ''}); their cells are missing below.", ""]
    lines += ["| method | " + " | ".join(SPARSITIES) + " |", "|---|" + "---|" * len(SPARSITIES),
              "| study (its method) | " + " | ".join(STUDY["completion"][s] for s in SPARSITIES) + " |"]
    for method, by in results["cells"].items():
        cells = []
        for level in SPARSITIES:
            cell = by.get(level)
            seeds = "" if not cell or len(cell["completion_by_seed"]) < 2 else \
                " (seeds " + ", ".join("n/a" if v is None else f"{100 * v:.0f}"
                                       for v in cell["completion_by_seed"]) + ")"
            cells.append("n/a" if not cell else percent(cell["completion"]) + seeds)
        lines.append(f"| {method} | " + " | ".join(cells) + " |")
    lines += ["", _verdict(results)]
    if "completion" in figures:
        lines += ["", f"![completion by sparsity]({rel(figures['completion'])})"]
    lines += ["", "Per task type (all sparsities' cells):", "", "| method | sparsity | " + " | ".join(TASKS)
              + " | return | tasks completed / requested |", "|---|---|" + "---|" * (len(TASKS) + 2)]
    for method, by in results["cells"].items():
        for level in SPARSITIES:
            if level in by:
                cell = by[level]
                by_task = " | ".join(percent(cell["completion_by_task"][t]) for t in TASKS)
                lines.append(f"| {method} | {level} | {by_task} | {ci(cell['return'], 1)} | {cell['completed']} / "
                             f"{cell['requested']} |")
    lines += ["", "## Intent-change response delay", "",
              "From a change of intent that brings a new request until the robot starts an action towards it "
              "(docs/scenarios.md); changes the running action already served are counted apart. Study: "
              + ", ".join(f"{t} {v} s" for t, v in STUDY["latency_s"].items())
              + f", median {STUDY['latency_median_s']} s.",
              "", "| method | changes followed | median [q1, q3] | " + " | ".join(f"{t} median" for t in TASKS)
              + " | already served |", "|---|---:|---|" + "---|" * len(TASKS) + "---:|"]
    seconds = lambda v: "n/a" if v is None else f"{v:.2f} s"  # noqa: E731
    for method, lat in results["latency"].items():
        a = lat["all"]
        spread = "n/a" if a["median"] is None else f"{a['median']:.2f} s [{a['q1']:.2f}, {a['q3']:.2f}]"
        lines.append(f"| {method} | {a['n']} | {spread} | "
                     + " | ".join(seconds(lat["by_task"][t]["median"]) for t in TASKS)
                     + f" | {lat['already_served']} |")
    if "latency" in figures:
        lines += ["", f"![response delays]({rel(figures['latency'])})"]
    lines += ["", "## Policy score", "",
              "The probability the agent gave the action it chose, its standard deviation over an episode's "
              f"decisions, mean over the cell's episodes (the study's sigma: {STUDY['score_sd']}; the scripted and "
              "random robots give no probabilities).", "", "| method | " + " | ".join(SPARSITIES) + " |",
              "|---|" + "---|" * len(SPARSITIES)]
    for method, by in results["cells"].items():
        scores = [by.get(level, {}).get("score_sd") for level in SPARSITIES]
        if any(scores):
            lines.append(f"| {method} | " + " | ".join(ci(c, 3) if c else "n/a" for c in scores) + " |")
    if "recognition" in results:
        r = results["recognition"]
        lines += ["", "## Behaviour-category recognition", "",
                  f"The home belief over the five categories, fitted on {r['episodes']} scripted episodes and judged "
                  f"on {r['per_class']} held-out ticks of each category drawn from {r['held_out']} other episodes "
                  f"(held-out ticks per category: "
                  f"{', '.join(f'{n} {k}' for n, k in zip(r['names'], r['held_out_ticks']))}). "
                  f"Accuracy {r['accuracy']:.3f} on the balanced sample, {r['all_ticks_accuracy']:.3f} on every "
                  f"held-out tick. Study: {STUDY['recall_request_help']} on request_help.", "",
                  "| category | " + " | ".join(r["names"]) + " |", "|---|" + "---:|" * len(r["names"]),
                  "| recall | " + " | ".join(number(r["recall"][n]) for n in r["names"]) + " |",
                  "| ticks sampled | " + " | ".join(str(n) for n in r["sampled"]) + " |"]
        if "recognition" in figures:
            lines += ["", f"![category confusion]({rel(figures['recognition'])})"]
    return lines + [""]
