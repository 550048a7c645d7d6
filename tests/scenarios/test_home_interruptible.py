"""Interruptible home actions (HomeConfig.decision_period > 0): the policy is asked again while an action runs,
may let it run on (CONTINUE) or replace it at once."""

import json

import gymnasium
import numpy as np
import pytest

import twin.scenarios.envs  # noqa: F401
from twin import config as configuration
from twin.scenarios.home import observation as o
from twin.scenarios.home.actions import ACTIONS, CONTINUE, K, index
from twin.scenarios.home.config import HomeConfig
from twin.scenarios.home.task import HomeTask

ROOM = {"living_room": 0, "kitchen": 1, "bedroom": 2, "bathroom": 3, "study": 4}


def make(decision_period=1.0, steps=1500):
    config = configuration.replace(HomeConfig(), decision_period=decision_period, steps=steps)
    return gymnasium.make("twin/HomeAssistant-v0", config=config)


def room(observation):
    return int(np.argmax(observation[o.ROOM]))


def running(observation):
    return int(np.argmax(observation[o.ACTION]))


def test_the_action_space_gains_continue_only_when_interruptible(user_fmu):
    assert make(0.0).action_space.n == len(ACTIONS) and make(1.0).action_space.n == len(ACTIONS) + 1 == CONTINUE + 1


def test_a_long_action_is_asked_about_at_least_every_period_and_runs_on(user_fmu):
    env = make(1.0)
    observation, info = env.reset(seed=3)
    start, ticks = info["tick"], []
    observation, _, _, _, info = env.step(index("navigate", ROOM["study"]))
    ticks.append(info["tick"])
    while running(observation) == K["navigate"]:
        observation, _, _, _, info = env.step(CONTINUE)
        ticks.append(info["tick"])
    env.close()
    steps = np.diff([start, *ticks])
    assert len(ticks) >= 3 and steps.max() <= 10  # a drive across the flat, asked every second (or sooner)
    assert room(observation) == ROOM["study"]  # it ran on to the end


def test_another_decision_replaces_the_running_action_at_once(user_fmu):
    env = make(1.0)
    env.reset(seed=3)
    observation, _, _, _, info = env.step(index("navigate", ROOM["study"]))
    assert running(observation) == K["navigate"]
    observation, _, _, _, turned = env.step(index("navigate", ROOM["kitchen"]))
    while running(observation) == K["navigate"]:
        observation, _, _, _, info = env.step(CONTINUE)
    env.close()
    assert room(observation) == ROOM["kitchen"]


def test_continue_is_masked_when_nothing_runs():
    task = HomeTask(configuration.replace(HomeConfig(), decision_period=1.0), gymnasium.spaces.Discrete(CONTINUE + 1))
    idle, busy = np.zeros(o.SIZE), np.zeros(o.SIZE)
    idle[o.ACTION.start + K["none"]] = busy[o.ACTION.start + K["navigate"]] = 1.0
    idle[o.HOLDING.start] = busy[o.HOLDING.start] = 1.0  # holding nothing
    assert task.action_mask(idle)[CONTINUE] == 0.0 and task.action_mask(busy)[CONTINUE] == 1.0
    assert len(HomeTask(HomeConfig(), gymnasium.spaces.Discrete(len(ACTIONS))).action_mask(idle)) == len(ACTIONS)


@pytest.mark.slow
def test_the_scripted_robot_turns_to_a_changed_intent_sooner(tmp_path, user_fmu):
    from tests.helpers import run_twin

    latencies = {}
    # 5 episodes each, seeds 1-5, in one twin eval (one process, not five). Measured 2026-12-24 on seeds 1-8:
    # 4 of 8 episodes saw a change at 0.0 s (mean 17.2 s), 6 of 8 at 1.0 s (mean 1.0 s); on 1-5, 3 and 5.
    for period in (0.0, 1.0):
        path, out = tmp_path / f"home-{period}.toml", tmp_path / f"eval-{period}.json"
        path.write_text(configuration.dump(configuration.replace(HomeConfig(), decision_period=period), "home", "home"))
        run_twin("eval", "--scenario", "home", "--policy", "scripted", "--config", str(path), "--episodes", "5",
                 "--seed", "1", "--json", str(out), check=True)
        latencies[period] = json.loads(out.read_text())["runs"]
        assert len(latencies[period]) == 5
    means = {p: np.mean([s["intent_change_latency_s"] for s in runs if s["intent_change_latency_s"] is not None])
             for p, runs in latencies.items()}
    assert means[1.0] < means[0.0]
