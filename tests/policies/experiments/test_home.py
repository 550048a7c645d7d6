"""Seed 000's analysis of a home plan: the figures from hand-made evaluation episodes, and a tiny plan
end to end through `twin experiment run` (train, play the evaluations, write up) and `render` (no replay)."""

import json

import numpy as np
import pytest

from policies.experiments import home
from policies.experiments import plan as plans
from tests.helpers import run_twin

PLAN = """
[experiment]
name = "home-tiny"
scenario = "home"
algorithms = ["ppo"]
seeds = 2

[budget]
ppo = 32

[config]
decision_period = 1.0
steps = 200

[train]
eval_episodes = 0

[variants]
full = {}

[conditions]
sparsity = ["light", "heavy"]

[evaluation]
episodes = 2
baseline_episodes = 3

[analysis]
kind = "home"
"""


def episode(requested, completed, latencies=(), score_sd=None, already=0):
    """An evaluation episode's slimmed summary: requested and completed per task type (navigation,
    question, delivery), latencies per type."""
    names = ("navigation", "question", "delivery")
    return {"episode_return": float(sum(completed)), "tasks_requested": dict(zip(names, requested)),
            "tasks_completed": dict(zip(names, completed)),
            "intent_change_latencies_s": dict(zip(names, [list(v) for v in (latencies or ([], [], []))])),
            "intent_changes_already_served": already,
            "policy_score": None if score_sd is None else {"mean": 0.5, "sd": score_sd, "decisions": 10},
            "policy_decisions": 10}


def kept(folder, name, summaries, episodes, steps=32):
    (folder / name).write_text(json.dumps({"episodes": episodes, "seed": home.EVAL_SEED, "agent_steps": steps,
                                           "summaries": summaries}))


def test_the_figures_are_worked_out_from_the_evaluation_episodes(tmp_path):
    plan = plans.from_mapping(plans.tomllib.loads(PLAN))
    folder = home.evaluations_folder(tmp_path)
    folder.mkdir()
    # full at light: seed 0 completes 1 of 2 and 2 of 2, seed 1 none of 4 and 3 of 3 -> rates .5, 1, 0, 1
    kept(folder, "ppo-full-sparsity=light-seed0.json",
         [episode((1, 1, 0), (1, 0, 0), ([1.0], [], []), 0.02),
          episode((0, 2, 0), (0, 2, 0), ([], [3.0], []), 0.04)], 2)
    kept(folder, "ppo-full-sparsity=light-seed1.json",
         [episode((2, 0, 2), (0, 0, 0), ([], [], [2.0]), 0.06, already=1),
          episode((3, 0, 0), (3, 0, 0), score_sd=0.08)], 2)
    kept(folder, "scripted-sparsity=heavy.json", [episode((1, 0, 0), (1, 0, 0))] * 3, 3, steps=None)
    folder.joinpath("recognition.json").write_text(json.dumps({
        "episodes": 16, "held_out": 8, "per_class": 50, "names": ["a", "b", "c"], "held_out_ticks": [90, 60, 0],
        "confusion": [[45, 5, 0], [10, 40, 0], [0, 0, 0]], "all_ticks_accuracy": 0.8}))
    results = home.analyse(plan, tmp_path)

    cell = results["cells"]["full"]["light"]
    assert cell["episodes"] == 4 and cell["completion"]["mean"] == pytest.approx(0.625)
    half = 3.182446305284263 * np.std([0.5, 1, 0, 1], ddof=1) / 2  # t(0.975, 3) x sd / sqrt(4)
    assert cell["completion"]["ci"] == pytest.approx([0.625 - half, 0.625 + half])
    assert cell["completion_by_seed"] == pytest.approx([0.75, 0.5])
    assert cell["completion_by_task"]["navigation"]["mean"] == pytest.approx((1 + 0 + 1) / 3)  # 3 episodes asked
    assert cell["completion_by_task"]["delivery"]["n"] == 1
    assert (cell["requested"], cell["completed"]) == (11, 6)
    assert cell["score_sd"]["mean"] == pytest.approx(0.05)
    assert "heavy" not in results["cells"]["full"] and results["cells"]["scripted"]["heavy"]["score_sd"] is None
    latency = results["latency"]["full"]
    assert latency["all"]["median"] == pytest.approx(2.0) and latency["all"]["n"] == 3
    assert latency["by_task"]["question"]["median"] == 3.0 and latency["already_served"] == 1
    recognition = results["recognition"]
    assert recognition["recall"] == {"a": 0.9, "b": 0.8, "c": None} and recognition["accuracy"] == pytest.approx(0.85)
    # the cells not evaluated are named, the ones evaluated are not
    assert "ppo-full-sparsity=heavy-seed0.json" in results["missing"]
    assert "ppo-full-sparsity=light-seed0.json" not in results["missing"]

    figures = home.plot(results, tmp_path)
    assert all(path.stat().st_size > 1000 for path in figures.values()) and set(figures) == {
        "completion", "latency", "recognition"}
    text = "\n".join(home.markdown(plan, results, figures, lambda p: p.name))
    assert "| full | 62.5 % [" in text and "(seeds 75, 50)" in text and "| recall | 0.90 | 0.80 | n/a |" in text
    assert "Not evaluated yet" in text and "78.14 %" in text


def test_an_evaluation_kept_for_other_episodes_is_played_again(tmp_path):
    plan = plans.from_mapping(plans.tomllib.loads(PLAN))
    folder = home.evaluations_folder(tmp_path)
    folder.mkdir()
    kept(folder, "ppo-full-sparsity=light-seed0.json", [episode((1, 0, 0), (1, 0, 0))], 1)  # 1 episode, not 2
    kept(folder, "ppo-full-sparsity=light-seed1.json", [episode((1, 0, 0), (1, 0, 0))] * 2, 2)
    todo = home.missing(plan, tmp_path)
    assert "ppo-full-sparsity=light-seed0.json" in todo and "ppo-full-sparsity=light-seed1.json" not in todo
    assert len(todo) == 1 + 2 + 2 * 2 + 1  # that one, the two heavy runs, 2 baselines x 2 sparsities, recognition


@pytest.mark.slow
def test_a_home_plan_trains_plays_and_writes_up_and_renders_without_playing_again(tmp_path):
    path, out = tmp_path / "plan.toml", tmp_path / "exp"
    path.write_text(PLAN.replace('sparsity = ["light", "heavy"]', 'sparsity = ["heavy"]'))
    run_twin("experiment", "run", str(path), "--out", str(out), timeout=900, check=True)
    results = json.loads((out / "results.json").read_text())["home"]
    assert results["missing"] == []
    assert set(results["cells"]) == {"full", "scripted", "random"}
    assert results["cells"]["full"]["heavy"]["episodes"] == 4 and results["cells"]["random"]["heavy"]["episodes"] == 3
    assert results["cells"]["full"]["heavy"]["score_sd"]["n"] == 4  # a trained agent's decisions have scores
    assert set(results["recognition"]["recall"]) == {"request_help", "idle", "urgent", "chatting", "busy"}
    assert all((out / f"home-{name}.png").is_file() for name in ("completion", "latency", "recognition"))
    played = {p.name: p.stat().st_mtime_ns for p in home.evaluations_folder(out).glob("*.json")}
    run_twin("experiment", "render", str(out), check=True)
    assert {p.name: p.stat().st_mtime_ns for p in home.evaluations_folder(out).glob("*.json")} == played
    assert "## Behaviour-category recognition" in (out / "results.md").read_text()


def test_the_write_up_says_whether_the_studys_heavy_completion_is_reproduced():
    from policies.experiments.home import _verdict

    def cells(**heavy):
        return {"cells": {m: {"heavy": {"completion": {"mean": v}}} for m, v in heavy.items()}}

    assert "not reproduced at this budget:** the best learnt method (full) completes 40.0 %, the scripted robot's " \
           "77.8 %" in _verdict(cells(full=0.4, plain=0.1, scripted=0.778))
    assert "(78.14 %) is reached" in _verdict(cells(full=0.8, scripted=0.778))
