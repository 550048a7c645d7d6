"""The learned likelihood, each scenario's evidence, and a belief fitted on FMU logs against the prior."""

import numpy as np
import pytest

from policies.belief.likelihood import fit
from policies.belief.model import IntentBelief, intents_for
from tests.helpers import run_twin
from twin.scenarios.home.task import HomeIntents
from twin.scenarios.reaching.task import ReachingIntents


def test_maximum_likelihood_fit_learns_the_posterior_and_scales_it_by_the_prior():
    rng = np.random.default_rng(0)
    y = rng.choice(3, size=6000, p=[0.6, 0.3, 0.1])
    x = np.eye(3)[y] * 2.0 + rng.normal(0, 0.5, (6000, 3))  # each intent shifts its own feature
    net, losses = fit(x, y, 3, epochs=20)
    assert losses[-1] < losses[0]
    accuracy = np.mean(net.posterior(x).argmax(axis=1) == y)
    assert accuracy > 0.9
    np.testing.assert_allclose(net.prior.numpy(), [0.6, 0.3, 0.1], atol=0.02)
    probe = x[0]
    # float32 network outputs: a few ulps apart depending on the CPU's kernels (1.3e-6 seen on an AMD EPYC)
    np.testing.assert_allclose(net.likelihood(probe), net.posterior(probe) / net.prior.numpy(), rtol=1e-5)


def test_home_evidence_handles_missing_and_broken_modalities():
    intents = HomeIntents()
    v = np.zeros(52)
    v[0] = v[5] = v[13] = 1.0  # every modality missing
    assert intents.features(v) is None
    v[13] = 0.0
    v[14:23] = np.nan  # a semantic input that is not a number counts as missing
    assert intents.features(v) is None
    v[14:23] = 0.5
    features = intents.features(v)
    assert features.shape == (intents.size,) and np.isfinite(features).all()
    assert features[0] == 1.0 and features[5] == 1.0 and features[13] == 0.0  # the missing flags


def test_reaching_evidence_is_the_side_of_each_new_target_once():
    intents = ReachingIntents()
    v = np.zeros(33)
    assert intents.features(v) is None
    v[29], v[32] = 0.36, 1.0
    np.testing.assert_array_equal(intents.features(v), [1.0, 0.0])  # onset on the right
    assert intents.features(v) is None  # the same target again: no new evidence
    v[32] = 0.0
    intents.features(v)
    v[29], v[32] = -0.36, 1.0
    np.testing.assert_array_equal(intents.features(v), [0.0, 1.0])


def test_reaching_truth_is_the_preference_of_the_curriculum_half():
    assert ReachingIntents(0.9).truth({"reaching.curriculum_phase": 1}) == 1
    assert ReachingIntents(0.9).truth({"reaching.curriculum_phase": 2}) == 2
    assert ReachingIntents(0.1).truth({"reaching.curriculum_phase": 2}) == 0
    assert ReachingIntents(0.5).truth({"reaching.curriculum_phase": 2}) == 1


def test_unknown_targets_are_refused():
    from twin.errors import TwinError

    with pytest.raises(TwinError, match="tracks 'intent' or 'category'"):
        intents_for("home", target="mood")
    with pytest.raises(TwinError, match="tracks 'intent', not 'category'"):
        intents_for("hallway", target="category")


@pytest.fixture(scope="module")
def home_belief(tmp_path_factory, user_fmu):
    out = tmp_path_factory.mktemp("belief") / "home.pt"
    result = run_twin("belief", "fit", "home", "--episodes", "4", "--held-out", "2", "--steps", "1500",
                      "--out", str(out), check=True, timeout=600)
    return out, result


def test_a_belief_fitted_on_fmu_logs_beats_the_prior_on_held_out_runs(home_belief):
    path, result = home_belief
    belief = IntentBelief.load(path)
    m = belief.metrics
    assert m["ticks"] == 2 * 1500
    # The prior guesses the most frequent intent; the belief must be clearly better.
    assert m["belief_accuracy"] > m["prior_accuracy"] + 0.2, m
    assert m["belief_accuracy"] > 0.6
    assert "belief accuracy" in result.stdout and path.with_name("home-confusion.png").is_file()


def test_a_saved_belief_loads_to_the_same_beliefs(home_belief):
    path, _ = home_belief
    a, b = IntentBelief.load(path), IntentBelief.load(path)
    rng = np.random.default_rng(0)
    a.reset(3)
    b.reset(3)
    for _ in range(50):
        v = rng.random(52)
        a.update(v)
        b.update(v)
        assert np.array_equal(a.probabilities(), b.probabilities())
    assert 50 <= a.filter.size <= 200 and 0 < a.consistency() <= 1


def test_a_file_that_is_no_belief_is_a_clear_error(tmp_path, user_fmu):
    bad = tmp_path / "bad.pt"
    bad.write_text("not a model")
    result = run_twin("train", "home", "--belief", str(bad), "--steps", "10", "--out", str(tmp_path / "run"))
    assert result.returncode != 0 and "is not a belief model" in result.stderr and "Traceback" not in result.stderr


def test_a_belief_is_fitted_on_the_configuration_it_is_given(tmp_path, user_fmu):
    """twin train fits the belief on the run's config.toml: its episodes are the run's (here 40 steps, where
    the default is 900), not the scenario's defaults."""
    from policies.belief.fit import fit_belief
    from twin import config as configuration
    from twin import scenarios

    cls = scenarios.get("hallway")
    path = tmp_path / "config.toml"
    path.write_text(configuration.dump(configuration.replace(cls.config_class(), steps=40), cls.name, cls.title))
    belief = fit_belief("hallway", episodes=2, held_out=1, epochs=1, config=str(path))
    assert belief.metrics["train_ticks"] == 2 * 40 and belief.metrics["ticks"] == 40
