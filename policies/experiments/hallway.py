"""Seed 001's study as a plan (`[analysis] kind = "hallway"`): demonstrations, MaxEnt IRL cross-validated
offline, DQN on the learned reward and the closed-loop comparison, each stage as Ray tasks.

    [demonstrations]   episodes = 122, seed = 0   `twin record hallway`: the dataset, once
    [irl]              named cross-validations, each `twin irl`/`twin bc`'s options:
                       NAME = {learner = "linear"|"ann"|"bc", classes = 7|3, adjust, oversample, history,
                               epochs, folds, split = "episodes"|"rows"}
    [reward]           the reward the plan's DQN runs learn on, fitted on the whole dataset (learner =
                       "linear"|"ann", oversample = true|false, epochs, history = true|false|[names]:
                       history columns (true: the two of twin irl --history), which the DQN sees too;
                       log_policy = true: the DQN's step reward is log pi(a | s), twin dqn --log-policy;
                       advantage = true: it is R(s, a) - max_a' R(s, a'), twin dqn --advantage;
                       warm_start = true: the DQNs are fitted to the reward at the states it was fitted
                       on first, twin dqn --warm-start; supervised = true: and held to it while they
                       learn, twin dqn --supervised); the cloned forest (policies.agents.bc), fitted
                       on the whole dataset's study features alike, plays beside them
    [dagger]           rounds = 0: DAgger's aggregation (Ross et al. 2011) before the runs train. Each round
                       a learner drives `episodes` episodes (learner = "reward": the last reward's argmax
                       sound; "dqn": a DQN trained on it, seed 0, the plan's DQN budget), the demonstrator
                       labels the states it visits (twin record --policy, beta: the chance a step plays
                       the demonstrator's sound), and the reward is fitted again on the demonstrations
                       and every round so far; the runs learn on the last
    algorithms         "dqn" (on that reward: twin dqn) and "ppo" (on the hand-written reward: twin train)
    [evaluation]       episodes = N: every trained agent and the demonstrator, scripted and random robots,
                       the cloned forest and the reward's own argmax sound, closed loop on the same seeds
                       (EVAL_SEED on)

The output folder adds demonstrations/ (the Minari dataset), reward/, bc/, irl/NAME/ (results.json and the
per-epoch figures, the study's Figures 13-17), dagger/ (round-K/: a round's dataset; reward-K/: the reward
fitted on the demonstrations and rounds 1..K, the last being reward/; dqn-K/ with learner "dqn") and
evaluations/NAME.json to an experiment's. `prepare`
records and fits what is missing before the runs train, `evaluate` plays what is missing after; both keep
what they did, so `--resume` and `twin experiment render` redo nothing.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from policies.experiments.analysis import mean_ci
from policies.experiments.figures import ci, pyplot, save_figure
from policies.experiments.hallway_rewards import demonstrations, reward_datasets, round_reward, train_dqn
from policies.experiments.plan import Plan, step_reward
from twin.scenarios.user_behaviour import EVENTS

EVAL_SEED = 1000  # closed-loop evaluation episodes' first seed (the demonstrations are recorded from 0 on)
DAGGER_SEED = 10_000  # DAgger's round K drives the episodes seeded K * DAGGER_SEED on
# bc: the cloned forest in bc/ (prepare fits it); reward: the DQN's reward's own argmax sound, no learning
BASELINES = ("demonstrator", "scripted", "random", "bc", "reward")
# the write-up's words for the DQN's step reward (plan.step_reward)
STEP_REWARD_PHRASES = {"reward": "", "log_policy": "; the step reward is its log pi(a | s)",
                       "advantage": "; the step reward is its advantage R(s, a) - max_a' R(s, a')"}
# Seed 001's figures (section 4.3): 3-class macro precision after the adjustment passes 0.4; no_sound 92 %.
STUDY = {"macro_precision_3_adjusted": "> 0.4", "no_sound": 0.919}


def history_phrase(history) -> str:
    """The write-up's words for a reward's history features (a plan's `history`)."""
    from policies.irl.dataset import DEFAULT_HISTORY, history_of

    names = history_of(history)
    if not names:
        return ""
    if names == DEFAULT_HISTORY:
        return ", with the two history features"
    return f", with the history features {', '.join(names)} (docs/learning.md)"


def _record(plan: Plan, out: Path) -> None:
    from policies.record import record

    folder = Path(out) / "demonstrations"
    shutil.rmtree(folder, ignore_errors=True)  # a recording stopped half-way is no dataset
    record(plan.study["demonstrations"]["episodes"], folder, plan.study["demonstrations"]["seed"],
           config_path=str(_config_file(out)), progress=False)


def _fit_reward(plan: Plan, out: Path) -> str:
    """The runs' reward: fitted on the demonstrations, then, each of [dagger]'s rounds, on them and the
    states the last reward's learner visited, labelled by the demonstrator. What is saved already is kept."""
    from policies.irl import dataset, reward
    from policies.record import record

    r, d = plan.study["reward"], plan.study["dagger"]
    for k in range(d["rounds"] + 1):
        datasets = reward_datasets(out, k)
        if k and not (datasets[-1] / "data").is_dir():
            folder = datasets[-1].parent.parent
            shutil.rmtree(folder, ignore_errors=True)  # a recording stopped half-way is no dataset
            record(d["episodes"], folder, k * DAGGER_SEED, config_path=str(_config_file(out)), progress=False,
                   policy=str(_round_learner(plan, out, k - 1)), beta=d["beta"])
        folder = round_reward(plan.study, out, k)
        if not (folder / reward.REWARD_JSON).is_file():
            demos = dataset.load(datasets, with_history=r["history"])
            reward.fit_whole(demos, r["learner"], r["epochs"], seed=0, oversampled=r["oversample"]).save(folder)
    return str(round_reward(plan.study, out, d["rounds"]))


def _round_learner(plan: Plan, out: Path, k: int) -> Path:
    """Who drives DAgger's round k + 1: reward-k itself (its argmax sound), or a DQN trained on it."""
    if plan.study["dagger"]["learner"] == "reward":
        return round_reward(plan.study, out, k)
    agent = Path(out) / "dagger" / f"dqn-{k}"
    train_dqn(plan.study, out, k, agent, plan.budget["dqn"], seed=0, config=_config_file(out))
    return agent


def _cross_validate(plan: Plan, out: Path, name: str) -> str:
    from policies.irl import dataset, study

    options = dict(plan.study["irl"][name])
    demos = dataset.load(demonstrations(out), with_history=options.pop("history", False))
    learner = options.pop("learner")
    epochs = options.pop("epochs", study.EPOCHS[learner])
    result = study.cross_validate(demos, study.Options(learner=learner, epochs=epochs, seed=0, **options),
                                  progress=False)
    folder = Path(out) / "irl" / name
    study.plot(result, folder)
    (folder / "results.json").write_text(json.dumps(result, indent=1) + "\n")
    return str(folder)


def _clone(plan: Plan, out: Path) -> str:
    from policies.agents.bc.sound import fit

    return str(fit(demonstrations(out), Path(out) / "bc", seed=0, oversampled=plan.study["reward"]["oversample"],
                   config=str(_config_file(out))))


def _config_file(out: Path) -> Path:
    """The plan's hallway configuration, which the recording and the baselines play in (_write_config)."""
    return Path(out) / "evaluations" / "config.toml"


def _write_config(plan: Plan, out: Path) -> None:
    """Writes _config_file, before the tasks that read it start."""
    from twin import config as configuration
    from twin import scenarios

    cls = scenarios.get("hallway")
    path = _config_file(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(configuration.dump(configuration.replace(cls.config_class(), **plan.config), cls.name, cls.title))


def prepare(plan: Plan, out: Path, address: str | None = None, progress: bool = True) -> None:
    """Records the demonstrations, then fits the DQN's reward and the cloned forest and runs the
    cross-validations, what is missing of them, as Ray tasks."""
    from policies.experiments.engine import map_calls, ray_session

    out = Path(out)
    _write_config(plan, out)
    record = not (demonstrations(out) / "data").is_dir()
    # the reward first: with DAgger's rounds it is the longest call
    calls = [] if (out / "reward" / "reward.json").is_file() else [("reward", _fit_reward, (plan, out))]
    calls += [] if (out / "bc" / "agent.json").is_file() else [("bc", _clone, (plan, out))]
    calls += [(name, _cross_validate, (plan, out, name)) for name in plan.study["irl"]
              if not (out / "irl" / name / "results.json").is_file()]
    if not (record or calls):
        return  # all done: no Ray to start
    with ray_session(address):
        if record:
            map_calls([("demonstrations", _record, (plan, out))], "recording", progress=progress)
        if calls:
            map_calls(calls, "fitting", progress=progress)


def _play(plan: Plan, out: Path, who: str, path: str, seed: int = EVAL_SEED) -> str:
    """One closed-loop evaluation: a trained agent (a run's name) or a baseline, on the plan's seeds (the
    plan's episodes from `seed`)."""
    import torch

    torch.set_num_threads(1)
    episodes = plan.evaluation["episodes"]
    if who == "demonstrator":
        from policies.agents.dqn.reference import summaries
        from twin import scenarios

        runs = summaries(scenarios.get("hallway").configure(str(_config_file(out))),
                         [seed + n for n in range(episodes)])
    else:
        from policies.agents.evaluate import evaluate

        # a reward's argmax sound (GreedyRewardPolicy), a baseline robot, or a trained agent
        rounds = range(plan.study["dagger"]["rounds"])
        rewards = {f"reward-{k}": round_reward(plan.study, out, k) for k in rounds}
        policy = str({"reward": out / "reward", **rewards}.get(who, who))
        agents = {"bc": out / "bc", **{f"dqn-{k}": out / "dagger" / f"dqn-{k}" for k in rounds}}
        folder = agents.get(who, None if who in _baselines(plan) else out / "runs" / who)
        result = evaluate(folder, episodes, seed=seed, policy=None if folder else policy, progress=False,
                          scenario="hallway", config=None if folder else str(_config_file(out)))
        runs = result["runs"]
    keys = ("events_presented", "events_handled", "sound_precision", "sound_recall", "collisions", "time_to_goal_s",
            "episode_return")
    Path(path).write_text(json.dumps({"episodes": episodes, "seed": seed,
                                      "summaries": [{k: r.get(k) for k in keys} for r in runs]}) + "\n")
    return path


def _baselines(plan: Plan) -> list[str]:
    """What plays beside the trained runs: BASELINES and, with DAgger, each earlier round's reward's argmax
    (reward-K) and, if DQNs drove, each round's DQN (dqn-K)."""
    d = plan.study["dagger"]
    return [*BASELINES, *(f"reward-{k}" for k in range(d["rounds"])),
            *(f"dqn-{k}" for k in range(d["rounds"] if d["learner"] == "dqn" else 0))]


def _evaluations(plan: Plan, out: Path) -> dict[str, Path]:
    folder = Path(out) / "evaluations"
    return {who: folder / f"{who}.json" for who in [*_baselines(plan), *(r.name for r in plan.runs())]}


def _kept(path: Path, plan: Plan) -> bool:
    return path.is_file() and json.loads(path.read_text()).get("episodes") == plan.evaluation["episodes"]


def evaluate(plan: Plan, out: Path, address: str | None = None, progress: bool = True) -> None:
    """Plays the closed-loop evaluations not kept yet, of the baselines and the trained runs."""
    from policies.experiments.engine import map_calls, ray_session, trained_runs

    out = Path(out)
    trained, baselines = trained_runs(plan, out), _baselines(plan)
    calls = [(who, _play, (plan, out, who, str(path))) for who, path in _evaluations(plan, out).items()
             if not _kept(path, plan) and (who in baselines or who in trained)]
    if calls:
        _write_config(plan, out)
        with ray_session(address):
            map_calls(calls, "evaluating", progress=progress)


# --- the analysis -----------------------------------------------------------------------------------

def _macro(values: dict) -> float | None:
    present = [v for v in values.values() if v is not None]
    return float(np.mean(present)) if present else None


def _closed_loop(summaries: list[dict]) -> dict[str, Any]:
    """A policy's closed-loop figures over its episodes, each with its 95 % interval."""
    return {"episodes": len(summaries),
            "handled": {e: mean_ci([s["events_handled"][e] / max(s["events_presented"][e], 1) for s in summaries])
                        for e in EVENTS},
            "macro_precision": mean_ci([_macro(s["sound_precision"]) for s in summaries]),
            "macro_recall": mean_ci([_macro(s["sound_recall"]) for s in summaries]),
            "collisions": mean_ci([s["collisions"] for s in summaries]),
            "goal_reached": sum(s["time_to_goal_s"] is not None for s in summaries),
            "time_to_goal_s": mean_ci([s["time_to_goal_s"] for s in summaries]),
            "task_return": mean_ci([s["episode_return"] for s in summaries])}


def analyse(plan: Plan, out: Path) -> dict[str, Any]:
    out = Path(out)
    results: dict[str, Any] = {"irl": {}, "closed_loop": {}, "missing": []}
    for name in plan.study["irl"]:
        path = out / "irl" / name / "results.json"
        if path.is_file():
            r = json.loads(path.read_text())
            results["irl"][name] = {"options": r["options"], "epochs": r["epochs"], "final": r["final"],
                                    "features": r["features"], "steps": r["steps"], "episodes": r["episodes"],
                                    "class_balance": r["class_balance"], "wall_time_s": r["wall_time_s"],
                                    "curves": [str(p) for p in sorted((out / "irl" / name).glob("*.png"))]}
        else:
            results["missing"].append(f"irl/{name}")
    groups: dict[str, list[dict]] = {}
    rounds: dict[str, dict] = {}  # DAgger's: each round's reward's argmax and DQN, closed loop
    dagger = set(_baselines(plan)) - set(BASELINES)
    for who, path in _evaluations(plan, out).items():
        if not _kept(path, plan):
            results["missing"].append(f"evaluations/{who}")
            continue
        summaries = json.loads(path.read_text())["summaries"]
        if who in dagger:
            rounds[who] = _closed_loop(summaries)
            continue
        series = who if who in BASELINES else who.rsplit("-seed", 1)[0]
        groups.setdefault(series, []).append(summaries)
        if who not in BASELINES:
            results["closed_loop"][who] = _closed_loop(summaries)
    for series, lists in groups.items():  # a method over its seeds' episodes together
        results["closed_loop"][f"{series} (all)" if series not in BASELINES else series] = \
            _closed_loop([s for g in lists for s in g])
    d = plan.study["dagger"]
    if d["rounds"]:
        last = {"reward": results["closed_loop"].get("reward"), "dqn": results["closed_loop"].get("dqn-seed0")}
        results["dagger"] = [{"round": k, "episodes": plan.study["demonstrations"]["episodes"] + k * d["episodes"],
                              "closed_loop": rounds.get(f"reward-{k}") if k < d["rounds"] else last["reward"],
                              "dqn": (rounds.get(f"dqn-{k}") if k < d["rounds"] else last["dqn"])
                              if d["learner"] == "dqn" else None}
                             for k in range(d["rounds"] + 1)]
    return results


def plot(results: dict[str, Any], folder: Path) -> dict[str, Path]:
    """Events handled and sound macro precision per policy, closed loop (95 % intervals); the IRL runs'
    per-epoch curves copied beside it (irl-NAME-accuracy.png, ...)."""
    figures = {}
    for name, r in results["irl"].items():
        for curve in map(Path, r["curves"]):
            figures[f"irl/{name}/{curve.stem}"] = Path(folder) / f"irl-{name}-{curve.name}"
            if curve.resolve() != figures[f"irl/{name}/{curve.stem}"].resolve():
                shutil.copy(curve, figures[f"irl/{name}/{curve.stem}"])
    rounds = results.get("dagger", [])
    if any(r["closed_loop"] or r["dqn"] for r in rounds):
        figures["dagger"] = Path(folder) / "hallway-dagger.png"
        _plot_rounds(rounds, figures["dagger"])
    rows = {name: c for name, c in results["closed_loop"].items() if name in BASELINES or name.endswith("(all)")}
    if not rows:
        return figures
    plt = pyplot()
    figure, axes = plt.subplots(1, 2, figsize=(11, 4))
    names = list(rows)
    for i, event in enumerate(EVENTS):
        cells = [rows[n]["handled"][event] for n in names]
        axes[0].bar(np.arange(len(names)) + (i - 1) * 0.25, [c["mean"] or 0 for c in cells], 0.25, label=event)
    axes[0].set_ylabel("share of the events handled")
    axes[0].legend(fontsize=8)
    precision = [rows[n]["macro_precision"] for n in names]
    axes[1].bar(range(len(names)), [c["mean"] or 0 for c in precision],
                yerr=[0 if c["ci"] is None else c["ci"][1] - c["mean"] for c in precision], capsize=3)
    axes[1].axhline(0.8, color="tab:red", ls="--", lw=0.8, label="the issue's 0.8")
    axes[1].set_ylabel("sound macro precision against the demonstrator")
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.set_xticks(range(len(names)), [n.replace(" (all)", "") for n in names], rotation=20, ha="right", fontsize=8)
    figures["closed_loop"] = Path(folder) / "hallway-closed-loop.png"
    save_figure(figure, figures["closed_loop"])
    return figures


def _plot_rounds(rounds: list[dict], path: Path) -> None:
    """DAgger's rounds: the events the round's reward's argmax (and DQN, if DQNs drove) handles, and its
    sound macro precision with its 95 % interval."""
    plt = pyplot()
    panels = [(key, title) for key, title in (("closed_loop", "the reward's argmax"), ("dqn", "its DQN, seed 0"))
              if any(r.get(key) for r in rounds)]
    figure, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 4), squeeze=False)
    for ax, (key, title) in zip(axes[0], panels):
        played = [r for r in rounds if r.get(key)]
        x = [r["round"] for r in played]
        for event in EVENTS:
            ax.plot(x, [r[key]["handled"][event]["mean"] for r in played], marker="o", label=f"{event} handled")
        precision = [r[key]["macro_precision"] for r in played]
        ax.errorbar(x, [c["mean"] for c in precision], capsize=3, color="black", label="sound macro precision",
                    yerr=[[0 if c["ci"] is None else c["mean"] - c["ci"][0] for c in precision],
                          [0 if c["ci"] is None else c["ci"][1] - c["mean"] for c in precision]])
        ax.axhline(0.8, color="tab:red", ls="--", lw=0.8)
        ax.set_xticks([r["round"] for r in rounds])
        ax.set_xlabel("DAgger round (0: the demonstrations alone)")
        ax.set_title(f"{title}, closed loop", fontsize=10)
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=8)
    save_figure(figure, path)


def markdown(plan: Plan, results: dict[str, Any], figures: dict[str, Path], rel) -> list[str]:
    def interval(entry):
        return "n/a" if entry is None else f"{entry['mean']:.3f} [{entry['low']:.3f}, {entry['high']:.3f}]"

    demos = plan.study["demonstrations"]
    lines = ["## Offline: MaxEnt IRL and behaviour cloning, cross-validated", "",
             f"On {demos['episodes']} demonstrated episodes (seeds {demos['seed']} on, `demonstrations/`). The last "
             "epoch's figures, the mean over the folds with a 95 % t interval over the fold values; the "
             f"study: macro precision over 3 adjusted classes {STUDY['macro_precision_3_adjusted']}.", ""]
    if results["missing"]:
        lines += [f"**Not done yet:** {', '.join(results['missing'])}.", ""]
    lines += ["| run | options | accuracy | macro precision, 7 sounds | macro precision, 3 classes | time |",
              "|---|---|---|---|---|---|"]
    for name, r in results["irl"].items():
        o, f = r["options"], r["final"]
        past = [c.removeprefix("history.") for c in r["features"] if c.startswith("history")]
        named = [c for c in past if c != "history"]  # results.json before the history had names: "history"
        options = ", ".join(f"{k} {v}" for k, v in o.items() if k in ("learner", "classes", "adjust", "oversample",
                                                                       "split", "folds")) + f", {r['epochs']} epochs" \
            + (", history" if past else "") + (f" ({', '.join(named)})" if named else "")
        seven = interval(f["macro_precision"]) if o["classes"] == 7 else "–"
        three = interval(f.get("macro_precision_3") if o["classes"] == 7 else f["macro_precision"])
        lines.append(f"| {name} | {options} | {interval(f['accuracy'])} | {seven} | {three} | "
                     f"{r['wall_time_s']:.0f} s |")
    lines.append("")
    for key, path in figures.items():
        if key.startswith("irl/"):
            lines.append(f"![{key[4:].replace('/', ': ')}]({rel(path)})")
    r, rounds = plan.study["reward"], plan.study["dagger"]["rounds"]
    fitted_on = f"demonstrations and DAgger's {rounds} rounds (below)" if rounds else "whole dataset"
    lines += ["", "## Closed loop: DQN on the learned reward", "",
              f"The DQN runs learn on the {'linear' if r['learner'] == 'linear' else 'ANN'} reward fitted on the "
              f"{fitted_on} ({r['epochs']} {'iterations' if r['learner'] == 'linear' else 'epochs'}, "
              f"{'oversampled' if r['oversample'] else 'not oversampled'}"
              f"{history_phrase(r['history'])}; `reward/`"
              f"{STEP_REWARD_PHRASES[step_reward(r)]}"
              f"{'; each Q-network first fitted to it at every state it was fitted on' if r['warm_start'] else ''}"
              f"{', and held to that fit by a supervised term of its loss while it learns' if r['supervised'] else ''}"
              "), choosing the sound while "
              "the scripted baseline moves; PPO runs, if the plan has them, learn on the hand-written reward; bc is "
              "the cloned forest fitted on the whole dataset (as oversampled as the reward), the same motion; "
              "reward is that reward's own argmax sound at every step, no learning (what a learner on it would do "
              "if its sound did not change what comes next). "
              f"Every policy plays {plan.evaluation['episodes']} episodes on the seeds {EVAL_SEED:,} on. Handled: "
              "the share of the presented events handled; macro precision and recall against the demonstrator's "
              "sounds, per episode, then the mean over episodes; 95 % t intervals. A method's `(all)` row pools "
              "its seeds' episodes.", "",
              "| policy | " + " | ".join(EVENTS) + " | sound macro precision | macro recall | collisions | goal "
              "reached | time to goal, s | task return |", "|---|" + "---|" * (len(EVENTS) + 6)]
    for name, c in results["closed_loop"].items():
        lines.append(f"| {name} | " + " | ".join(ci(c["handled"][e]) for e in EVENTS)
                     + f" | {ci(c['macro_precision'], 3)} | {ci(c['macro_recall'], 3)} | {ci(c['collisions'])} | "
                       f"{c['goal_reached']}/{c['episodes']} | {ci(c['time_to_goal_s'], 1)} | "
                       f"{ci(c['task_return'])} |")
    lines += ["", _verdict(results["closed_loop"])]
    if "closed_loop" in figures:
        lines += ["", f"![closed loop]({rel(figures['closed_loop'])})"]
    if results.get("dagger"):
        lines += ["", *_dagger_markdown(plan, results["dagger"], figures, rel)]
    return lines + [""]


def _dagger_markdown(plan: Plan, rounds: list[dict], figures: dict[str, Path], rel) -> list[str]:
    d = plan.study["dagger"]
    driver = "the last round's reward's argmax sound" if d["learner"] == "reward" else \
        "a DQN trained on the last round's reward (seed 0, the plan's DQN budget)"
    lines = ["## DAgger: the demonstrator labels the learner's states", "",
             f"Each of {d['rounds']} rounds (Ross, Gordon & Bagnell 2011), {driver} drove {d['episodes']} episodes "
             f"(seeds from {DAGGER_SEED:,} × the round on; beta {d['beta']:g}: the chance a step played the "
             "demonstrator's sound), the demonstrator labelled every state it visited, and the reward was fitted "
             "again on the demonstrations and every round so far (`dagger/`); the DQN runs learn on the last "
             "(`reward/`). Closed loop on the evaluation seeds, each round's reward's own argmax sound"
             + (" and the DQN trained on it (seed 0; the last round's is the run dqn-seed0)" if d["learner"] == "dqn"
                else "") + ":", ""]
    who = [("closed_loop", "argmax")] + ([("dqn", "DQN")] if d["learner"] == "dqn" else [])
    lines += ["| round | episodes fitted on | " + " | ".join(f"{name}: {e}" for _, name in who for e in EVENTS)
              + " | " + " | ".join(f"{name}: sound macro precision" for _, name in who) + " |",
              "|---|---|" + "---|" * (len(who) * (len(EVENTS) + 1))]
    for r in rounds:
        handled = [ci(r[key]["handled"][e]) if r[key] else "not played" for key, _ in who for e in EVENTS]
        precision = [ci(r[key]["macro_precision"], 3) if r[key] else "not played" for key, _ in who]
        lines.append(f"| {r['round']} | {r['episodes']} | " + " | ".join(handled + precision) + " |")
    if "dagger" in figures:
        lines += ["", f"![DAgger rounds]({rel(figures['dagger'])})"]
    return lines


def _verdict(loop: dict[str, Any]) -> str:
    """Issue 15's closed-loop goal, said plainly: every event handled as often as the demonstrator, and sound
    macro precision against it of at least 0.8."""
    reference = loop.get("demonstrator")
    learners = [n for n in loop if n.endswith("(all)")]
    if reference is None or not learners:
        return "**The closed-loop goal:** not evaluated yet."

    def met(c):
        return (c["macro_precision"]["mean"] is not None and c["macro_precision"]["mean"] >= 0.8
                and all(c["handled"][e]["mean"] >= reference["handled"][e]["mean"] for e in EVENTS))

    winners = [n for n in learners if met(loop[n])]
    return ("**The closed-loop goal** (every event handled as often as the demonstrator, sound macro precision "
            f"≥ 0.8) **is {'met by ' + ', '.join(winners) if winners else 'not met by any learner'}**.")
