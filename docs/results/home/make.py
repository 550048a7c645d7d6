"""Writes docs/results/home.md and its figures from the `twin eval` JSON files beside this script.

The JSON files come from (seeds 1-8, each an episode of 3000 control steps, 5 simulated minutes):

    twin eval --scenario home --policy P --sparsity S --episodes 8 --seed 1 --json P-S.json
    twin eval --scenario home --policy scripted --config home-interruptible.toml --sparsity S \\
        --episodes 8 --seed 1 --json scripted-interruptible-S.json

for P in scripted, random and S in light, moderate, heavy; home-interruptible.toml is `twin config show
home` with decision_period = 1.0. Run: python docs/results/home/make.py
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib
import numpy as np
from scipy import stats

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
SPARSITY = ("light", "moderate", "heavy")
TERMS = ("success", "emotion", "load", "idle")
# eq. (2) as printed with the twin's first weights: lambda_1 = 1, lambda_2 = 0.3, b = 0 (the other two unchanged)
PRINTED = {"success": 1.0 / 10.0, "emotion": 0.3 / 0.1}


def load(name: str) -> dict:
    return json.loads((HERE / f"{name}.json").read_text())


def interval(values) -> tuple[float, float]:
    values = np.asarray(values, dtype=float)
    half = stats.t.ppf(0.975, len(values) - 1) * values.std(ddof=1) / np.sqrt(len(values))
    return float(values.mean()), float(half)


def printed_return(run: dict) -> float:
    """The episode's return under eq. (2) as printed: the same episode (no policy here reads the reward),
    its terms re-weighted, f_emo uncentred (b = 0 adds 0.5 lambda_2 on every step with feedback)."""
    t = run["return_terms"]
    feedback_steps = run["feedback_fraction"] * run["steps"]
    return (t["success"] * PRINTED["success"] + (t["emotion"] / 0.1 + 0.5 * feedback_steps) * 0.3
            + t["load"] + t["idle"])


def completion(runs: list[dict]) -> str:
    done = sum(sum(r["tasks_completed"].values()) for r in runs)
    asked = sum(sum(r["tasks_requested"].values()) for r in runs)
    return f"{done}/{asked} = {done / asked:.2f}"


def fmt(pair) -> str:
    return f"{pair[0]:.1f} ± {pair[1]:.1f}"


def main() -> None:
    lines = ["# The home scenario: the reward, interruptible actions, the baselines", "",
             "Written by [home/make.py](home/make.py) from `twin eval` runs (the commands are in its docstring): "
             "the scripted and random policies, 8 episodes each (seeds 1-8, 3000 control steps = 300 s), per "
             "sparsity. ± is the half-width of the 95 % interval over the 8 episodes (Student's t). The same "
             "seeds give the same episodes under every reward, since neither policy reads the reward; so eq. (2) "
             "as printed is the same episodes' terms re-weighted.", "",
             "## The reward", "",
             "Eq. (2) keeps its form; the twin's weights are now λ1 = 10, λ2 = 0.1, λ3 = 0.5, λ4 = 0.1, with f_emo "
             "centred on b = 0.5 (the study's \"removing the individual neutral baseline\"; the study gives no λ). "
             "As first set (λ1 = 1, λ2 = 0.3, b = 0) the emotion term was almost all of the return, and of the "
             "difference between the policies; task success added 0.2-7 an episode.", "",
             "| sparsity | policy | return, eq. (2) as printed | return, now | success | emotion | load | idle "
             "| tasks completed |", "|---|---|---|---|---|---|---|---|---|"]
    returns = {}
    for sparsity in SPARSITY:
        for policy in ("scripted", "random"):
            result = load(f"{policy}-{sparsity}")
            runs = result["runs"]
            now = interval([r["episode_return"] for r in runs])
            printed = interval([printed_return(r) for r in runs])
            terms = [interval([r["return_terms"][t] for r in runs]) for t in TERMS]
            returns[(sparsity, policy)] = (now, printed)
            lines.append(f"| {sparsity} | {policy} | {fmt(printed)} | {fmt(now)} | "
                         + " | ".join(fmt(t) for t in terms) + f" | {completion(runs)} |")
    lines += ["", "Terms: what each added to the return now (λ times the summed signal, on the steps with "
              "feedback). Tasks completed: all requests of the 8 episodes. They hardly change with the sparsity, "
              "and not at all for the random policy: sparsity only drops feedback, which neither policy needs to "
              "act (the scripted one drops a request early on success feedback), so the same seeds give the "
              "same episodes. Only a policy that learns from the feedback can be told apart by sparsity.", ""]
    for sparsity in SPARSITY:
        (s_now, s_old), (r_now, r_old) = returns[(sparsity, "scripted")], returns[(sparsity, "random")]
        lines.append(f"- {sparsity}: scripted − random = {s_now[0] - r_now[0]:.1f} now, "
                     f"{s_old[0] - r_old[0]:.1f} as printed; of the difference now, success makes "
                     f"{_share(sparsity):.0%}.")
    lines += ["", "Beside the study: its method completes 87.27-90.08 % of tasks at light sparsity (navigation), "
              "84 % at moderate and 78.14 % at heavy. The scripted policy here completes 74-77 %, the random one "
              "33 %; neither is the study's learnt policy, and no learnt home policy is measured on this page "
              "(no experiment plan has run: these are fixed policies, so there is no training budget), so the "
              "study's completion is neither reproduced nor refuted here.",
              "", "Both rewards rank the scripted policy above the random one at every sparsity, with intervals "
              "apart. What changed is why: as printed, the difference was the person's mood summed over "
              "hundreds of feedback steps, on top of about 180 (moderate) that any policy collects; now "
              "two thirds of it is tasks completed, and a policy that does nothing useful scores about 0.",
              "", "![returns](home/returns.png)", ""]
    lines += _interruptible()
    lines += ["## The study as an experiment plan: under way", "",
              "[home-study.toml](../../configs/experiments/home-study.toml) (a cluster: 5 seeds, 1,000,000 "
              "decisions a run) and [home-study-local.toml](../../configs/experiments/home-study-local.toml) "
              "(this machine: 2 seeds, 10,240 decisions a run) train the full method (belief, "
              "automaton, long-term value, history GRU, action embedding, soft update, safe KL) and each of "
              "no intent, no automaton, no long-term value, no safe KL and plain PPO at light, moderate and "
              "heavy sparsity, with interruptible actions. Their analysis (`[analysis] kind = \"home\"`, "
              "docs/experiments.md) plays every trained agent 25 (cluster: 10) evaluation episodes at its "
              "sparsity, 50 a cell over the seeds, and the scripted and random robots 50 at each; it reports "
              "completion per task type and sparsity with intervals, the response-delay distribution, the "
              "policy score's spread and the category recognition. The local plan's runs have not all "
              "finished, so nothing here yet says how a learnt policy compares with the scripted one or with "
              "the study's 78 % at heavy sparsity.", "",
              "Its recognition job is done (`policies.experiments.home`: the home belief over the five "
              "categories fitted on 16 scripted episodes, judged on 50 held-out ticks of each category from 8 "
              "other episodes, one fit): recall request_help 0.98, idle 0.64, urgent 0.98, chatting 0.88, busy "
              "0.28; accuracy 0.75 on the balanced sample, 0.83 on all 24,000 held-out ticks. The study's 0.90 "
              "on request_help is reached; idle and busy, two quiet people, are told apart poorly.", "",
              "What a short run does, seen once: PPO after 1,024 decisions (the test suite's former race: "
              "`twin train home --steps 1024 --belief-episodes 4 --envs 1`, training seed 0, `twin eval DIR "
              "--episodes 3`), from scratch or cloned from the scripted policy (`--warm-start --demo-episodes "
              "2`), completed no task in 3 episodes and returned -5.9 and -13.1, against random's 6.8 on the "
              "same seeds. Under eq. (2) as first weighted it had beaten random, on the person's mood alone. "
              "One training seed: an observation, not a verdict.", ""]
    (HERE.parent / "home.md").write_text("\n".join(lines) + "\n")
    _plot_returns(returns)


def _share(sparsity: str) -> float:
    """The success term's share of the scripted-minus-random return difference."""
    s, r = load(f"scripted-{sparsity}")["runs"], load(f"random-{sparsity}")["runs"]
    difference = np.mean([x["episode_return"] for x in s]) - np.mean([x["episode_return"] for x in r])
    success = np.mean([x["return_terms"]["success"] for x in s]) - np.mean([x["return_terms"]["success"] for x in r])
    return success / difference


def _latencies(name: str) -> list[float]:
    """Every intent-change latency of the episodes, of every task type."""
    return [x for r in load(name)["runs"] for values in r["intent_change_latencies_s"].values() for x in values]


def _interruptible() -> list[str]:
    lines = ["## Interruptible actions", "",
             "`decision_period = 1.0`: the policy is asked every second while an action runs and when the person "
             "starts to speak, and may let it run on (`continue`) or replace it. The scripted policy lets an "
             "action run on unless it has understood a new request. Intent-change latency: from a change of "
             "intent that brings a new request until the robot starts an action towards it (docs/scenarios.md); "
             "every change followed in the 8 episodes counts.", "",
             "| sparsity | decisions | latency median, s | latency mean, s | changes followed "
             "| tasks completed |", "|---|---|---|---|---|---|"]
    for sparsity in SPARSITY:
        for label, name in (("when the action is done", f"scripted-{sparsity}"),
                            ("every 1 s and on speech", f"scripted-interruptible-{sparsity}")):
            latencies = _latencies(name)
            lines.append(f"| {sparsity} | {label} | {np.median(latencies):.2f} | {np.mean(latencies):.2f} | "
                         f"{len(latencies)} | {completion(load(name)['runs'])} |")
    lines += ["", "![latency](home/latency.png)", "",
              "The study reports 1.17-1.56 s by intent category. The person says a new request as soon as "
              "their intent changes; a robot that decides only when its action is done turns to it after the "
              "action under way, one asked every second within about a second. Until this analysis the latency "
              "ran to the request's completing action (the pick of a delivery, the answer of a question), so it "
              "held the drive there as well and read 4.9-5.4 s for the interruptible robot.", ""]
    figure, axes = plt.subplots(figsize=(7, 3.5))
    for i, sparsity in enumerate(SPARSITY):
        for j, (name, colour) in enumerate(((f"scripted-{sparsity}", "tab:grey"),
                                            (f"scripted-interruptible-{sparsity}", "tab:blue"))):
            values = _latencies(name)
            axes.scatter(np.full(len(values), 3 * i + j) + np.linspace(-0.3, 0.3, len(values)), values,
                         color=colour, s=18, label=None if i else ("when done" if j == 0 else "every 1 s + speech"))
    axes.axhline(2.0, color="tab:red", lw=0.8, ls="--", label="2 s")
    axes.set_xticks([0.5, 3.5, 6.5], SPARSITY)
    axes.set_ylabel("intent-change latency, s")
    axes.set_title("scripted robot, 8 episodes per sparsity")
    axes.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(HERE / "latency.png", dpi=120)
    plt.close(figure)
    return lines


def _plot_returns(returns) -> None:
    figure, panes = plt.subplots(1, 2, figsize=(9, 3.5))
    for pane, index, title in ((panes[0], 1, "eq. (2) as printed (λ1 = 1, λ2 = 0.3, b = 0)"),
                               (panes[1], 0, "now (λ1 = 10, λ2 = 0.1, b = 0.5)")):
        for k, policy in enumerate(("scripted", "random")):
            means = [returns[(s, policy)][index][0] for s in SPARSITY]
            halves = [returns[(s, policy)][index][1] for s in SPARSITY]
            pane.bar(np.arange(3) + 0.38 * k, means, 0.38, yerr=halves, capsize=3, label=policy)
        pane.set_xticks(np.arange(3) + 0.19, SPARSITY)
        pane.set_title(title, fontsize=9)
        pane.set_ylabel("episode return")
        pane.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(HERE / "returns.png", dpi=120)
    plt.close(figure)


if __name__ == "__main__":
    main()
