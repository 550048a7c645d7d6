"""The particle filter: eqs. (5), (6) and (14), resampling and the adaptive particle count."""

import numpy as np
import pytest

from policies.belief.filter import ParticleFilter, consistency_index, effective_sample_size, systematic_resample
from policies.belief.model import estimate_transitions

STICKY = [[0.98, 0.01, 0.01], [0.01, 0.98, 0.01], [0.01, 0.01, 0.98]]


def test_consistency_index_is_eq_14():
    m = 8
    assert consistency_index(np.full(m, 1 / m)) == pytest.approx(1.0)
    assert consistency_index(np.eye(m)[0]) == pytest.approx(1 / m)
    w = np.array([0.5, 0.25, 0.125, 0.125])
    assert consistency_index(w) == pytest.approx(1 / (4 * np.sum(w ** 2)))
    assert effective_sample_size(w) == pytest.approx(1 / np.sum(w ** 2))


def test_systematic_resampling_keeps_the_proportions():
    rng = np.random.default_rng(1)
    weights = np.array([0.1, 0.6, 0.3])
    counts = np.bincount(systematic_resample(weights, 1000, rng), minlength=3)
    np.testing.assert_allclose(counts / 1000, weights, atol=0.002)  # systematic: within one particle


def test_evidence_moves_the_belief_to_the_true_intent():
    f = ParticleFilter(STICKY, seed=0)
    np.testing.assert_allclose(f.belief(), [1 / 3] * 3, atol=0.01)  # uniform to begin with
    for _ in range(30):
        f.update([0.2, 0.2, 0.6])
    assert f.belief().argmax() == 2 and f.belief()[2] > 0.95


def test_without_evidence_the_belief_follows_the_transition_model():
    chain = np.array([[0.9, 0.1, 0.0], [0.0, 0.9, 0.1], [0.1, 0.0, 0.9]])
    f = ParticleFilter(chain, particles=200, max_particles=200, seed=3)
    f.particles[:] = 0  # everyone starts in intent 0
    expected = np.array([1.0, 0.0, 0.0])
    for _ in range(5):
        f.update(np.ones(3))
        expected = expected @ chain
    np.testing.assert_allclose(f.belief(), expected, atol=0.08)


def test_degenerate_weights_resample_and_grow_the_particle_set_within_bounds():
    f = ParticleFilter(STICKY, particles=128, min_particles=50, max_particles=200, beta=0.5, seed=0)
    f.update([1e-6, 1e-6, 1.0])  # two thirds of the particles lose their weight
    assert f.resampled == 1 and f.size == 160
    assert f.consistency() < 0.5  # measured before the resampling evened the weights
    for _ in range(20):
        f.update([1e-6, 1.0, 1e-6])
    assert f.size == 200  # never more than max_particles


def test_a_steady_belief_sheds_particles_down_to_the_minimum():
    f = ParticleFilter(np.eye(3), particles=128, min_particles=50, max_particles=200, rejuvenation=0.0, seed=0)
    sizes = []
    for _ in range(2000):
        f.update(np.ones(3))
        sizes.append(f.size)
    assert min(sizes) == 50 and sizes[-1] == 50 and max(sizes) == 128


def test_an_impossible_observation_restarts_instead_of_dividing_by_zero():
    f = ParticleFilter(np.eye(3), rejuvenation=0.0, seed=0)
    f.particles[:] = 0
    f.update([0.0, 1.0, 1.0])
    assert np.isfinite(f.belief()).all() and f.belief().sum() == pytest.approx(1.0)


def test_rejuvenation_keeps_a_dead_hypothesis_alive():
    f = ParticleFilter(np.eye(3), rejuvenation=0.1, seed=0)
    for _ in range(50):
        f.update([1.0, 1e-3, 1e-3])
    assert f.belief()[0] > 0.95
    for _ in range(200):  # now the evidence says intent 1, which no particle held
        f.update([1e-3, 1.0, 1e-3])
    assert f.belief().argmax() == 1


def test_same_seed_same_belief():
    def run(seed):
        f = ParticleFilter(STICKY, seed=seed)
        rng = np.random.default_rng(7)
        out = []
        for _ in range(100):
            f.update(rng.random(3))
            out.append(f.belief())
        return np.array(out)

    assert np.array_equal(run(4), run(4))
    assert not np.array_equal(run(4), run(5))


def test_transition_estimate_recovers_the_chain():
    chain = np.array([[0.95, 0.05], [0.2, 0.8]])
    rng = np.random.default_rng(0)
    state, sequence = 0, []
    for _ in range(20000):
        sequence.append(state)
        state = int(rng.random() < chain[state, 1])
    np.testing.assert_allclose(estimate_transitions([sequence], 2), chain, atol=0.015)
    # pseudo-counts keep an unseen transition possible
    assert (estimate_transitions([[0, 0, 0]], 2) > 0).all()


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="rows summing to 1"):
        ParticleFilter([[0.5, 0.4], [0.5, 0.5]])
    with pytest.raises(ValueError, match="min_particles"):
        ParticleFilter(STICKY, particles=20)
    with pytest.raises(ValueError, match="beta"):
        ParticleFilter(STICKY, beta=1.5)
