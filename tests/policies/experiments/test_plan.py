"""Plans: the shipped ones load and expand as their studies designed; a bad plan gets one line naming the
field and exit 1, with nothing written."""

import pytest

from policies.experiments import plan as plans
from tests.helpers import REPO, run_twin

PLANS = REPO / "configs" / "experiments"


def test_the_paper_plan_is_the_study_design():
    plan = plans.load(PLANS / "reaching-centering.toml")
    runs = plan.runs()
    p_values = sorted({dict(r.condition)["p_right"] for r in runs})
    assert p_values == pytest.approx([i / 10 for i in range(11)])  # Table 1's 11 conditions
    assert plan.seeds == tuple(range(20)) and plan.budget == {"ppo": 4_000_000, "sac": 2_000_000}
    assert len(runs) == 2 * 11 * 2 * 20  # algorithms x conditions x intent x seeds
    assert plan.curriculum == {"until": 0.5, "overrides": {"p_right": 0.5}}
    first = runs[0]
    assert first.config["skew"] == "whole" and first.train["net"] == [512, 512, 512]
    assert first.train["entropy_schedule"] is False and first.train["consistency_discount"] is None
    assert first.train["warm_start"] is False
    assert len({r.name for r in runs}) == len(runs)


def test_the_home_plan_is_six_methods_at_three_sparsities():
    for name, seeds, steps in (("home-study.toml", 5, 1_000_000), ("home-study-local.toml", 2, 10_240)):
        plan = plans.load(PLANS / name)
        runs = plan.runs()
        assert len(runs) == 6 * 3 * seeds and plan.budget == {"ppo": steps}
        methods = {dict(r.condition)["variant"] for r in runs}
        assert methods == {"full", "no-intent", "no-automaton", "no-long-term", "no-safe-kl", "plain-ppo"}
        by = {(dict(r.condition)["variant"], dict(r.condition)["sparsity"], r.seed): r for r in runs}
        full, heavy = by[("full", "light", 0)], by[("no-automaton", "heavy", 1)]
        assert full.train["automaton"] and full.train["long_term"] == 8 and full.train["intent"]
        assert not heavy.train["automaton"] and heavy.train["long_term"] == 8 and heavy.config["sparsity"] == "heavy"
        plain = by[("plain-ppo", "moderate", 0)].train
        assert not any(plain[k] for k in ("intent", "automaton", "long_term", "history", "action_embedding",
                                          "soft_update", "safe_kl", "entropy_schedule", "consistency_discount"))
        assert all(r.config["decision_period"] == 1.0 for r in runs)
        assert by[("no-intent", "light", 0)].name == "ppo-no-intent-sparsity=light-seed0"


def test_the_warm_home_plan_clones_every_agent_and_keeps_the_clone():
    runs = plans.load(PLANS / "home-warm-local.toml").runs()
    assert len(runs) == 2 * 3 * 2 and {dict(r.condition)["variant"] for r in runs} == {"full", "plain-ppo"}
    assert all(r.train["warm_start"] and r.train["demo_episodes"] == 32 for r in runs)
    assert all(r.train["checkpoint_every"] == 512 for r in runs)  # the first checkpoint: before any update


def test_a_plan_without_variants_keeps_its_fingerprint():
    import dataclasses
    import hashlib
    import json

    plan = plans.load(PLANS / "reaching-centering-ci.toml")
    before = {f.name: getattr(plan, f.name) for f in dataclasses.fields(plan)  # as computed before variants
              if f.name not in ("name", "description", "deviations", "source", "variants", "evaluation", "study")}
    assert plan.fingerprint() == hashlib.sha256(json.dumps(before, sort_keys=True, default=list).encode()).hexdigest()
    varied = plans.from_mapping(plans.tomllib.loads((PLANS / "reaching-centering-ci.toml").read_text()
                                                     + '\n[variants]\nplain = {masking = false}\n'))
    assert varied.fingerprint() != plan.fingerprint() and [r.name.split("-")[1] for r in varied.runs()][0] == "plain"


def test_every_shipped_plan_loads():
    for path in sorted(PLANS.glob("*.toml")):
        assert plans.load(path).runs()


def test_the_fingerprint_ignores_names_and_comments_but_not_the_design(tmp_path):
    text = (PLANS / "reaching-centering-ci.toml").read_text()
    a = plans.from_mapping(plans.tomllib.loads(text))
    renamed = plans.from_mapping(plans.tomllib.loads(text.replace('name = "reaching-centering-ci"', 'name = "x"')))
    longer = plans.from_mapping(plans.tomllib.loads(text.replace("ppo = 600", "ppo = 700")))
    assert a.fingerprint() == renamed.fingerprint() != longer.fingerprint()


def test_the_home_evaluation_episodes_are_not_the_design():
    """Playing a trained agent more episodes changes no run: the folder of runs stays the plan's."""
    text = (PLANS / "home-study-local.toml").read_text()
    a = plans.from_mapping(plans.tomllib.loads(text))
    more = plans.from_mapping(plans.tomllib.loads(text.replace("episodes = 25", "episodes = 40")))
    assert a.evaluation == {"episodes": 25, "baseline_episodes": 50} and more.evaluation["episodes"] == 40
    assert a.fingerprint() == more.fingerprint()
    with pytest.raises(plans.PlanError, match="read by the home and hallway analyses only"):
        plans.from_mapping(plans.tomllib.loads((PLANS / "reaching-centering-ci.toml").read_text()
                                               .replace("[evaluation]", "[evaluation]\nepisodes = 5")))
    with pytest.raises(plans.PlanError, match="evaluation.episodes' must be"):
        plans.from_mapping(plans.tomllib.loads(text.replace("episodes = 25", "episodes = 0")))


BASE = """
[experiment]
name = "bad"
scenario = "reaching"
algorithms = ["ppo"]
[budget]
ppo = 100
"""


@pytest.mark.parametrize("extra, message", [
    ("[conditions]\np_rihgt = [0.1]", "unknown field 'p_rihgt' (did you mean 'p_right'?)"),
    ("[conditions]\np_right = []", "field 'conditions.p_right' is an empty sweep"),
    ("[conditions]\np_right = [0.2, 1.5]", "field 'targets.p_right' must be at most 1, got 1.5"),
    ("[train]\nnet = [512, 0]", "field 'train.net'[1] must be within 1..4096, got 0"),
    ("[train]\nlearning_rate = 0", "field 'train.learning_rate' must be a positive number, got 0"),
    ("[train]\nsafe_kl = nan", "field 'train.safe_kl' must be a positive number or false, got nan"),
    ("[train]\nsafe_kl = inf", "field 'train.safe_kl' must be a positive number or false, got inf"),
    ("[train]\ncheckpoint_every = -5", "field 'train.checkpoint_every' must be within 0.."),
    ("[budgets]\nppo = 1", "unknown section [budgets] (did you mean [budget]?)"),
    ("[conditions]\nseed = [1, 2]", "field 'seed' is the run's"),
    ("[evaluation]\nfinal_fraction = 0", "field 'evaluation.final_fraction' must be within (0, 1]"),
    ("[variants]\nfull = {intnet = false}", "field 'variants.full': unknown field 'intnet' (did you mean 'intent'?)"),
    ("[variants]\nfull = 3", "field 'variants.full' must be a table of train options"),
    ("[conditions]\nintent = [true, false]\n[variants]\nx = {intent = false}", "sets 'intent', which [conditions]"),
    ("[train]\ndagger_rounds = 2", "run ppo-seed0: 'dagger_rounds' refines the clone of 'warm_start'"),
    ("[train]\nwarm_start = true\n[variants]\nd = {dagger_rounds = 1}", "'dagger_rounds' needs a scripted policy "
                                                                      "that labels states another driver reached; "
                                                                      "the reaching scenario's cannot"),
    ("[train]\ncritic_warmup = 100", "run ppo-seed0: 'critic_warmup' holds PPO's policy still for 100 of its 100 "
                                     "steps; it needs a run longer than that"),
    ("[train]\ncritic_warmup = 50", "run ppo-seed0: 'critic_warmup' = 50 ends before PPO's first update, after one "
                                    "rollout of 100 decisions; ask for 100 or more"),
    ("[train]\nsafe_from = \"clone\"", "'safe_from = \"clone\"' makes the warm start's clone the KL term's pi_safe"),
    ("[train]\nhistory_of = \"decisions\"", "run ppo-seed0: 'history_of' says what the history's states are; "
                                            "set history to their number"),
    ("[train]\nhistory = 10\nhistory_of = \"words\"", "field 'train.history_of' must be one of 'ticks', "
                                                        "'decisions', got 'words'"),
    ("[train]\nsafe_from = \"scripted\"", "field 'train.safe_from' must be one of 'demonstrations', 'clone', "
                                         "got 'scripted'"),
])
def test_a_bad_plan_is_one_line_naming_the_field(tmp_path, extra, message):
    path = tmp_path / "bad.toml"
    path.write_text(BASE + extra + "\n")
    out = tmp_path / "out"
    result = run_twin("experiment", "run", str(path), "--out", str(out))
    assert result.returncode == 1, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and message in result.stderr, result.stderr
    assert "Traceback" not in result.stderr and not out.exists()


def test_a_critics_warmup_for_sac_is_refused(tmp_path):
    path = tmp_path / "sac.toml"
    sac = BASE.replace('["ppo"]', '["sac"]').replace("ppo = 100", "sac = 100")
    path.write_text(sac + "[train]\ncritic_warmup = 10\n")
    result = run_twin("experiment", "run", str(path), "--dry-run")
    assert result.returncode == 1 and "run sac-seed0: 'critic_warmup' holds PPO's policy still while its value " \
                                      "learns; SAC has no such phase" in result.stderr, result.stderr


def test_an_algorithm_the_scenario_cannot_train_is_refused(tmp_path):
    path = tmp_path / "home.toml"
    path.write_text(BASE.replace('"reaching"', '"home"').replace('["ppo"]', '["sac"]').replace("ppo = 100", "sac = 1"))
    result = run_twin("experiment", "run", str(path), "--dry-run")
    assert result.returncode == 1 and "the home scenario trains ppo" in result.stderr
