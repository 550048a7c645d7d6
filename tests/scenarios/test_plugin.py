"""A scenario is one plug-in: a fourth one, written in tests/scenarios/tracking/ and registered by one entry
point, runs through `twin run` (its participants in-process and in their own processes) and as a Gymnasium
env, with nothing of twin's own code naming it."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from tests.helpers import REPO, run_twin
from tests.scenarios.tracking.scenario import TrackingBaseline, TrackingEnv, TrackingScenario
from twin import plugins

ENTRY_POINTS = """[twin.scenarios]
tracking = tests.scenarios.tracking.scenario:TrackingScenario

[twin.baselines]
tracking = tests.scenarios.tracking.scenario:TrackingBaseline
"""


@pytest.fixture
def installed(tmp_path) -> dict:
    """The environment of a process that has the plug-in installed: a dist-info folder with its entry
    points, as `pip install` of a plug-in distribution leaves one, on the path."""
    dist = tmp_path / "twin_tracking-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: twin-tracking\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(ENTRY_POINTS)
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(REPO)])}


def _run(tmp_path, env, *flags) -> dict:
    out = tmp_path / f"summary{len(list(tmp_path.glob('summary*')))}.json"
    run_twin("run", "tracking", "--summary-json", str(out), *flags, env=env, check=True)
    return json.loads(out.read_text())


def test_twin_run_finds_the_plug_in_and_its_baseline(tmp_path, installed):
    scripted = _run(tmp_path, installed)
    random = _run(tmp_path, installed, "--policy", "random")
    assert scripted["steps"] == random["steps"] == 300
    # encoders, torques
    assert scripted["can_frames_rejected"] == 0 and scripted["can_frames_sent"] == 301 * 4 + 300 * 4
    # The baseline tracks the oscillator; random torques do not.
    assert scripted["mean_tracking_error"] < 0.5 * random["mean_tracking_error"]
    assert scripted["episode_return"] > random["episode_return"]
    shown = run_twin("config", "show", "tracking", env=installed, check=True).stdout
    assert 'scenario = "tracking"' in shown and "amplitude = 0.5" in shown


def test_the_plug_in_gives_the_same_trajectory_wherever_its_participants_run(tmp_path, installed):
    alone = _run(tmp_path, installed, "--steps", "120", "--policy", "random", "--seed", "3")
    apart = _run(tmp_path, installed, "--steps", "120", "--policy", "random", "--seed", "3", "--fmu-process",
                 "--policy-process")
    assert alone["trajectory_sha256"] == apart["trajectory_sha256"]


def test_an_unknown_scenario_is_refused_with_the_known_ones():
    result = run_twin("run", "tracking")
    assert result.returncode == 2 and "invalid choice: 'tracking'" in result.stderr


@pytest.fixture
def registered():
    plugins.register("twin.scenarios", "tracking", TrackingScenario)
    plugins.register("twin.baselines", "tracking", TrackingBaseline)
    yield
    plugins.unregister("twin.scenarios", "tracking")
    plugins.unregister("twin.baselines", "tracking")


def test_its_env_passes_the_checker_and_pays_the_metrics_reward(registered):
    env = TrackingEnv(steps=40)
    try:
        check_env(env, skip_render_check=True)
        env.reset(seed=1)
        env.action_space.seed(1)
        rewards = []
        for _ in range(40):
            _, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            rewards.append(reward)
        assert truncated and not terminated
        world, user = env.master.outputs["world"], env.master.outputs["user"]
        assert rewards[-1] == pytest.approx(-abs(world["q"][0] - user["x"]))
        assert np.all(np.array(rewards) <= 0.0) and env.metrics.episode_return < 0.0
    finally:
        env.close()
