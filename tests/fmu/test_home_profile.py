"""UserBehaviour's home profile: the intent and category chains, feedback sparsity, what succeeds."""

import math

import numpy as np
import pytest

from tests.fmu.fmi import Fmu

H = 0.1
FAST_INTENTS = [[0.90, 0.06, 0.04], [0.02, 0.95, 0.03], [0.10, 0.10, 0.80]]
FAST_CATEGORIES = [[0.9, 0.04, 0.03, 0.02, 0.01], [0.05, 0.85, 0.05, 0.03, 0.02], [0.02, 0.02, 0.92, 0.02, 0.02],
                   [0.05, 0.05, 0.05, 0.8, 0.05], [0.01, 0.02, 0.03, 0.04, 0.9]]
ANSWER, NAVIGATE, PLACE = 2, 9, 11


@pytest.fixture(scope="module")
def fmu(user_fmu):
    return Fmu(user_fmu)


def home(fmu, intents=None, categories=None, **start):
    for i, row in enumerate(intents or []):
        for j, p in enumerate(row):
            start[f"home__intent_transition_{i}_{j}"] = p
    for i, row in enumerate(categories or []):
        for j, p in enumerate(row):
            start[f"home__category_transition_{i}_{j}"] = p
    return fmu.started(scenario=3, control_period=H, **start)


def bound(n, p, sigmas=4.5):
    return sigmas * math.sqrt(max(p * (1 - p), 1e-12) / max(n, 1))


def chain(fmu, variable, steps, **kwargs):
    slave = home(fmu, **kwargs)
    fmu.set(slave, "home.robot_room", 3)  # out of the person's sight; the robot does nothing
    states = [fmu.get(slave, variable)]
    for n in range(steps):
        slave.doStep(n * H, H)
        states.append(fmu.get(slave, variable))
    slave.freeInstance()
    return np.array(states)


def check_chain(states, matrix):
    matrix = np.array(matrix)
    for i, row in enumerate(matrix):
        origin = states[:-1] == i
        n = int(origin.sum())
        assert n > 500, i
        for j, p in enumerate(row):
            observed = np.mean(states[1:][origin] == j)
            assert abs(observed - p) <= bound(n, p), (i, j, observed, p)
        # dwell times: runs of state i last 1 / (1 - P_ii) steps on average
        runs, length = [], 0
        for s in states:
            if s == i:
                length += 1
            elif length:
                runs.append(length)
                length = 0
        mean, expected = np.mean(runs), 1 / (1 - row[i])
        sd = math.sqrt(row[i]) / (1 - row[i])
        assert abs(mean - expected) <= 4.5 * sd / math.sqrt(len(runs)), (i, mean, expected)


def test_intents_follow_the_configured_markov_chain(fmu):
    check_chain(chain(fmu, "home.intent", 30000, intents=FAST_INTENTS), FAST_INTENTS)


def test_behaviour_categories_follow_their_chain_without_a_robot(fmu):
    check_chain(chain(fmu, "home.category", 40000, categories=FAST_CATEGORIES), FAST_CATEGORIES)


@pytest.mark.parametrize("sparsity, drop", [(0, 0.25), (1, 0.6), (2, 0.85)])
def test_feedback_is_dropped_with_the_sparsity_probability(fmu, sparsity, drop):
    present = chain(fmu, "home.feedback_present", 8000, home__sparsity=sparsity)[1:]
    assert abs(np.mean(present) - (1 - drop)) <= bound(len(present), 1 - drop)


def test_observations_hide_the_truth_and_go_missing(fmu):
    slave = home(fmu, seed=4, home__speech_dropout=0.0, home__face_dropout=0.0)
    fmu.set(slave, "home.robot_room", 1)  # not the person's room
    faces, speech = [], []
    for n in range(300):
        slave.doStep(n * H, H)
        faces.append(fmu.get(slave, "home.face_missing"))
        if not fmu.get(slave, "home.speech_missing"):
            speech.append(fmu.get(slave, "home.pitch"))
    assert all(faces)
    assert speech and all(100 < p < 300 for p in speech)  # speaks sometimes, at a human pitch
    fmu.set(slave, "home.robot_room", 0)
    slave.doStep(300 * H, H)
    assert not fmu.get(slave, "home.face_missing")
    slave.freeInstance()


def request(fmu, slave):
    for n in range(1000):
        if fmu.get(slave, "home.request_active"):
            return n, fmu.get(slave, "home.intent"), fmu.get(slave, "home.request_target")
        slave.doStep(n * H, H)
    raise AssertionError("no request")


def complete(fmu, slave, n, intent, target, near=True, wrong=False):
    """Does what the request asks (or the wrong thing) and reports the step's outcome."""
    arg = (target + 1) % 4 if wrong else target
    if intent == 0:
        fmu.set(slave, "home.action_kind", NAVIGATE)
        fmu.set(slave, "home.action_arg", arg)
        fmu.set(slave, "home.robot_room", arg)
        fmu.set(slave, "home.action_done", True)
    elif intent == 1:
        fmu.set(slave, "home.action_kind", ANSWER)
        fmu.set(slave, "home.action_arg", arg)
        fmu.set(slave, "home.action_done", True)
    else:
        fmu.set(slave, "home.placed_object", arg)
    fmu.set(slave, "home.robot_near_user", near)
    slave.doStep(n * H, H)


@pytest.mark.parametrize("seed", range(6))
def test_the_fitting_action_completes_the_request(fmu, seed):
    slave = home(fmu, seed=seed)
    n, intent, target = request(fmu, slave)
    task = ("navigation", "question", "delivery")[intent]
    complete(fmu, slave, n, intent, target)
    assert fmu.get(slave, f"home.tasks_completed_{task}") == 1
    assert not fmu.get(slave, "home.request_active")
    slave.freeInstance()


@pytest.mark.parametrize("seed", range(6))
def test_the_wrong_action_completes_nothing(fmu, seed):
    slave = home(fmu, seed=seed)
    n, intent, target = request(fmu, slave)
    complete(fmu, slave, n, intent, target, wrong=True)
    assert sum(fmu.get(slave, f"home.tasks_completed_{t}") for t in ("navigation", "question", "delivery")) == 0
    slave.freeInstance()


def test_a_collision_weighs_on_the_person(fmu):
    slave = home(fmu, seed=1)
    slave.doStep(0.0, H)
    load = fmu.get(slave, "home.load")
    fmu.set(slave, "home.collision", True)
    slave.doStep(H, H)
    assert fmu.get(slave, "home.load") > load + 0.25
    slave.freeInstance()
