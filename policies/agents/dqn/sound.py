"""`twin dqn hallway --reward DIR`: Stable-Baselines3 DQN choosing the hallway robot's sound, rewarded by a
MaxEnt IRL reward (policies.irl.reward) in place of the hand-written one.

DQN needs one discrete action. The IRL reward R(s, a) is a reward of the sound only (the study learnt which
sound the researcher played, never how the robot moved), so DQN chooses the sound, Discrete(7), and the
motion comes from the scripted baseline (policies.scripted.hallway, which sees only what any policy sees);
flattening sound x motion into Discrete(35) would ask DQN to learn a motion the reward says nothing about.
The scripted baseline's own sound is ignored.

The agent's observation is the reward's columns of the step (the study's features, and the history if
the reward has it), standardised as the reward standardises them; its reward at a step scores the sound a
it chose in the state s it chose it in (STEP_REWARDS: R(s, a), log pi(a | s) or the advantage). A reward
with history reads the episode's past (how long ago the path became blocked and the speaker started),
which the env and the policy keep from the observations they have seen, as the dataset computed it.
The folder it writes:

    agent.json    AgentInfo with algo "dqn" (so `twin run hallway --policy DIR` and `twin eval DIR` take it)
    config.toml   the hallway configuration it was trained with
    model.zip     the DQN model
    reward.json, reward.npz   a copy of the reward it learnt on
    monitor/, learning_curve.png, progress.json   its training episodes' returns and its progress, as
                  twin train's (policies.agents.store)
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Sequence
from pathlib import Path

import gymnasium
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from policies.agents.common.callbacks import ProgressBar, ProgressFile, StopFile
from policies.agents.info import STOP_FILE, AgentInfo
from policies.irl import reward as irl_reward
from policies.scripted.hallway import HallwayBaseline
from twin import config as configuration
from twin import scenarios
from twin.errors import TwinError
from twin.policy.core import Observation, Policy

SCENARIO = "hallway"
# The step reward's choices: MaxEnt IRL of one decision a state fixes R(s, a) only up to a level per state
# (policies.irl.reward), and each choice sets that level differently.
STEP_REWARDS = {
    "reward": "R(s, a)",  # the fitted level: a learner summing it is paid for reaching states
    "log_policy": "log pi(a | s)",  # level -log Z(s): states where the demonstrator is uncertain cost
    "advantage": "R(s, a) - max_a' R(s, a')",  # level -max: the reward's own sound scores 0 in every state
}


class IrlSoundEnv(gymnasium.Wrapper):
    """The hallway env with DQN's sound, the baseline's motion and the IRL reward. env: a HallwayEnv;
    reward: a policies.irl.reward.Reward; step_reward: a key of STEP_REWARDS, how a step is scored."""

    def __init__(self, env, reward, step_reward: str = "reward") -> None:
        super().__init__(env)
        if step_reward not in STEP_REWARDS:
            raise TwinError(f"no step reward {step_reward!r}; the step rewards: {', '.join(STEP_REWARDS)}")
        self.reward_model = reward
        self.step_reward = step_reward
        self.action_space = gymnasium.spaces.Discrete(reward.classes)
        columns = len(reward.mean)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (columns,), np.float32)
        self.baseline = HallwayBaseline(env.unwrapped.config)
        self._past = reward.past(env.unwrapped.config.control_step)
        self._state: np.ndarray | None = None  # the reward's columns of the last observation, unstandardised

    def _observe(self) -> np.ndarray:
        """The reward's columns of the env's new observation (advancing the episode's past), standardised."""
        self._state = self.reward_model.features_of(self.env.unwrapped.last_observation.vector, self._past)
        return standardised(self.reward_model, self._state)

    def sound_reward(self, sound: int) -> float:
        """The step reward of `sound` (STEP_REWARDS[self.step_reward]) in the state s of the last observation."""
        return float(step_scores(self.reward_model, self.step_reward)(self._state[None])[0, int(sound)])

    def reset(self, **kwargs):
        _, info = self.env.reset(**kwargs)
        self.baseline.reset(0)
        self._past.reset()
        return self._observe(), info

    def step(self, action):
        sound = int(np.asarray(action).ravel()[0])
        motion = self.baseline.act(self.env.unwrapped.last_observation)["motion"]
        r = self.sound_reward(sound)  # in the state it chose in
        _, task, terminated, truncated, info = self.env.step(np.array([sound, motion], dtype=np.int64))
        info["task_reward"] = task  # the hand-written reward, for reference only
        return self._observe(), r, terminated, truncated, info


def step_scores(reward, step_reward: str):
    """The reward's method that gives STEP_REWARDS[step_reward] of every sound for rows of raw columns."""
    return {"reward": reward.rewards, "log_policy": reward.log_policy, "advantage": reward.advantage}[step_reward]


def standardised(reward, columns: np.ndarray) -> np.ndarray:
    """The agent's observation: the reward's columns standardised as the reward standardises them."""
    return ((columns - reward.mean) / reward.sd).astype(np.float32)


def _fit_rows(reward, step_reward: str, X: np.ndarray):
    """The agent's observations of the raw rows X and the step reward of every sound at each, as tensors."""
    import torch

    return (torch.as_tensor(standardised(reward, X)),
            torch.as_tensor(step_scores(reward, step_reward)(X), dtype=torch.float32))


def warm_start(model, reward, step_reward: str, X: np.ndarray, epochs: int = 10, batch: int = 256) -> dict:
    """Fits the DQN's Q-network, before it learns, to the step reward of every sound at every state in X
    (the reward's raw columns of the recordings it was fitted on): Q(s, a) <- r(s, a) under DQN's own
    (Huber) loss, then copies it to the target network.

    DQN's own experience scores only the sound it chose; in the rare states where a sound other than
    no_sound is right (a request 1.5 s into a block), ε-greedy seldom tries it, and the network's guess
    there decides. The reward, though, scores every sound in every recorded state. With the advantage step
    reward the fit's target is Q*'s fixed point itself (every state worth 0 under the reward's choice);
    with the others it is Q's first term. A pretraining on demonstrations in the manner of DQfD (Hester et
    al. 2018), supervised by the learned reward rather than by a margin on the demonstrated action.

    epochs: passes over X (10: on an ANN reward's 190,800 rows the loss fell from 2.9 to 0.28, and the
    fitted network alone handled 4 of 10 blocks where 3 passes handled 2; about 40 s); batch: rows a
    gradient step. Returns the rows and the first and last pass's mean loss."""
    import torch

    states, targets = _fit_rows(reward, step_reward, X)
    q_net = model.q_net
    optimiser = torch.optim.Adam(q_net.parameters(), lr=1e-3)
    generator = torch.Generator().manual_seed(int(model.seed or 0))
    losses = []
    for _ in range(epochs):
        order = torch.randperm(len(states), generator=generator)
        total = 0.0
        for start in range(0, len(states), batch):
            rows = order[start:start + batch]
            loss = torch.nn.functional.smooth_l1_loss(q_net(states[rows]), targets[rows])  # DQN's own loss
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += loss.item() * len(rows)
        losses.append(total / len(states))
    model.q_net_target.load_state_dict(q_net.state_dict())
    return {"rows": len(states), "first_epoch_loss": round(losses[0], 4), "last_epoch_loss": round(losses[-1], 4)}


class SupervisedTerm(BaseCallback):
    """Keeps the warm start's fit as a term of the Q-network's loss all through learning: after every
    rollout that DQN learns from, as many gradient steps of the Huber loss between Q(s, .) and the step
    reward of every sound at a batch of the reward's recorded states as DQN takes on its own TD loss. DQfD
    (Hester et al. 2018: J(Q) = J_DQ + λ1 J_n + λ2 J_E + λ3 J_L2) keeps its supervised term J_E on the
    demonstrations the same way; here, with λ2 = 1 and no n-step or L2 term, it is supervised by the learned
    reward instead of a margin on the demonstrated sound. With the advantage step reward, where the target
    is Q*'s fixed point itself (`warm_start`), the term and DQN's own loss pull towards the same Q; it holds
    the network there in the states that come about once an episode (a greeting during a block, a guide's
    stop), which DQN's own experience visits too seldom to keep right. states, targets: `_fit_rows` of the
    recorded states."""

    def __init__(self, states, targets, seed: int) -> None:
        import torch

        super().__init__()
        self.states, self.targets = states, targets
        self.generator = torch.Generator().manual_seed(seed)
        self.losses: list[float] = []

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        import torch

        model = self.model
        if model.num_timesteps <= model.learning_starts:  # DQN itself does not learn yet
            return
        steps = model.gradient_steps if model.gradient_steps >= 0 else model.train_freq.frequency  # -1: one a step
        for _ in range(steps):
            rows = torch.randint(len(self.states), (model.batch_size,), generator=self.generator)
            loss = torch.nn.functional.smooth_l1_loss(model.q_net(self.states[rows]), self.targets[rows])
            model.policy.optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.policy.parameters(), model.max_grad_norm)
            model.policy.optimizer.step()
            self.losses.append(loss.item())


def train(reward_dir: str, out: str | None = None, steps: int = 20_000, seed: int = 0, config: str | None = None,
          pedestrians: int | None = None, episode_steps: int | None = None, progress: bool = True,
          step_reward: str = "reward", gamma: float = 0.9, warm_start_from: Sequence[Path] = (),
          supervised: bool = False) -> Path:
    """Trains DQN on the reward in `reward_dir` for `steps` steps (step_reward: a key of STEP_REWARDS;
    gamma: the discount of its Bellman target, the study's equation in section 4.4; warm_start_from:
    datasets to fit the Q-network to the reward on first, `warm_start`; supervised: keep that fit as a term
    of the loss while it learns, `SupervisedTerm`; progress: a progress bar); returns the
    agent's folder. Like `twin train`'s runs it keeps progress.json and stops at a stop file (an
    experiment's display and driver), saving what it learnt so far."""
    from stable_baselines3 import DQN
    from stable_baselines3.common import logger as sb3_logger
    from stable_baselines3.common.monitor import Monitor

    from policies.agents.train import plot_learning_curve
    from twin.scenarios.hallway.env import HallwayEnv

    if supervised and not warm_start_from:
        raise TwinError("the supervised term is fitted on the warm start's datasets: give them (twin dqn "
                        "--warm-start DATASET ...)")
    reward = irl_reward.load(Path(reward_dir))
    warm_states = None
    if warm_start_from:  # read first: a wrong dataset fails before the twin starts
        from policies.irl import dataset

        warm_states = dataset.load(list(warm_start_from), features=reward.features, with_history=reward.history).X
    cls = scenarios.get(SCENARIO)
    hallway_config = cls.configure(config) if config else cls.config_class()
    changes = {k: v for k, v in (("pedestrians", pedestrians), ("steps", episode_steps)) if v is not None}
    if changes:
        hallway_config = configuration.replace(hallway_config, **changes)
    folder = Path(out or f"dqn-{SCENARIO}")
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "monitor").mkdir(exist_ok=True)  # the episodes' returns, as twin train's (an experiment's curves)
    env = Monitor(IrlSoundEnv(HallwayEnv(config=hallway_config), reward, step_reward), str(folder / "monitor" / "env0"))
    env.reset(seed=seed)
    hyperparameters = {"learning_rate": 1e-3, "buffer_size": 50_000, "learning_starts": min(1_000, steps // 4),
                       "batch_size": 64, "gamma": gamma, "train_freq": 4, "target_update_interval": 500,
                       "exploration_fraction": 0.3, "exploration_final_eps": 0.02, "net_arch": [128, 64]}
    kwargs = {k: v for k, v in hyperparameters.items() if k != "net_arch"}
    model = DQN("MlpPolicy", env, seed=seed, device="cpu", verbose=0,
                policy_kwargs={"net_arch": hyperparameters["net_arch"]}, **kwargs)
    model.set_logger(sb3_logger.configure(str(folder), []))  # SB3's default leaves an empty /tmp/SB3-* a run
    started = time.monotonic()
    warm = None if warm_states is None else warm_start(model, reward, step_reward, warm_states)
    callbacks = [ProgressFile(folder / "progress.json", steps), StopFile(folder / STOP_FILE)]
    term = SupervisedTerm(*_fit_rows(reward, step_reward, warm_states), seed + 1) if supervised else None
    if term is not None:
        callbacks.append(term)
    if progress:
        callbacks.append(ProgressBar(steps))
    model.learn(total_timesteps=steps, callback=callbacks, progress_bar=False)
    env.close()
    model.save(folder / "model.zip")
    for name in (irl_reward.REWARD_JSON, irl_reward.REWARD_NPZ):
        shutil.copy(Path(reward_dir) / name, folder / name)
    (folder / "config.toml").write_text(configuration.dump(hallway_config, cls.name, cls.title))
    AgentInfo(scenario=SCENARIO, algo="dqn", intent=False, seed=seed, target_steps=steps,
              steps=int(model.num_timesteps),
              wall_time_s=round(time.monotonic() - started, 1),
              hyperparameters={**hyperparameters, "reward": str(Path(reward_dir).resolve()),
                               "step_reward": STEP_REWARDS[step_reward],
                               "action": "sound Discrete(7); motion from the scripted baseline",
                               "warm_start": None if warm is None else
                               {**warm, "datasets": [str(Path(d).resolve()) for d in warm_start_from]},
                               "supervised_term": None if term is None else
                               {"gradient_steps": len(term.losses),
                                "last_loss": round(float(np.mean(term.losses[-1000:])), 4) if term.losses else None},
                               }).save(folder)
    plot_learning_curve(folder)
    return folder


def is_dqn(info: AgentInfo) -> bool:
    return info.algo == "dqn"


class GreedyRewardPolicy(Policy):
    """A reward folder (twin irl --out) as a policy: its own choice argmax_a R(s, a) at every step, no
    learning, the scripted baseline's motion. What a learner on the reward would do if its sound did not
    change what comes next; and the cheapest learner to drive DAgger's rounds (twin record --policy)."""

    def __init__(self, folder: Path, config) -> None:
        self.folder = Path(folder)
        self.reward = irl_reward.load(self.folder)
        self.baseline = HallwayBaseline(config)
        self.past = self.reward.past(config.control_step)

    def reset(self, seed: int) -> None:
        self.baseline.reset(seed)
        self.past.reset()

    def sound(self, columns: np.ndarray) -> int:
        """The sound for the reward's columns of this step."""
        return int(np.argmax(self.reward.rewards(columns[None])))

    def act(self, observation: Observation):
        return {"sound": self.sound(self.reward.features_of(observation.vector, self.past)),
                "motion": self.baseline.act(observation)["motion"]}


class DqnSoundPolicy(GreedyRewardPolicy):
    """The trained sound DQN in a run: its greedy sound, the scripted baseline's motion."""

    def __init__(self, folder: Path, config) -> None:
        from stable_baselines3 import DQN

        super().__init__(folder, config)
        self.model = DQN.load(self.folder / "model.zip", device="cpu")
        if self.model.observation_space.shape != (len(self.reward.mean),):
            raise TwinError(f"{folder}: its model does not take its reward's {len(self.reward.mean)} features")

    def sound(self, columns: np.ndarray) -> int:
        sound, _ = self.model.predict(standardised(self.reward, columns), deterministic=True)
        return int(np.asarray(sound).ravel()[0])
