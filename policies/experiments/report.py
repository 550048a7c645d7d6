"""`twin report`: the runs behind docs/results/report.md — trained, evaluated and written up, from one command.

    twin report [--plan full|quick] [--runs DIR] [--out docs/results/report.md] [--jobs 2] [--address HOST:PORT]

1. trains the report's agents as three experiment plans (one per scenario, PLAN below), run by the experiment
   engine as `twin experiment run` runs any plan: into DIR/report-SCENARIO/, checkpointed, resumable (run it
   again and finished runs are kept, stopped ones continued), Ctrl-C stopping cleanly; locally on 127.0.0.1
   with --jobs CPUs, or on a cluster with --address;
2. evaluates them in the co-simulation, with the scripted and random policies beside them on the same seeds:
   reaching at p_right 0, 0.5 and 1 (hand x at the end of the ISI against the optimum 9·(2p − 1), distance
   to the optimal centering position), home at each sparsity level (completion per task type), hallway
   (events handled);
3. fits the home belief over the five behaviour categories and plots its confusion matrix;
4. writes the figures as PNGs beside the Markdown, and every number in DIR/report.json (and beside the figures).

The quick plan runs the same pipeline with tiny budgets, to check it end to end; its numbers mean nothing.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from policies.agents.info import BELIEF_FILE, AgentInfo
from policies.experiments import plan as plans
from policies.experiments.engine import map_calls, ray_session, run_plans
from policies.experiments.figures import number, pyplot, save_figure
from twin.scenarios.user_behaviour import SPARSITY, TASKS

P_RIGHT = (0.0, 0.5, 1.0)

# One plan per scenario. Reaching is warm-started: from scratch, runs of this size never touch a target (the
# reward is a touch). Every run is seed 0 and evaluated once during training on one episode.
PLAN = """[experiment]
name = "report-{scenario}"
scenario = "{scenario}"
description = "twin report's {scenario} runs ({size} plan)."
algorithms = {algorithms}
seeds = [0]

[budget]
{budget}

[train]
belief_episodes = {belief_episodes}
eval_episodes = 1
warm_start = {warm_start}

[conditions]
intent = {intent}

[analysis]
kind = "learning"
"""


@dataclass(frozen=True)
class Size:
    steps: dict[tuple[str, str], int]  # (scenario, algorithm) -> training steps
    episodes: int  # evaluation episodes per condition
    belief_episodes: int  # FMU episodes to fit the category belief on (and the agents' beliefs)


# Full: about an hour on two cores (each run's steps/s is in docs/results/report.md).
SIZES = {"full": Size({("reaching", "ppo"): 300_000, ("reaching", "sac"): 40_000, ("hallway", "ppo"): 20_000,
                       ("home", "ppo"): 10_000}, episodes=3, belief_episodes=8),
         "quick": Size({("reaching", "ppo"): 600, ("reaching", "sac"): 400, ("hallway", "ppo"): 200,
                        ("home", "ppo"): 128}, episodes=1, belief_episodes=1)}
INTENT = {"reaching": (True, False), "hallway": (True,), "home": (True, False)}


def report_plans(size_name: str) -> list[plans.Plan]:
    """The report's plans at one size, as `twin experiment run` would read them from files."""
    size = SIZES[size_name]
    toml = json.dumps  # a JSON list of strings or booleans, or a boolean, is the same in TOML
    out = []
    for scenario, intent in INTENT.items():
        budget = {algo: steps for (s, algo), steps in size.steps.items() if s == scenario}
        text = PLAN.format(scenario=scenario, size=size_name, algorithms=toml(list(budget)),
                           budget="\n".join(f"{algo} = {steps}" for algo, steps in budget.items()),
                           belief_episodes=size.belief_episodes, warm_start=toml(scenario == "reaching"),
                           intent=toml(list(intent)))
        out.append(plans.from_text(text, f"twin report's {scenario} plan"))
    return out


def _report_name(plan: plans.Plan, run: plans.Run) -> str:
    """reaching-ppo, reaching-ppo-no-intent, ...: the names the report's tables and figures use."""
    return f"{plan.scenario}-{run.algo}{'' if run.train.get('intent', True) else '-no-intent'}"


def _evaluate(folder: Path, episodes: int, policy: str | None, overrides: dict[str, Any]) -> dict[str, Any]:
    from policies.agents.evaluate import evaluate

    return evaluate(folder, episodes, seed=2000, policy=policy, overrides=overrides, progress=False)["mean"]


def _category_belief(out: Path, episodes: int) -> dict[str, Any]:
    from policies.belief.fit import fit_belief, plot_confusion

    belief = fit_belief("home", "category", episodes=episodes, held_out=max(1, episodes // 2), seed=0)
    plot_confusion(belief, out)
    return {key: value for key, value in belief.metrics.items() if key != "loss"} | {"names": list(belief.names)}


def report(plan_name: str = "full", runs_dir: Path = Path("runs"), out: Path = Path("docs/results/report.md"),
           jobs: int = 2, address: str | None = None) -> Path:
    """jobs: CPUs of the local Ray the training and evaluation jobs run on (one each), or the cluster at
    `address`: the experiment engine's (policies.experiments.engine), the one way the twin runs experiments."""
    with ray_session(address, jobs):
        return _report(plan_name, Path(runs_dir), Path(out))


def _report(plan_name: str, runs_dir: Path, out: Path) -> Path:
    size = SIZES[plan_name]
    runs_dir, out = runs_dir.absolute(), out.absolute()
    runs_dir.mkdir(parents=True, exist_ok=True)
    figures = out.with_suffix("")  # docs/results/report/ beside docs/results/report.md
    figures.mkdir(parents=True, exist_ok=True)
    suffix = "" if plan_name == "full" else f"-{plan_name}"  # a folder belongs to one plan: sizes apart
    experiments = [(plan, runs_dir / f"{plan.name}{suffix}") for plan in report_plans(plan_name)]
    run_plans(experiments, resume=True)  # what is trained already is kept; a stopped run continues
    runs = {_report_name(plan, run): (plan, run, folder / "runs" / run.name)
            for plan, folder in experiments for run in plan.runs()}
    folders = {name: folder for name, (_, _, folder) in runs.items()}

    calls: list[tuple[str, Callable, tuple]] = [
        ("category", _category_belief, (figures / "home-category-confusion.png", size.belief_episodes))]
    for name, (plan, run, folder) in runs.items():
        intent = run.train.get("intent", True)
        baselines = (None, "scripted", "random") if intent and run.algo == "ppo" else (None,)
        for policy in baselines:
            who = name if policy is None else policy
            if plan.scenario == "reaching":
                for p in P_RIGHT:
                    calls.append((f"reaching|{who}|{p}", _evaluate, (folder, size.episodes, policy, {"p_right": p})))
            elif plan.scenario == "home":
                for level in SPARSITY:
                    calls.append((f"home|{who}|{level}", _evaluate, (folder, size.episodes, policy,
                                                                     {"sparsity": level})))
            else:
                calls.append((f"hallway|{who}|", _evaluate, (folder, size.episodes, policy, {})))
    evaluated = map_calls(calls, "evaluating")

    results: dict[str, Any] = {"plan": plan_name, "episodes": size.episodes, "cpus": os.cpu_count(),
                               "runs": {}, "category_belief": evaluated.pop("category")}
    for name, (plan, run, folder) in runs.items():
        info = AgentInfo.load(folder)
        entry = {"name": name, "scenario": plan.scenario, "algo": run.algo, "intent": info.intent,
                 "steps": run.steps, "warm_start": info.warm_start, "folder": os.path.relpath(folder, runs_dir),
                 "trained_steps": info.steps, "wall_time_s": info.wall_time_s,
                 "steps_per_second": info.steps / info.wall_time_s if info.wall_time_s else None}
        if info.intent:
            from policies.belief.model import IntentBelief

            metrics = IntentBelief.load(folder / BELIEF_FILE).metrics
            entry["belief_accuracy"], entry["prior_accuracy"] = metrics["belief_accuracy"], metrics["prior_accuracy"]
        results["runs"][name] = entry
    for key, mean in evaluated.items():
        scenario, who, condition = key.split("|")
        results.setdefault(scenario, {}).setdefault(who, {})[condition] = mean
    (runs_dir / "report.json").write_text(json.dumps(results, indent=2) + "\n")
    write_markdown(results, folders, out, figures)
    return out


def render(runs_dir: Path = Path("runs"), out: Path = Path("docs/results/report.md")) -> Path:
    """Writes the Markdown and figures again from DIR/report.json and the runs, without running anything."""
    runs_dir, out = Path(runs_dir), Path(out)
    results = json.loads((runs_dir / "report.json").read_text())
    figures = out.with_suffix("")
    figures.mkdir(parents=True, exist_ok=True)
    write_markdown(results, {name: runs_dir / run.get("folder", name) for name, run in results["runs"].items()},
                   out, figures)
    return out


# --- the write-up -------------------------------------------------------------------------------------------

def plot_learning_curves(folders: dict[str, Path], scenario: str, path: Path) -> None:
    from policies.agents.train import episodes

    plt = pyplot()
    figure, axes = plt.subplots(figsize=(7, 4))
    for name, folder in folders.items():
        if not name.startswith(scenario):
            continue
        steps, returns = episodes(folder)
        if len(returns):
            window = max(1, len(returns) // 10)
            smooth = np.convolve(returns, np.ones(window) / window, mode="valid")
            axes.plot(steps[window - 1:], smooth, label=f"{name} (moving average of {window})")
    axes.set_xlabel("training steps")
    axes.set_ylabel("episode return")
    axes.set_title(f"{scenario}: learning curves")
    if axes.lines:
        axes.legend(fontsize=8)
    save_figure(figure, path)


def plot_centering(reaching: dict[str, dict], path: Path) -> None:
    plt = pyplot()
    figure, axes = plt.subplots(figsize=(6, 4.5))
    p = np.array(P_RIGHT)
    axes.plot(p, 9 * (2 * p - 1), "k--", label="optimal 9(2p − 1)")
    for who, by_p in reaching.items():
        x = [by_p[str(q)]["hand_x_at_isi_end"]["second_half"] for q in P_RIGHT]
        axes.plot(p, [np.nan if v is None else v for v in x], "o-", label=who)
    axes.set_xlabel("p_right (second half)")
    axes.set_ylabel("hand x at the end of the ISI (su)")
    axes.set_title("reaching: anticipatory centering")
    axes.legend(fontsize=8)
    save_figure(figure, path)


def plot_completion(home: dict[str, dict], path: Path) -> None:
    plt = pyplot()
    figure, panels = plt.subplots(1, len(TASKS), figsize=(11, 3.8), sharey=True)
    width = 0.8 / max(1, len(home))
    for i, (who, by_level) in enumerate(home.items()):
        for panel, task in zip(panels, TASKS):
            rates = [by_level[level]["completion_rate"].get(task) for level in SPARSITY]
            panel.bar(np.arange(len(SPARSITY)) + i * width, [0 if r is None else r for r in rates], width, label=who)
    for panel, task in zip(panels, TASKS):
        panel.set_xticks(np.arange(len(SPARSITY)) + 0.4 - width / 2, SPARSITY)
        panel.set_title(task)
    panels[0].set_ylabel("completed / requested")
    panels[-1].legend(fontsize=8)
    save_figure(figure, path)


def _observations(results: dict[str, Any]) -> list[str]:
    """What the numbers say, worked out from them (so a new report says it of its own numbers)."""
    lines = []
    reaching = results.get("reaching", {})

    def ends(who):  # hand x at the ISI end at p = 0 and p = 1, second half
        return [reaching[who][str(p)]["hand_x_at_isi_end"]["second_half"] for p in (P_RIGHT[0], P_RIGHT[-1])]

    scripted = ends("scripted") if "scripted" in reaching else None
    for who, by_p in reaching.items():
        if who not in results["runs"] or None in ends(who):
            continue
        low, high = ends(who)
        text = (f"- {who}: touches {by_p['0.5']['targets_touched']:.1f} targets an episode; its hand x at the ISI "
                f"end goes from {low:+.2f} su at p = 0 to {high:+.2f} su at p = 1 (optimum −9 to +9")
        if scripted and None not in scripted:
            beyond = (high - low) - (scripted[1] - scripted[0])
            verdict = ("no centering of its own" if abs(beyond) < 1.0 else
                       "towards the likely side" if beyond > 0 else "away from the likely side")
            text += (f"; scripted {scripted[0]:+.2f} to {scripted[1]:+.2f}): relative to the scripted arm it "
                     f"shifts {beyond:+.2f} su where the optimum shifts +18, {verdict}.")
        lines.append(text if text.endswith(".") else text + ").")
    home = results.get("home", {})
    if "random" in home:
        def done(who):
            m = home[who]["moderate"]
            return sum(m["tasks_completed"].values()), m["episode_return"]

        random_done, random_return = done("random")
        for who in home:
            if who in results["runs"]:
                tasks, ret = done(who)
                lines.append(f"- {who} (moderate sparsity): {tasks:.2f} tasks completed an episode and return "
                             f"{ret:.1f}, against random {random_done:.2f} and {random_return:.1f}, scripted "
                             f"{done('scripted')[0]:.2f} and {done('scripted')[1]:.1f}.")
    hallway = results.get("hallway", {})
    for who in hallway:
        if who in results["runs"] and "random" in hallway:
            lines.append(f"- {who}: return {hallway[who]['']['episode_return']:.2f}, random "
                         f"{hallway['random']['']['episode_return']:.2f}, scripted "
                         f"{hallway['scripted']['']['episode_return']:.2f}.")
    return lines


def write_markdown(results: dict[str, Any], folders: dict[str, Path], out: Path, figures: Path) -> None:
    rel = lambda p: Path(os.path.relpath(p, out.parent)).as_posix()  # noqa: E731
    (figures / "report.json").write_text(json.dumps(results, indent=2) + "\n")
    lines = ["# Results", "",
             f"Produced by `twin report --plan {results['plan']}` on this {results['cpus']}-core machine (no GPU); "
             f"every number is in [{rel(figures / 'report.json')}]({rel(figures / 'report.json')}). "
             f"Evaluations are `twin eval`-style runs of the real "
             f"co-simulation on seeds 2000–{1999 + results['episodes']} ({results['episodes']} episodes per "
             f"condition), deterministic policies; the scripted and random policies run on the same seeds.", "",
             "Budgets: the studies trained for millions of steps; these runs fit in about an hour of this "
             "machine, two at a time, so read them as what that much training gives, not as the studies' "
             "results. Wall time includes the periodic evaluations (a tenth of the run each) and the other "
             "run sharing the machine. The reaching agents start cloned from the scripted arm (`twin train "
             "--warm-start`): from scratch, runs of this size never touched a target.", "",
             *_observations(results), "",
             "## Runs", "",
             "| run | scenario | algorithm | intent | start | steps | wall time | steps/s | belief accuracy (prior) |",
             "|---|---|---|---|---|---:|---:|---:|---|"]
    for name, run in results["runs"].items():
        belief = (f"{run['belief_accuracy']:.3f} ({run['prior_accuracy']:.3f})"
                  if run.get("belief_accuracy") is not None else "—")
        start = "cloned from the scripted policy" if run.get("warm_start") else "from scratch"
        lines.append(f"| {name} | {run['scenario']} | {run['algo'].upper()} | {'yes' if run['intent'] else 'no'} | "
                     f"{start} | {run['trained_steps']} | {run['wall_time_s'] / 60:.1f} min | "
                     f"{number(run['steps_per_second'], 0)} | {belief} |")
    lines += ["", "## Learning curves", ""]
    for scenario in ("reaching", "hallway", "home"):
        path = figures / f"{scenario}-learning-curves.png"
        plot_learning_curves(folders, scenario, path)
        lines.append(f"![{scenario} learning curves]({rel(path)})")
    if "reaching" in results:
        path = figures / "reaching-centering.png"
        plot_centering(results["reaching"], path)
        lines += ["", "## Reaching: anticipatory centering", "",
                  "Hand x at the end of the inter-stimulus interval in the episode's second half, where "
                  "P(x = +9) = p_right, against the optimum 9·(2p − 1) su, and the mean Euclidean distance "
                  "from the hand to the optimal centering position (9·(2p − 1), 9, 0) su.", "",
                  "| policy | " + " | ".join(f"x at p={p} (opt {9 * (2 * p - 1):+.0f})" for p in P_RIGHT) + " | "
                  + " | ".join(f"distance p={p}" for p in P_RIGHT) + " | targets touched (p=0.5) |",
                  "|---|" + "---:|" * (2 * len(P_RIGHT) + 1)]
        for who, by_p in results["reaching"].items():
            xs = [number(by_p[str(p)]["hand_x_at_isi_end"]["second_half"]) for p in P_RIGHT]
            ds = [number(by_p[str(p)]["centering_distance"]["second_half"]) for p in P_RIGHT]
            half = by_p["0.5"]
            lines.append(f"| {who} | " + " | ".join(xs + ds)
                         + f" | {number(half['targets_touched'], 1)} of {number(half['targets_presented'], 1)} |")
        lines += ["", f"![reaching centering]({rel(path)})"]
    if "home" in results:
        path = figures / "home-completion.png"
        plot_completion(results["home"], path)
        lines += ["", "## Home assistant: completion per task type and sparsity level", "",
                  "Completed / requested tasks summed over the episodes; the agents were trained at moderate "
                  "sparsity.", "",
                  "| policy | sparsity | " + " | ".join(TASKS) + " | return |", "|---|---|" + "---:|" * 4]
        for who, by_level in results["home"].items():
            for level in SPARSITY:
                m = by_level[level]
                lines.append(f"| {who} | {level} | " + " | ".join(number(m["completion_rate"].get(t)) for t in TASKS)
                             + f" | {number(m['episode_return'], 1)} |")
        lines += ["", f"![home completion]({rel(path)})"]
    if "hallway" in results:
        lines += ["", "## Hallway", "", "| policy | block | guide | greet | collisions | time to goal (s) | return |",
                  "|---|---:|---:|---:|---:|---:|---:|"]
        for who, by in results["hallway"].items():
            m = by[""]
            handled = [f"{number(m['events_handled'][e], 2)}/{number(m['events_presented'][e], 2)}"
                       for e in ("block", "guide", "greet")]
            lines.append(f"| {who} | " + " | ".join(handled)
                         + f" | {number(m['collisions'], 2)} | {number(m['time_to_goal_s'], 1)}"
                         f" | {number(m['episode_return'], 2)} |")
    category = results["category_belief"]
    lines += ["", "## Intent recognition: the five behaviour categories", "",
              f"The home belief over {', '.join(category['names'])}, fitted on {category['train_episodes']} FMU "
              f"episodes and scored on {category['held_out_episodes']} held-out ones: belief accuracy "
              f"{category['belief_accuracy']:.3f}, likelihood network alone {category['network_accuracy']:.3f}, "
              f"prior (always '{category['prior_guess']}') {category['prior_accuracy']:.3f}.", "",
              f"![category confusion]({rel(figures / 'home-category-confusion.png')})", ""]
    out.write_text("\n".join(lines))
