"""twin dqn hallway: DQN choosing the sound on an IRL reward, the motion from the scripted baseline."""

from __future__ import annotations

import json

import numpy as np
import pytest

from policies.agents.dqn.sound import IrlSoundEnv
from policies.irl import reward
from tests.helpers import run_summary, run_twin
from tests.policies.irl.test_reward import hand_made
from twin.scenarios.hallway import observation


def test_the_wrapper_gives_the_irl_rewards_of_the_chosen_sound_on_a_hand_made_observation(user_fmu):
    from twin.scenarios.hallway.env import HallwayEnv

    model = hand_made(3)
    env = IrlSoundEnv(HallwayEnv(steps=50, fmu=user_fmu), model)
    assert env.action_space.n == 7 and env.observation_space.shape == (507,)
    vector = np.zeros(observation.SIZE, dtype=np.float32)
    vector[observation.BLOCKED], vector[observation.SPEAKING] = 1.0, 0.0
    vector[observation.ODOMETRY] = [3.0, 0.1, 0.0, 0.5, 0.0]
    vector[3] = 0.9  # a keypoint's score
    x = np.concatenate([vector[:500], [1.0, 0.0], [3.0, 0.1, 0.0, 0.5, 0.0]])
    z = (x - model.mean) / model.sd
    for sound in range(7):
        expected = float(z @ model.theta[:-1, sound] + model.theta[-1, sound])
        assert env.sound_reward(vector, sound) == pytest.approx(expected)
    assert np.allclose(env.features(vector), z, atol=1e-5)
    env.close()


@pytest.mark.slow
def test_a_tiny_dqn_trains_and_runs_an_episode_in_the_twin(tmp_path, user_fmu):
    hand_made().save(tmp_path / "reward")
    agent = tmp_path / "agent"
    result = run_twin("dqn", "hallway", "--reward", str(tmp_path / "reward"), "--steps", "300", "--episode-steps",
                      "150", "--pedestrians", "2", "--out", str(agent), check=True, timeout=300)
    assert result.stdout.strip().splitlines()[-1] == str(agent)
    info = json.loads((agent / "agent.json").read_text())
    assert info["algo"] == "dqn" and info["steps"] == 300 and (agent / "model.zip").is_file()
    summary = run_summary(tmp_path, "hallway", "--policy", str(agent), "--steps", "100", "--pedestrians", "2")
    assert summary["steps"] == 100 and summary["policy_decisions"] == 100 and summary["policy_timeouts"] == 0
    assert reward.load(agent).theta.shape == (508, 7)  # the reward it learnt on travels with it
    for command in (["train", "--resume", str(agent)], ["policy", "serve", str(agent)]):
        refused = run_twin(*command, timeout=120)
        assert refused.returncode == 1 and "a DQN agent (twin dqn) is not one twin train resumes" in refused.stderr
        assert len(refused.stderr.strip().splitlines()) == 1 and "Traceback" not in refused.stderr


def test_a_missing_reward_or_one_of_another_scenario_is_one_line_and_a_failure(tmp_path):
    result = run_twin("dqn", "hallway", "--reward", str(tmp_path / "missing"), "--steps", "10")
    assert result.returncode != 0 and "no reward folder" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    hand_made().save(tmp_path / "home")
    meta = json.loads((tmp_path / "home" / reward.REWARD_JSON).read_text())
    (tmp_path / "home" / reward.REWARD_JSON).write_text(json.dumps({**meta, "scenario": "home"}))
    result = run_twin("dqn", "hallway", "--reward", str(tmp_path / "home"), "--steps", "10")
    assert result.returncode != 0 and "reward of the 'home' scenario" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
