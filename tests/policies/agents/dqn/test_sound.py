"""twin dqn hallway: DQN choosing the sound on an IRL reward, the motion from the scripted baseline."""

from __future__ import annotations

import dataclasses
import json

import gymnasium
import numpy as np
import pytest
import torch

from policies.agents.dqn.sound import IrlSoundEnv, SupervisedTerm, _fit_rows, standardised, train, warm_start
from policies.agents.info import STOP_FILE, AgentInfo
from policies.irl import dataset, reward
from tests.helpers import run_summary, run_twin
from tests.policies.irl.test_reward import hand_made
from twin.scenarios.hallway import observation


def test_the_wrapper_gives_the_irl_rewards_of_the_chosen_sound_on_a_hand_made_observation(user_fmu):
    from twin.scenarios.hallway.env import HallwayEnv

    model = hand_made(3)
    env = IrlSoundEnv(HallwayEnv(steps=50, fmu=user_fmu), model)
    assert env.action_space.n == 7 and env.observation_space.shape == (507,)
    env.reset(seed=0)
    vector = np.zeros(observation.SIZE, dtype=np.float32)
    vector[observation.BLOCKED], vector[observation.SPEAKING] = 1.0, 0.0
    vector[observation.ODOMETRY] = [3.0, 0.1, 0.0, 0.5, 0.0]
    vector[3] = 0.9  # a keypoint's score
    env.unwrapped.last_observation = dataclasses.replace(env.unwrapped.last_observation, vector=vector)
    x = np.concatenate([vector[:500], [1.0, 0.0], [3.0, 0.1, 0.0, 0.5, 0.0]])
    z = (x - model.mean) / model.sd
    assert np.allclose(env._observe(), z, atol=1e-5)
    for sound in range(7):
        expected = float(z @ model.theta[:-1, sound] + model.theta[-1, sound])
        assert env.sound_reward(sound) == pytest.approx(expected)
    env.step_reward = "log_policy"  # twin dqn --log-policy: the same rewards less their log-partition
    assert env.sound_reward(2) == pytest.approx(float(model.log_policy(x[None])[0, 2]))
    env.step_reward = "advantage"  # twin dqn --advantage: less the best sound's reward
    best = max(float(z @ model.theta[:-1, a] + model.theta[-1, a]) for a in range(7))
    assert env.sound_reward(2) == pytest.approx(float(z @ model.theta[:-1, 2] + model.theta[-1, 2]) - best)
    env.close()


def test_with_a_reward_with_history_the_agent_sees_the_past_the_dataset_computed(user_fmu):
    from twin.scenarios.hallway.env import HallwayEnv

    model = hand_made(3, history=tuple(dataset.HISTORY))
    env = IrlSoundEnv(HallwayEnv(steps=60, fmu=user_fmu), model)
    assert env.observation_space.shape == (507 + len(dataset.HISTORY),)
    seen, vectors = [], []
    first, _ = env.reset(seed=0)
    seen.append(first)
    for step in range(60):
        vectors.append(env.unwrapped.last_observation.vector.astype(np.float32))
        observed, *_, terminated, truncated, _ = env.step(np.array([1 if step == 5 else 0]))  # one hello
        seen.append(observed)
        if terminated or truncated:
            break
    v = np.array(vectors)
    recorded = {"blocked_path": v[:, observation.BLOCKED], "speaking": v[:, observation.SPEAKING],
                "keypoints": v[:, observation.KEYPOINTS], "odometry": v[:, observation.ODOMETRY]}
    history = dataset.history(recorded, env.unwrapped.config.control_step, tuple(dataset.HISTORY))
    n = len(dataset.HISTORY)
    columns = np.array(seen[:len(v)])[:, -n:] * model.sd[-n:] + model.mean[-n:]
    assert np.allclose(columns, history, atol=1e-4)
    assert v[:, observation.SPEAKING].sum() > 0 and history[:, 1].min() == 0.0  # the hello played, its start seen
    env.close()


class _States(gymnasium.Env):
    """Only the spaces of the DQN's env (the reward's columns, seven sounds), for a DQN built without the twin."""

    def __init__(self, columns: int) -> None:
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (columns,), np.float32)
        self.action_space = gymnasium.spaces.Discrete(7)


@pytest.mark.parametrize("step_reward", ["advantage", "log_policy"])
def test_the_warm_start_fits_the_q_network_to_the_step_reward_of_every_sound(step_reward):
    from stable_baselines3 import DQN

    model = hand_made(3)
    model.theta *= 0.05  # rewards of a few units, as the fitted rewards' (the hand-made one's are tens)
    rng = np.random.default_rng(8)
    X = model.mean + model.sd * rng.normal(size=(3_000, len(model.mean)))
    dqn = DQN("MlpPolicy", _States(len(model.mean)), seed=0, device="cpu", policy_kwargs={"net_arch": [128, 64]})
    fit = warm_start(dqn, model, step_reward, X, epochs=20)
    assert fit["rows"] == 3_000 and fit["last_epoch_loss"] < fit["first_epoch_loss"] / 5
    target = getattr(model, step_reward)(X)
    with torch.no_grad():
        q = dqn.q_net(torch.as_tensor(standardised(model, X))).numpy()
        assert torch.equal(dqn.q_net_target(torch.as_tensor(standardised(model, X[:5]))), dqn.q_net(
            torch.as_tensor(standardised(model, X[:5]))))  # the target network starts from the fit too
    assert np.mean(np.abs(q - target)) < 0.1 * np.mean(np.abs(target))
    assert np.mean(q.argmax(axis=1) == target.argmax(axis=1)) > 0.9  # it chooses as the reward does


def test_the_supervised_term_holds_the_q_network_to_the_step_reward_once_dqn_learns():
    """SupervisedTerm after a rollout: DQN's gradient steps of Huber(Q(s, .), r(s, .)) on recorded states, none
    before DQN itself starts learning."""
    from stable_baselines3 import DQN

    model = hand_made(3)
    model.theta *= 0.05
    X = model.mean + model.sd * np.random.default_rng(9).normal(size=(2_000, len(model.mean)))
    dqn = DQN("MlpPolicy", _States(len(model.mean)), seed=0, device="cpu", learning_starts=100, batch_size=64,
              gradient_steps=2, policy_kwargs={"net_arch": [128, 64]})
    states, targets = _fit_rows(model, "advantage", X)
    term = SupervisedTerm(states, targets, seed=1)
    term.init_callback(dqn)

    def error():
        with torch.no_grad():
            return float(torch.nn.functional.smooth_l1_loss(dqn.q_net(states), targets))

    before = error()
    dqn.num_timesteps = 100  # not past learning_starts: DQN does not learn, nor does the term
    term.on_rollout_end()
    assert error() == before and term.losses == []
    dqn.num_timesteps = 101
    for _ in range(1_500):
        term.on_rollout_end()
    assert len(term.losses) == 3_000  # DQN's gradient_steps a rollout
    assert error() < before / 5
    with torch.no_grad():
        chosen = dqn.q_net(states).argmax(dim=1)
    assert float((chosen == targets.argmax(dim=1)).float().mean()) > 0.9


def test_the_supervised_term_without_a_warm_start_is_one_line_and_a_failure(tmp_path):
    hand_made().save(tmp_path / "reward")
    result = run_twin("dqn", "hallway", "--reward", str(tmp_path / "reward"), "--steps", "10", "--supervised",
                      "--out", str(tmp_path / "agent"))
    assert result.returncode != 0 and "give them (twin dqn --warm-start DATASET ...)" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "agent").exists()


def test_a_warm_start_from_no_dataset_is_one_line_and_a_failure(tmp_path):
    hand_made().save(tmp_path / "reward")
    (tmp_path / "empty").mkdir()
    for folder, message in (("missing", "no dataset folder"), ("empty", "is not a Minari dataset")):
        result = run_twin("dqn", "hallway", "--reward", str(tmp_path / "reward"), "--steps", "10", "--warm-start",
                          str(tmp_path / folder), "--out", str(tmp_path / "agent"))
        assert result.returncode != 0 and message in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "agent").exists()


@pytest.mark.slow
def test_a_tiny_dqn_trains_and_runs_an_episode_in_the_twin(tmp_path, user_fmu):
    hand_made().save(tmp_path / "reward")
    agent = tmp_path / "agent"
    result = run_twin("dqn", "hallway", "--reward", str(tmp_path / "reward"), "--steps", "300", "--episode-steps",
                      "150", "--pedestrians", "2", "--out", str(agent), check=True, timeout=300)
    assert result.stdout.strip().splitlines()[-1] == str(agent)
    info = json.loads((agent / "agent.json").read_text())
    assert info["algo"] == "dqn" and info["steps"] == 300 and (agent / "model.zip").is_file()
    progress = json.loads((agent / "progress.json").read_text())  # what an experiment's display reads
    assert progress["steps"] == progress["target"] == 300 and "training: 100%" in result.stderr
    from policies.agents.train import episodes

    ends, returns = episodes(agent)  # its training episodes, for an experiment's returns and curves
    assert list(ends) == [150, 300] and len(returns) == 2 and (agent / "learning_curve.png").is_file()
    summary = run_summary(tmp_path, "hallway", "--policy", str(agent), "--steps", "100", "--pedestrians", "2")
    assert summary["steps"] == 100 and summary["policy_decisions"] == 100 and summary["policy_timeouts"] == 0
    assert reward.load(agent).theta.shape == (508, 7)  # the reward it learnt on travels with it
    for command in (["train", "--resume", str(agent)], ["policy", "serve", str(agent)]):
        refused = run_twin(*command, timeout=120)
        assert refused.returncode == 1 and "a DQN agent (twin dqn) is not one twin train resumes" in refused.stderr
        assert len(refused.stderr.strip().splitlines()) == 1 and "Traceback" not in refused.stderr


def test_a_dqn_run_stops_at_its_stop_file_and_saves_what_it_learnt(tmp_path, user_fmu):
    """How an experiment's driver ends its runs (Ctrl-C): the run takes the file and saves itself."""
    hand_made().save(tmp_path / "reward")
    agent = tmp_path / "agent"
    agent.mkdir()
    (agent / STOP_FILE).touch()
    train(str(tmp_path / "reward"), str(agent), steps=5_000, pedestrians=2, episode_steps=150, progress=False)
    info = AgentInfo.load(agent)
    assert 0 < info.steps < 5_000 and (agent / "model.zip").is_file() and not (agent / STOP_FILE).exists()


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


def test_a_reward_folder_as_a_policy_plays_its_argmax_sound_at_every_step(tmp_path, user_fmu):
    """`twin run hallway --policy REWARD_DIR`: the reward's own choice, no learning (GreedyRewardPolicy)."""
    from twin.scenarios.user_behaviour import SOUNDS

    model = hand_made(3, history=True)
    for favoured in (0, SOUNDS.index("hello")):  # no_sound in every state; hello in every state
        model.theta[:] = 0.0
        model.theta[-1, favoured] = 1.0  # the bias row: this sound is the argmax everywhere
        model.save(tmp_path / SOUNDS[favoured])
        summary = run_summary(tmp_path, "hallway", "--policy", str(tmp_path / SOUNDS[favoured]), "--steps", "60",
                              "--pedestrians", "1", "--seed", "1000")
        played = {sound for sound, p in summary["sound_precision"].items() if p is not None}
        assert played == {"no_sound", SOUNDS[favoured]}  # hello at every step the speaker is free
    result = run_twin("run", "reaching", "--policy", str(tmp_path / "hello"), "--steps", "5")
    assert result.returncode != 0 and "is a reward of the hallway scenario, not reaching" in result.stderr
