"""Seed 001's study as a plan: its stages checked with one-line errors, and a tiny plan end to end through
`twin experiment run` (record, fit, cross-validate, train DQN and PPO, play closed loop, write up) and
`render` (nothing done again)."""

import json

import pytest

from policies.experiments import plan as plans
from tests.helpers import REPO, run_twin

HISTORY = 'history = ["since_blocked", "since_speaking", "since_stopped"]'
PLAN = """
[experiment]
name = "hallway-tiny"
scenario = "hallway"
algorithms = ["dqn", "ppo"]
seeds = 2

[budget]
dqn = 300
ppo = 64

[config]
steps = 300  # every event comes in the first 30 s

[demonstrations]
episodes = 4

[irl]
linear-7 = {learner = "linear", epochs = 5, folds = 2}
bc-3-adjusted = {learner = "bc", classes = 3, adjust = true, epochs = 3, folds = 2}

[reward]
epochs = 5
{HISTORY}
log_policy = true
warm_start = true
supervised = true

[dagger]
rounds = 1
episodes = 1
learner = "dqn"

[train]
eval_episodes = 0
belief_episodes = 1  # the PPO runs' belief; twin train fits it on 8

[evaluation]
episodes = 1

[analysis]
kind = "hallway"
""".replace("{HISTORY}", HISTORY)


def test_the_shipped_hallway_plans_are_the_study_design():
    for name, seeds in (("hallway-study-local.toml", 3), ("hallway-study.toml", 5)):
        plan = plans.load(REPO / "configs" / "experiments" / name)
        assert {r.algo for r in plan.runs()} == {"dqn", "ppo"} and len(plan.seeds) == seeds
        assert plan.study["demonstrations"]["episodes"] == 122  # the study's 109,473 frames
        irl = plan.study["irl"]
        assert {"linear", "ann", "bc"} == {o["learner"] for o in irl.values()}
        assert irl["ann-3-adjusted"] == {"learner": "ann", "classes": 3, "adjust": True,
                                         "epochs": 30 if seeds == 3 else 100}
        assert plan.study["reward"]["oversample"]  # the study's recipe


def test_the_rewards_epochs_default_to_twin_irls_for_its_learner():
    stages = {"linear": 200, "ann": 100}
    for learner, epochs in stages.items():
        text = PLAN.replace("[reward]\nepochs = 5\n", f'[reward]\nlearner = "{learner}"\n')
        assert plans.from_mapping(plans.tomllib.loads(text)).study["reward"]["epochs"] == epochs


def test_the_reward_options_added_later_leave_a_plans_fingerprint_alone_at_their_defaults():
    def fingerprint(text):
        return plans.from_mapping(plans.tomllib.loads(text)).fingerprint()

    dagger = "[dagger]\nrounds = 1\nepisodes = 1\nlearner = \"dqn\"\n"
    later = f"{HISTORY}\nlog_policy = true\nwarm_start = true\nsupervised = true\n"
    before = PLAN.replace(later, "")  # written before them
    before = before.replace(dagger, "")
    assert fingerprint(before) == fingerprint(before.replace("epochs = 5\n", "epochs = 5\nhistory = false\n"))
    assert fingerprint(PLAN) != fingerprint(PLAN.replace(HISTORY, "history = true"))
    assert fingerprint(before) == fingerprint(before.replace("[train]", "[dagger]\nrounds = 0\n\n[train]"))
    no_dagger = PLAN.replace(dagger, "")
    assert fingerprint(before) != fingerprint(no_dagger) != fingerprint(no_dagger.replace("log_policy = true", ""))
    cold = PLAN.replace("warm_start = true\nsupervised = true\n", "")
    assert fingerprint(no_dagger) != fingerprint(PLAN) != fingerprint(cold)
    assert fingerprint(PLAN) != fingerprint(PLAN.replace("supervised = true\n", ""))
    assert fingerprint(PLAN) == fingerprint(PLAN.replace("log_policy = true", "log_policy = true\nadvantage = false"))
    advantage = PLAN.replace("log_policy = true", "advantage = true")
    assert fingerprint(advantage) != fingerprint(PLAN.replace("log_policy = true\n", ""))
    assert plans.step_reward(plans.from_text(advantage).study["reward"]) == "advantage"


def test_the_shipped_history_plan_is_the_twins_reward_beside_the_study():
    plan = plans.load(REPO / "configs" / "experiments" / "hallway-history-local.toml")
    assert {r.algo for r in plan.runs()} == {"dqn"} and len(plan.seeds) == 3
    assert plan.study["reward"] == {"learner": "linear", "oversample": False, "epochs": 200, "history": True,
                                    "log_policy": True, "advantage": False, "warm_start": False,
                                    "supervised": False}
    for change in ("history features", "without the study's oversampling", "log pi(a | s)"):
        assert any(change in d for d in plan.deviations), change  # each change from the study named


LEARNING = PLAN.replace('algorithms = ["dqn", "ppo"]', 'algorithms = ["ppo"]').replace("dqn = 300\n", "") \
    .replace('kind = "hallway"', 'kind = "learning"').replace("[evaluation]\nepisodes = 1\n", "")


@pytest.mark.parametrize("text, message", [
    (PLAN.replace('linear-7 = {learner = "linear",', "linear-7 = {"), "irl.linear-7' names no learner"),
    (PLAN.replace("epochs = 5, folds = 2}", "epochs = 5, folds = 2, depth = 3}"), "unknown field 'depth'"),
    (PLAN.replace("classes = 3, adjust", "classes = 7, adjust"), "label adjustment is for 3 classes"),
    (PLAN.replace("[reward]\n", '[reward]\nlearner = "bc"\n'), "the DQN's reward is the linear or the ANN one"),
    (PLAN.replace(HISTORY, 'history = "yes"'), "field 'reward.history' must be true, false or a list"),
    (PLAN.replace(HISTORY, 'history = ["since_moved"]'),
     r"field 'reward.history': unknown history feature\(s\) since_moved; they are since_blocked"),
    (PLAN.replace('epochs = 5, folds = 2}', 'epochs = 5, folds = 2, history = 1}'),
     "irl.linear-7'.history must be true, false or a list"),
    (PLAN.replace("log_policy = true", "log_policy = 1"), "field 'reward.log_policy' must be true or false"),
    (PLAN.replace("warm_start = true", "warm_start = 1"), "field 'reward.warm_start' must be true or false"),
    (PLAN.replace("supervised = true", "supervised = 1"), "field 'reward.supervised' must be true or false"),
    (PLAN.replace("warm_start = true", "warm_start = false"),
     "field 'reward.supervised': the supervised term is fitted on the warm start's states"),
    (PLAN.replace("log_policy = true", "log_policy = true\nadvantage = true"),
     "'reward.log_policy' and 'reward.advantage': the DQN's step reward is one of them, not both"),
    (PLAN.replace("[demonstrations]\nepisodes = 4", "[demonstrations]\nepisodes = 1"),
     "demonstrations.episodes' must be within 2..100000"),
    (PLAN.replace("[evaluation]\n", "[evaluation]\nbaseline_episodes = 3\n"), "plays every policy"),
    (PLAN.replace("rounds = 1", "rounds = -1"), "field 'dagger.rounds' must be within 0..100"),
    (PLAN.replace('learner = "dqn"\n\n[train]', 'learner = "bc"\n\n[train]'),
     "a round is driven by the last reward's argmax sound"),
    (PLAN.replace("episodes = 1\nlearner", "episodes = 1\nbeta = 2\nlearner"),
     "field 'dagger.beta' must be a number within"),
    (PLAN.replace('algorithms = ["dqn", "ppo"]', 'algorithms = ["ppo"]').replace("dqn = 300\n", ""),
     "put \"dqn\" in experiment.algorithms"),
    (PLAN.replace("rounds = 1", "round = 1"), r"\[dagger\]: unknown field 'round' \(did you mean 'rounds'\?\)"),
    (PLAN.replace('kind = "hallway"', 'kind = "learning"'), "holds 'dqn'"),
    (LEARNING, r"\[demonstrations\] is a stage of the hallway analysis"),
    (LEARNING[:LEARNING.index("[demonstrations]")] + "[evaluation]\nepisodes = 1\n"
     + LEARNING[LEARNING.index("[train]"):],
     "read by the home and hallway analyses only"),
])
def test_a_broken_hallway_stage_is_one_line_naming_it(text, message):
    with pytest.raises(plans.PlanError, match=message):
        plans.from_mapping(plans.tomllib.loads(text))


@pytest.mark.slow
def test_a_hallway_plan_runs_every_stage_and_renders_without_redoing_any(tmp_path):
    path, out = tmp_path / "plan.toml", tmp_path / "exp"
    path.write_text(PLAN)
    run_twin("experiment", "run", str(path), "--out", str(out), timeout=1200, check=True)
    results = json.loads((out / "results.json").read_text())["hallway"]
    assert results["missing"] == []
    assert set(results["irl"]) == {"linear-7", "bc-3-adjusted"}
    assert results["irl"]["linear-7"]["final"]["macro_precision"]["mean"] is not None
    assert results["irl"]["bc-3-adjusted"]["options"]["adjust"] is True
    loop = results["closed_loop"]
    assert {"demonstrator", "scripted", "random", "bc", "reward", "dqn-seed0", "ppo-seed1", "dqn (all)",
            "ppo (all)"} <= set(loop)
    assert loop["demonstrator"]["macro_precision"]["mean"] > 0.99  # its own sounds, against itself (within a step)
    assert loop["dqn (all)"]["episodes"] == 2
    assert json.loads((out / "runs" / "dqn-seed0" / "agent.json").read_text())["algo"] == "dqn"
    sees = json.loads((out / "runs" / "dqn-seed0" / "reward.json").read_text())["history"]  # the past
    assert sees == ["since_blocked", "since_speaking", "since_stopped"]
    trained = json.loads((out / "runs" / "dqn-seed1" / "agent.json").read_text())["hyperparameters"]
    assert trained["step_reward"] == "log pi(a | s)"
    dataset = "twin/hallway-demonstrator-v0"
    assert trained["warm_start"]["datasets"] == [str(out / "demonstrations" / dataset),
                                                 str(out / "dagger" / "round-1" / dataset)]  # what reward/ saw
    first = json.loads((out / "dagger" / "dqn-0" / "agent.json").read_text())["hyperparameters"]["warm_start"]
    from policies.irl.dataset import load

    assert first["datasets"] == [str(out / "demonstrations" / dataset)]
    assert trained["supervised_term"]["gradient_steps"] > 0  # [reward] supervised: held to the fit as it learnt
    assert first["rows"] == len(load(out / "demonstrations" / dataset).y)  # every state of the demonstrations
    assert json.loads((out / "bc" / "agent.json").read_text())["algo"] == "bc"
    from policies.belief.model import IntentBelief

    belief = IntentBelief.load(out / "runs" / "ppo-seed0" / "belief.pt")
    assert belief.metrics["train_ticks"] == 1 * 300  # [train]'s one episode, of the plan's [config] length
    assert loop["bc"]["macro_recall"]["mean"] > 0  # the forest plays sounds closed loop
    assert (out / "hallway-closed-loop.png").is_file() and (out / "irl-linear-7-macro-precision.png").is_file()
    # DAgger's round: the DQN on the demonstrations' reward drove, the demonstrator labelled, reward/ refitted
    meta = json.loads((out / "dagger" / "round-1" / "twin" / "hallway-demonstrator-v0" / "data" / "metadata.json")
                      .read_text())
    assert meta["total_episodes"] == 1 and str(out / "dagger" / "dqn-0") in meta["algorithm_name"]
    assert [r["round"] for r in results["dagger"]] == [0, 1] and [r["episodes"] for r in results["dagger"]] == [4, 5]
    assert all(r["closed_loop"]["episodes"] == r["dqn"]["episodes"] == 1 for r in results["dagger"])  # both played
    assert (out / "hallway-dagger.png").is_file()
    kept = {p: p.stat().st_mtime_ns for p in [*out.glob("evaluations/*.json"), *out.glob("irl/*/results.json"),
                                              out / "reward" / "reward.json", out / "bc" / "forest.pkl",
                                              out / "dagger" / "reward-0" / "reward.json",
                                              out / "dagger" / "dqn-0" / "model.zip"]}
    run_twin("experiment", "render", str(out), check=True)
    run_twin("experiment", "run", str(path), "--out", str(out), "--resume", timeout=600, check=True)
    assert {p: p.stat().st_mtime_ns for p in kept} == kept
    text = (out / "results.md").read_text()
    assert "## Closed loop: DQN on the learned reward" in text and "| dqn (all) |" in text
    assert "## DAgger: the demonstrator labels the learner's states" in text and "| 1 | 5 |" in text


def test_the_paper_plan_dry_run_counts_its_runs_and_asks_for_the_dqn_speed():
    plan = str(REPO / "configs" / "experiments" / "hallway-study.toml")
    result = run_twin("experiment", "run", plan, "--dry-run", "--rate", "dqn=140", "--rate", "ppo=50", check=True)
    assert "10 runs (DQN 5 x 200,000 steps, PPO 5 x 1,000,000 steps)" in result.stdout
    assert "the recording and the cross-validations come on top" in result.stdout
    refused = run_twin("experiment", "run", plan, "--dry-run", "--rate", "ppo=50")
    assert refused.returncode == 1 and "no steps/s for dqn" in refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1


def test_the_write_up_says_whether_the_closed_loop_goal_is_met():
    from policies.experiments.hallway import _verdict

    def policy(precision, handled):
        return {"macro_precision": {"mean": precision}, "handled": {e: {"mean": h} for e, h in handled.items()}}

    everything = {"block": 1.0, "guide": 1.0, "greet": 1.0}
    loop = {"demonstrator": policy(1.0, everything), "dqn (all)": policy(0.85, everything),
            "ppo (all)": policy(0.9, {**everything, "guide": 0.5})}
    assert "is met by dqn (all)**" in _verdict(loop)
    loop["dqn (all)"] = policy(0.79, everything)
    assert "is not met by any learner" in _verdict(loop)
