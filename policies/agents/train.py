"""`twin train`: an intent-aware agent learns a scenario in K co-simulation environments.

What it is asked for, and what it refuses before any work, is policies.agents.options; the
folder it writes is described in policies.agents.store. With an
intent belief the agent sees [s; embed(I)]; `--no-intent` trains the same
agent on s alone. Before learning, the belief is fitted on FMU logs (unless
one is given); with --safe-kl, π_safe is cloned from the scripted policy's
demonstrations, and with --warm-start the agent itself is.
"""

from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
from tqdm import tqdm

from policies.agents.common.automaton import CounterexampleAutomaton
from policies.agents.common.callbacks import ProgressBar, ProgressFile, StopFile, write_phase
from policies.agents.common.context import View
from policies.agents.common.demonstrations import demonstrations
from policies.agents.common.entropy import EntropySchedule, default_target
from policies.agents.common.features import IntentFeatures
from policies.agents.common.long_term import MultiTimescalePolicy
from policies.agents.common.safety import ClonedSafePolicy, fit_safe_policy
from policies.agents.common.view import agent_env
from policies.agents.common.warm_start import EPOCHS, warm_start
from policies.agents.info import AUTOMATON_FILE, BELIEF_FILE, STOP_FILE, AgentInfo, resumable
from policies.agents.options import TrainOptions, check, check_algorithm, hyperparameters
from policies.agents.store import algorithm, belief_file, load_model, load_safe_policy, save_safe_policy
from policies.belief.fit import fit_belief
from policies.belief.model import IntentBelief
from twin import config as configuration
from twin import scenarios
from twin.errors import TwinError


class Curriculum(BaseCallback):
    """Keeps the environments on `overrides` until `until` of the run's `total` steps, then puts them back
    on the run's own configuration (each env from its next episode on)."""

    def __init__(self, curriculum: dict[str, Any], config, total: int) -> None:
        super().__init__()
        self.until = int(curriculum["until"] * total)
        self.before = curriculum["overrides"]
        self.after = {name: getattr(config, name) for name in self.before}
        self.phase: str | None = None

    def _set(self) -> None:
        phase = "before" if self.num_timesteps < self.until else "after"
        if phase != self.phase:
            self.training_env.env_method("reconfigure", **(self.before if phase == "before" else self.after))
            self.phase = phase

    def _on_training_start(self) -> None:
        self._set()

    def _on_step(self) -> bool:
        self._set()
        return True


class AutomatonSchedule(BaseCallback):
    """Alternates the counterexample automaton's structure with the policy: rebuilt from its window of
    samples every `every` policy updates, frozen once `freeze_at` steps are done (the last fifth of the run:
    "after the strategy is stable, the automaton structure is frozen")."""

    def __init__(self, automaton: CounterexampleAutomaton, every: int, freeze_at: int) -> None:
        super().__init__()
        self.automaton, self.every, self.freeze_at = automaton, every, freeze_at
        self.updates = 0

    def _on_rollout_end(self) -> None:
        self.updates += 1
        if self.updates % self.every == 0:
            self.automaton.rebuild()  # (a frozen one stays as it is)
            self.logger.record("automaton/states", len(self.automaton.centres))
            self.logger.record("automaton/samples", len(self.automaton.samples))
        if self.num_timesteps >= self.freeze_at:
            self.automaton.frozen = True

    def _on_step(self) -> bool:
        return True


class MeasureLog(BaseCallback):
    """Appends every `measure` the environments report (see CoSimEnv.info) to a CSV, with the training step
    it came at: the study's measures through training (reaching: the hand at each ISI end)."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path, self.columns, self._file = path, None, None

    def _on_step(self) -> bool:
        for env, info in enumerate(self.locals["infos"]):
            measure = info.get("measure")
            if measure is None:
                continue
            if self._file is None:
                self.columns = list(measure)
                fresh = not self.path.exists()
                self._file = self.path.open("a")
                if fresh:
                    self._file.write(",".join(["step", "env", *self.columns]) + "\n")
            self._file.write(",".join([str(self.num_timesteps), str(env)] +
                                      [repr(float(measure[c])) for c in self.columns]) + "\n")
        return True

    def _on_training_end(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


def _config_at(config, curriculum: dict[str, Any] | None, done: int, total: int):
    """The configuration the environments start a run (or its continuation at `done` steps) on."""
    if curriculum and done < int(curriculum["until"] * total):
        return configuration.replace(config, **curriculum["overrides"])
    return config


def _env_factory(options: TrainOptions, config, belief: Path | None, rank: int, monitor: Path | None,
                 automaton: CounterexampleAutomaton | None = None):
    def make():
        env = agent_env(options.scenario, config, belief, options.safe_kl, _view(options), automaton=automaton)
        env.reset(seed=options.seed + 1000 * rank)
        return Monitor(env, str(monitor / f"env{rank}") if monitor else None)
    return make


def _view(options: TrainOptions) -> View:
    intent_in_state = options.intent if options.intent_in_state is None else options.intent_in_state
    return View(options.masking, intent_in_state, options.history, options.action_embedding, options.long_term,
                options.history_of)


def vector_env(options: TrainOptions, config, belief: Path | None, monitor: Path | None, count: int,
               automaton: CounterexampleAutomaton | None = None):
    """`count` environments: in worker processes (SubprocVecEnv) with options.processes, else in this one;
    automaton: one they all share (in this process)."""
    factories = [_env_factory(options, config, belief, rank, monitor, automaton) for rank in range(count)]
    if count > 1 and options.processes:
        return SubprocVecEnv(factories, start_method="spawn")
    return DummyVecEnv(factories)


def train(options: TrainOptions) -> Path:
    """Trains from scratch into options.out (or runs/SCENARIO-ALGO[-no-intent]); returns the folder."""
    cls = scenarios.get(options.scenario)
    config = cls.configure(options.config, seed=options.seed)
    task = cls.make_task(config)
    out = check(options)
    _view(options)  # refuses a history_of it does not know before any work is done
    if options.intent and options.belief:
        given = IntentBelief.load(options.belief)  # a clear error now rather than in every environment
        if given.scenario != options.scenario:
            raise TwinError(f"{options.belief} is a belief for the {given.scenario} scenario, not {options.scenario}")
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.toml").write_text(configuration.dump(config, cls.name, cls.title))

    def phase(what: str) -> None:
        write_phase(out / "progress.json", options.steps, what)

    belief = None
    if options.intent:
        belief = out / BELIEF_FILE
        if options.belief:
            shutil.copyfile(options.belief, belief)
        else:
            phase("fitting the belief")
            # On the run's own configuration: a belief of the default episodes would be a belief of another
            # corridor or home (another length, people count, decision period) than the one the agent learns in.
            fit_belief(options.scenario, episodes=options.belief_episodes, held_out=2, seed=options.seed,
                       config=str(out / "config.toml")).save(belief)
    params = hyperparameters(options, task, options.steps)
    safe = demos = None
    if options.safe_kl is not None or options.warm_start:
        phase(f"recording {options.demo_episodes} demonstrations")
        demos = demonstrations(options.scenario, config, options.demo_episodes, options.seed, params["gamma"],
                               belief, options.safe_kl, _view(options))
    if options.safe_kl is not None and options.safe_from == "demonstrations":
        safe = fit_safe_policy(demos.observations["state"], demos.actions, task.action_space, seed=options.seed)
        save_safe_policy(safe, out)
    info = AgentInfo(options.scenario, options.algo, options.intent, options.seed, options.envs, options.steps,
                     kl_weight=options.safe_kl, safe_from=options.safe_from, warm_start=options.warm_start,
                     dagger_rounds=options.dagger_rounds,
                     masking=options.masking,
                     entropy_schedule=options.algo == "ppo" and options.entropy_schedule,
                     consistency_discount=options.consistency_discount if options.algo == "ppo" and options.intent
                     else None, hyperparameters=params, curriculum=options.curriculum,
                     intent_in_state=_view(options).intent_in_state, history=options.history,
                     history_of=options.history_of,
                     previous_action=options.action_embedding, long_term=options.long_term,
                     automaton=options.automaton, automaton_every=options.automaton_every if options.automaton else 0,
                     soft_update=options.soft_update if options.algo == "ppo" else None,
                     critic_warmup=options.critic_warmup,
                     eval_every=options.eval_every, eval_episodes=options.eval_episodes,
                     checkpoint_every=options.checkpoint_every)
    automaton = CounterexampleAutomaton(int(task.action_space.n), seed=options.seed) if options.automaton else None
    env = vector_env(options, _config_at(config, options.curriculum, 0, options.steps), belief, out / "monitor",
                     options.envs, automaton)
    try:
        model = _model(options, task, env, params, info, safe, out / "tb")
        if options.warm_start:
            if options.algo == "sac":  # its critics learn from the demonstrated touches too
                demos.seed_replay_buffer(model.replay_buffer)
            recorded = len(demos.actions)
            _clone(model, demos, options, phase, "", EPOCHS)
            for stage in range(1, options.dagger_rounds + 1):
                # DAgger: the clone drives, the scripted policy labels, the clone goes on learning from all the
                # labels so far, in as many minibatches as its first fit (each round costs what that cost)
                phase(f"DAgger round {stage}/{options.dagger_rounds}: the agent drives "
                      f"{options.demo_episodes} episodes, the scripted policy labels")
                demos += demonstrations(options.scenario, config, options.demo_episodes, options.seed,
                                        params["gamma"], belief, options.safe_kl, _view(options), driver=model,
                                        first_episode=stage * options.demo_episodes)
                _clone(model, demos, options, phase, f" (DAgger round {stage})",
                       math.ceil(EPOCHS * recorded / len(demos.actions)))
            if options.safe_kl is not None and options.safe_from == "clone":  # the KL keeps PPO near it
                model.safe_policy = ClonedSafePolicy(model.policy)
                save_safe_policy(model.safe_policy, out)
        _learn(model, info, options, config, belief, out, options.steps, automaton=automaton)
    finally:
        env.close()
    return out


def _clone(model, demos, options: TrainOptions, phase, what: str, epochs: int) -> None:
    with tqdm(desc=f"cloning the demonstrations{what}", unit="epoch", leave=False,
              disable=not options.progress) as bar:
        def cloned(epoch: int, epochs: int) -> None:
            bar.total = epochs
            bar.update()
            phase(f"cloning{what}, epoch {epoch}/{epochs}")

        warm_start(model, demos.observations, demos.actions, demos.returns, epochs, seed=options.seed,
                   on_epoch=cloned)


def _model(options: TrainOptions, task, env, params: dict[str, Any], info: AgentInfo, safe=None,
           tensorboard: Path | None = None):
    """The learner, as the run's options and hyperparameters say."""
    kwargs = dict(params, seed=options.seed, device="cpu", tensorboard_log=str(tensorboard) if tensorboard else None,
                  verbose=0)
    kwargs["policy_kwargs"] = {**params["policy_kwargs"], "features_extractor_class": IntentFeatures}
    if options.algo == "ppo":
        schedule = EntropySchedule(default_target(task.action_space)) if info.entropy_schedule else None
        if info.long_term:
            kwargs["policy"] = MultiTimescalePolicy
        return algorithm("ppo")(env=env, entropy_schedule=schedule, safe_policy=safe,
                                consistency_discount=info.consistency_discount, soft_update=info.soft_update,
                                critic_warmup=info.critic_warmup, **kwargs)
    return algorithm("sac")(env=env, **kwargs)


def training_rate(scenario: str, algo: str, steps: int, envs: int, seed: int = 0, processes: bool = False,
                  net: list[int] | None = None) -> tuple[float, float]:
    """(Agent steps, control steps) per second of `algo` learning `scenario` in `envs` environments, the
    learner in the loop (rollouts and updates; no evaluation, checkpoints or logs): what `twin bench
    --train` reports. An agent step is a decision; in home one lasts many control steps. The agent is the
    default one, with its intent belief, fitted first on two short episodes outside the measured time."""
    import tempfile

    from stable_baselines3.common import logger as sb3_logger

    cls = scenarios.get(scenario)
    config = cls.configure(None, seed=seed)
    task = cls.make_task(config)
    options = TrainOptions(scenario, algo, steps=steps, seed=seed, envs=envs, processes=processes, progress=False,
                           net=net)
    check_algorithm(options, task)
    with tempfile.TemporaryDirectory(prefix="twin-bench-") as folder:
        belief = Path(folder) / BELIEF_FILE
        fit_belief(scenario, episodes=2, held_out=1, seed=seed, steps=500, epochs=5).save(belief)
        params = hyperparameters(options, task, steps)
        info = AgentInfo(scenario, algo, True, seed, envs, steps, entropy_schedule=algo == "ppo",
                         consistency_discount=options.consistency_discount if algo == "ppo" else None,
                         hyperparameters=params)
        env = vector_env(options, config, belief, None, envs)
        try:
            model = _model(options, task, env, params, info)
            model.set_logger(sb3_logger.configure(folder, []))  # SB3's default leaves an empty /tmp/SB3-* a run
            ticks = sum(env.get_attr("ticks_run"))
            started = time.perf_counter()
            model.learn(steps)
            elapsed = time.perf_counter() - started
            return model.num_timesteps / elapsed, (sum(env.get_attr("ticks_run")) - ticks) / elapsed
        finally:
            env.close()


def resume(folder: Path, steps: int | None = None, progress: bool = True, eval_episodes: int | None = None) -> Path:
    """Continues the agent in `folder` up to `steps` in all (default: the steps it was started for), with
    its curriculum and its schedule of evaluations and checkpoints; eval_episodes: per periodic evaluation
    (0: none; None: as the run was started)."""
    folder = Path(folder)
    info = resumable(folder, steps)
    target = steps or info.target_steps
    config = scenarios.get(info.scenario).configure(folder / "config.toml")
    options = TrainOptions(info.scenario, info.algo, info.intent, target, info.seed, str(folder), info.envs,
                           safe_kl=info.kl_weight, safe_from=info.safe_from, masking=info.masking, progress=progress,
                           eval_every=info.eval_every,
                           eval_episodes=info.eval_episodes if eval_episodes is None else eval_episodes,
                           checkpoint_every=info.checkpoint_every, curriculum=info.curriculum,
                           intent_in_state=info.intent_in_state, history=info.history, history_of=info.history_of,
                           action_embedding=info.previous_action, long_term=info.long_term,
                           automaton=info.automaton, automaton_every=info.automaton_every or 50,
                           soft_update=info.soft_update, critic_warmup=info.critic_warmup)
    belief = belief_file(folder, info)
    automaton = None
    if info.automaton:  # its structure goes on; its window of samples starts again
        automaton = CounterexampleAutomaton.load(folder / AUTOMATON_FILE)
        automaton.frozen = False
    env = vector_env(options, _config_at(config, info.curriculum, info.steps, target), belief,
                     folder / "monitor" / f"resume{info.steps}", info.envs, automaton)
    try:
        model = load_model(folder, info, env)
        if info.kl_weight is not None:
            model.safe_policy = load_safe_policy(folder, model)
        model.tensorboard_log = str(folder / "tb")
        info.target_steps = target
        _learn(model, info, options, config, belief, folder, target - model.num_timesteps, resumed=True,
               automaton=automaton)
    finally:
        env.close()
    return folder


def _learn(model, info: AgentInfo, options: TrainOptions, config, belief, out: Path, steps: int,
           resumed: bool = False, automaton: CounterexampleAutomaton | None = None) -> None:
    every = max(1, options.eval_every or info.target_steps // 10)
    checkpoints = max(1, options.checkpoint_every or info.target_steps // 5)
    callbacks = [CheckpointCallback(max(1, checkpoints // info.envs), str(out / "checkpoints"), name_prefix="model"),
                 MeasureLog(out / "measures.csv"), ProgressFile(out / "progress.json", info.target_steps),
                 StopFile(out / STOP_FILE)]
    if info.curriculum:
        callbacks.append(Curriculum(info.curriculum, config, info.target_steps))
    if automaton is not None:
        callbacks.append(AutomatonSchedule(automaton, info.automaton_every, int(0.8 * info.target_steps)))
    eval_env = None
    if options.eval_episodes:
        (out / "eval").mkdir(exist_ok=True)
        eval_env = vector_env(TrainOptions(**{**asdict(options), "seed": options.seed + 99}), config, belief, None, 1)
        callbacks.append(EvalCallback(eval_env, n_eval_episodes=options.eval_episodes,
                                      eval_freq=max(1, every // info.envs), log_path=str(out / "eval"),
                                      deterministic=True, verbose=0))
    if options.progress:
        callbacks.append(ProgressBar(info.target_steps, model.num_timesteps))
    started = time.perf_counter()
    try:
        model.learn(steps, callback=callbacks, reset_num_timesteps=not resumed, tb_log_name="run")
    finally:
        if eval_env is not None:
            eval_env.close()
        info.wall_time_s += time.perf_counter() - started
        info.steps = int(model.num_timesteps)
        model.save(out / "model.zip")
        if automaton is not None:
            automaton.save(out / AUTOMATON_FILE)
        info.save(out)
        plot_learning_curve(out)


def episodes(folder: Path) -> tuple[np.ndarray, np.ndarray]:
    """(steps at the end of each episode, its return) from the Monitor files, in the order they ended."""
    rows = []
    for path in sorted((Path(folder) / "monitor").rglob("*.monitor.csv")):
        lines = path.read_text().splitlines()  # a JSON comment with t_start, the header r,l,t, the episodes
        start = json.loads(lines[0].lstrip("#"))["t_start"]
        for line in lines[2:]:
            r, length, t = (float(x) for x in line.split(",")[:3])
            rows.append((r, length, start + t))
    rows.sort(key=lambda row: row[2])  # by the wall-clock time they ended
    if not rows:
        return np.zeros(0), np.zeros(0)
    returns, lengths = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
    return np.cumsum(lengths), returns


def plot_learning_curve(folder: Path, path: Path | None = None) -> Path:
    """Episode returns against training steps, with a moving average, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    info = AgentInfo.load(folder)
    steps, returns = episodes(folder)
    figure, axes = plt.subplots(figsize=(7, 4))
    if len(returns):
        axes.plot(steps, returns, ".", alpha=0.3, label="episode return")
        window = max(1, len(returns) // 10)
        smooth = np.convolve(returns, np.ones(window) / window, mode="valid")
        axes.plot(steps[window - 1:], smooth, label=f"moving average ({window})")
        axes.legend()
    axes.set_xlabel("training steps")
    axes.set_ylabel("return")
    axes.set_title(f"{info.scenario} {info.algo.upper()}{'' if info.intent else ' (no intent)'}: "
                   f"{info.steps} steps, {info.wall_time_s / 60:.1f} min")
    figure.tight_layout()
    path = path or folder / "learning_curve.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path
