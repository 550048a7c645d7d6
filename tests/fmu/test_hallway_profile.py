"""UserBehaviour's hallway profile: how many people, how fast they walk, how they react to the robot."""

import math

import numpy as np
import pytest

from tests.fmu.fmi import Fmu
from twin.scenarios.hallway.config import COUNT_WEIGHTS

H = 0.1
SOUND = {"none": 0, "happy": 1, "hello": 2, "oops": 3, "oh_surprised_block": 4, "request_assistance": 5,
         "thankyou-bye": 6}
APPROACHING, GREETING, BLOCKING, STEPPING_ASIDE, ASIDE, GUIDING, STOPPED, LEAVING = 2, 3, 4, 5, 6, 7, 8, 9


@pytest.fixture(scope="module")
def fmu(user_fmu):
    return Fmu(user_fmu)


def hallway(fmu, **start):
    return fmu.started(scenario=2, control_period=H, **start)


def bound(n, p, sigmas=4.5):
    return sigmas * math.sqrt(max(p * (1 - p), 1e-12) / n)


def test_pedestrian_counts_follow_the_studys_distribution(fmu):
    counts = []
    for seed in range(3000):
        slave = hallway(fmu, seed=seed)
        counts.append(fmu.get(slave, "hallway.pedestrian_count"))
        slave.freeInstance()
    counts = np.array(counts)
    weights = np.array(COUNT_WEIGHTS) / sum(COUNT_WEIGHTS)
    assert weights[0] > 0.85  # mostly one person, as in the study's Table 3
    for k, p in enumerate(weights, start=1):
        assert abs(np.mean(counts == k) - p) <= bound(len(counts), p) + 1e-9, k


def test_a_fixed_count_is_kept(fmu):
    slave = hallway(fmu, seed=3, hallway__pedestrians=4)
    assert fmu.get(slave, "hallway.pedestrian_count") == 4
    assert [fmu.get(slave, f"hallway.person{i}.present") for i in range(5)] == [False, True, True, True, False]
    slave.freeInstance()


def test_passers_by_walk_at_realistic_speeds_and_keep_their_distance(fmu):
    speeds, gaps = [], []
    for seed in range(12):
        slave = hallway(fmu, seed=seed, hallway__pedestrians=5, hallway__event_start=1000.0)
        fmu.set(slave, "hallway.robot_y", 5.0)  # the robot stays out of the way
        for n in range(300):
            slave.doStep(n * H, H)
            if n > 50:
                people = [(fmu.get(slave, f"hallway.person{i}.x"), fmu.get(slave, f"hallway.person{i}.y"))
                          for i in range(1, 5)]
                speeds += [fmu.get(slave, f"hallway.person{i}.speed") for i in range(1, 5)]
                gaps += [math.dist(a, b) for i, a in enumerate(people) for b in people[i + 1:]]
        slave.freeInstance()
    speeds = np.array(speeds)
    assert 1.15 < speeds.mean() < 1.5  # the preferred speeds are N(1.34, 0.26) clipped to 0.8-1.7
    assert speeds.max() <= 1.7 * 1.3 + 1e-9
    assert np.mean(np.array(gaps) < 0.5) < 0.01  # bodies (radius 0.25) rarely touch


def drive(fmu, slave, respond, steps=900, speed=0.6):
    """A robot that drives down the corridor, stopping for whoever stands close ahead; `respond` gives its sound."""
    x, trace = 1.0, []
    for n in range(steps):
        o = fmu.outputs(slave)
        ax, ay = o["hallway.person0.x"], o["hallway.person0.y"]
        blocked = o["hallway.person0.present"] and 0 < ax - x < 1.4 and abs(ay) < 0.6
        v = 0.0 if blocked else speed
        x += v * H
        fmu.set(slave, "hallway.robot_x", x)
        fmu.set(slave, "hallway.robot_speed", v)
        fmu.set(slave, "hallway.sound", respond(n, o))
        slave.doStep(n * H, H)
        trace.append(fmu.outputs(slave))
    return trace


def handled(trace, event):
    return trace[-1][f"hallway.events_handled_{event}"], trace[-1][f"hallway.events_presented_{event}"]


def study_answer(n, o):
    state = o["hallway.person0.state"]
    if state == GREETING:
        return SOUND["hello"]
    if state == BLOCKING and n % 30 == 0:
        return SOUND["request_assistance"]
    if o["hallway.sudden_stop"]:
        return SOUND["oops"]
    return SOUND["none"]


def test_the_three_events_are_handled_when_the_robot_answers_as_the_study_did(fmu):
    for seed in range(4):
        slave = hallway(fmu, seed=seed)
        trace = drive(fmu, slave, study_answer)
        for event in ("block", "guide", "greet"):
            assert handled(trace, event) == (1, 1), (seed, event)
        slave.freeInstance()


def test_a_guide_stops_suddenly_only_while_walking(fmu):
    # A stop from standing would change nothing a robot can sense; the countdown waits while the guide does.
    stops = 0
    for seed in range(5):
        slave = hallway(fmu, seed=seed)
        trace = drive(fmu, slave, study_answer)
        for before, o in zip(trace, trace[1:]):
            if o["hallway.sudden_stop"]:
                stops += 1
                assert before["hallway.person0.speed"] >= 0.5 * 0.8, seed  # half the guide speed (GUIDE_WALKING)
        slave.freeInstance()
    assert stops == 5
    # A robot that never follows: the guide walks 2.5 m ahead, waits there 10 s without stopping (a countdown that
    # ran on regardless would end within 6 s), then leaves unguided, and the next event can come.
    waited = 0
    for seed in range(9):
        slave = hallway(fmu, seed=seed, hallway__event_start=1.0)
        trace = drive(fmu, slave, study_answer, steps=200, speed=0.0)
        slave.freeInstance()
        if trace[0]["hallway.event"] == 2:
            waited += 1
            states = [o["hallway.person0.state"] for o in trace]
            assert not any(o["hallway.sudden_stop"] for o in trace), seed
            left = states.index(LEAVING)
            assert set(states[:left]) == {GUIDING} and 100 < left < 140, (seed, left)
            assert handled(trace, "guide") == (0, 1), seed
    assert waited >= 2


def test_a_silent_robot_handles_none_and_ignored_greetings_lower_engagement(fmu):
    for seed in range(3):
        slave = hallway(fmu, seed=seed)
        trace = drive(fmu, slave, lambda n, o: SOUND["none"])
        for event in ("block", "guide", "greet"):
            assert handled(trace, event)[0] == 0
        greeting = [o["hallway.person0.engagement"] for o in trace if o["hallway.person0.state"] == GREETING]
        after = next(o["hallway.person0.engagement"] for o, before in zip(trace[1:], trace)
                     if before["hallway.person0.state"] == GREETING and o["hallway.person0.state"] == LEAVING)
        assert after == pytest.approx(greeting[-1] - 0.3)
        slave.freeInstance()


def test_blocking_people_step_aside_with_the_configured_probability(fmu):
    asides, trials = 0, 0
    for seed in range(300):
        slave = hallway(fmu, seed=seed, hallway__step_aside_probability=0.35)
        for n in range(400):  # drive up to the first block, ask once
            if fmu.get(slave, "hallway.event") != 1:
                x = 1.0 + 0.6 * n * H
                fmu.set(slave, "hallway.robot_x", x)
            if fmu.get(slave, "hallway.person0.state") == BLOCKING:
                fmu.set(slave, "hallway.sound", SOUND["request_assistance"])
                slave.doStep(n * H, H)
                trials += 1
                asides += fmu.get(slave, "hallway.person0.state") == STEPPING_ASIDE
                break
            slave.doStep(n * H, H)
        slave.freeInstance()
    assert trials > 250
    assert abs(asides / trials - 0.35) <= bound(trials, 0.35)


def test_collisions_are_counted_once_per_contact(fmu):
    slave = hallway(fmu, seed=1)
    for n, contact in enumerate([0, 1, 1, 1, 0, 0, 1, 0]):
        fmu.set(slave, "hallway.collision", bool(contact))
        slave.doStep(n * H, H)
    assert fmu.get(slave, "hallway.collisions") == 2
    slave.freeInstance()
