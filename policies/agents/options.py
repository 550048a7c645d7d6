"""What `twin train` is asked for (TrainOptions), the studies' hyperparameters for it, and the requests
it refuses before any work. Light on purpose: no torch, so a refused request costs a fraction of a second
and an experiment plan is checked without the learners (policies.experiments.plan)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium

from policies.scripted import can_label
from twin import scenarios
from twin.errors import TwinError

# Where π_safe of the KL term comes from: the study's MLP cloned from the scripted policy's demonstrations,
# or the agent itself as its warm start (and DAgger) left it, frozen (common.safety.ClonedSafePolicy)
SAFE_FROM = ("demonstrations", "clone")
HISTORY_OF = ("ticks", "decisions")  # what --history's states are (common.context.View)


@dataclass
class TrainOptions:
    """What `twin train` was asked for."""

    scenario: str
    algo: str = "ppo"
    intent: bool = True
    steps: int = 100_000
    seed: int = 0
    out: str | None = None
    envs: int = 1
    processes: bool = False  # the envs in worker processes (SubprocVecEnv), not all in this one
    train_freq: int | None = None  # SAC: env steps (per env) between updates; None: the task's default
    gradient_steps: int | None = None  # SAC: gradient steps per update (-1: one per env step collected)
    config: str | None = None
    belief: str | None = None  # a belief model to use instead of fitting one
    belief_episodes: int = 8
    safe_kl: float | None = None  # λ_δ of eq. (9); None: no KL penalty
    safe_from: str = "demonstrations"  # π_safe: an MLP cloned from them (the study's), or "clone" (see train)
    demo_episodes: int = 4
    warm_start: bool = False  # clone the scripted policy into the agent before it learns
    dagger_rounds: int = 0  # with warm_start: rounds of demo_episodes the clone drives, scripted labels (DAgger)
    masking: bool = True
    entropy_schedule: bool = True  # PPO: eq. (17)
    consistency_discount: float | None = 0.9  # PPO with a belief: γ_min; None: constant γ
    soft_update: float | None = None  # PPO: τ of the soft update of the acting network (section 3.5); None: none
    critic_warmup: int = 0  # PPO: decisions whose updates train only the value (IntentPPO), 0: none
    intent_in_state: bool | None = None  # None: as `intent` (View); a resumed agent's own otherwise
    history: int = 0  # the GRU-encoded interaction history's length (View; the study: 10), 0: none
    history_of: str = "ticks"  # its states: one a control step, or one a decision (the study's; View)
    action_embedding: bool = False  # the previous decision embedded, eq. (1) (View.previous_action)
    long_term: int = 0  # PPO: sub-trajectories of the multi-timescale value, eqs. (10)-(13) (View), 0: none
    automaton: bool = False  # PPO, one discrete decision: the counterexample automaton (section 3.4)
    automaton_every: int = 50  # policy updates between its rebuilds (the study: 50)
    eval_every: int = 0  # steps between evaluations (0: ten in the run)
    eval_episodes: int = 2  # episodes per evaluation (0: no evaluations)
    net: list[int] | None = None  # hidden layer sizes of the policy and value networks (None: the task's)
    learning_rate: float | None = None  # the optimisers' step size (None: the task's, 3e-4 in every scenario)
    # Config changes for the first part of training, {"until": fraction of the steps, "overrides": {field:
    # value}}: the Reacher study's 50-50 first half. Applied from an episode's start, as ML-Agents does.
    curriculum: dict[str, Any] | None = None
    checkpoint_every: int = 0  # steps between checkpoints (0: five in the run)
    progress: bool = True


def ppo_rollout(n_steps: int, envs: int, steps: int) -> int:
    """Decisions between two PPO updates: the study's n_steps (split over the envs), no longer than a run
    of `steps` (so a short run still learns), at least 32 an env."""
    return max(32, min(n_steps // envs, steps // envs)) * envs


def hyperparameters(options: TrainOptions, task, steps: int) -> dict[str, Any]:
    """The studies' defaults, with the rollout no longer than the run (so a short run still learns)."""
    params = json.loads(json.dumps(task.defaults[options.algo]))
    params["policy_kwargs"] = {**params.get("policy_kwargs", {})}
    if options.net is not None:
        params["policy_kwargs"]["net_arch"] = list(options.net)
    if options.learning_rate is not None:
        params["learning_rate"] = options.learning_rate
    if options.algo == "ppo":
        rollout = ppo_rollout(params["n_steps"], options.envs, steps)
        params["n_steps"] = rollout // options.envs
        params["batch_size"] = min(params["batch_size"], rollout)
    else:
        params["learning_starts"] = min(params["learning_starts"], max(steps // 10, 1))
        for name in ("train_freq", "gradient_steps"):
            if getattr(options, name) is not None:
                params[name] = getattr(options, name)
    return params


def default_envs(processes: bool = False) -> int:
    """`twin train`'s default number of environments. In one process 8: on this 2-core machine PPO reaching
    learned at 1796 env steps/s with 8, 1617 with 4, 970 with 1 (the learner's forward pass is batched over
    them); in worker processes one per core (docs/performance.md)."""
    return (os.cpu_count() or 1) if processes else 8


def check_algorithm(options: TrainOptions, task) -> None:
    """Refuses a mechanism the algorithm or the scenario's actions do not have (`twin bench --train` checks
    this alone: it makes its own folder and belief)."""
    if options.algo not in task.algorithms:
        kind = "discrete" if task.mask_size else "continuous"
        raise TwinError(f"--algo {options.algo} does not fit the {options.scenario} scenario's {kind} actions "
                        f"(use {' or '.join(task.algorithms)})")
    if options.safe_kl is not None and options.algo != "ppo":
        raise TwinError("--safe-kl is a PPO mechanism (eq. 8); SAC regulates its policy by its entropy")
    if options.automaton:
        if options.algo != "ppo":
            raise TwinError("--automaton shapes PPO's rewards and masks its actions; SAC's actions are continuous")
        if not isinstance(task.action_space, gymnasium.spaces.Discrete):
            raise TwinError(f"--automaton judges one discrete decision a step; the {options.scenario} scenario's "
                            f"actions are {type(task.action_space).__name__}")
        if options.processes:
            raise TwinError("--automaton learns from every environment's decisions in one process; drop "
                            "--env-processes")
    if options.long_term and options.algo != "ppo":
        raise TwinError("--long-term is this PPO's value (eqs. 10-13); SAC's critics take no trajectories")
    if options.soft_update is not None and options.algo != "ppo":
        raise TwinError("--soft-update is this PPO's mechanism (section 3.5); SAC's target networks have their own tau")
    if options.critic_warmup and options.algo != "ppo":
        raise TwinError("--critic-warmup holds this PPO's policy still while its value learns; SAC has no such phase")
    if options.critic_warmup and options.critic_warmup >= options.steps:
        raise TwinError(f"--critic-warmup {options.critic_warmup} leaves the policy no decision to learn from in a "
                        f"run of {options.steps} steps; ask for fewer, or more --steps")
    if options.critic_warmup:  # the warm-up is of whole updates: those at or before its decisions
        rollout = hyperparameters(options, task, options.steps)["n_steps"] * options.envs
        if options.critic_warmup < rollout:
            raise TwinError(f"--critic-warmup {options.critic_warmup} ends before PPO's first update, after one "
                            f"rollout of {rollout} decisions; ask for {rollout} or more")
    if options.algo != "sac" and (options.train_freq, options.gradient_steps) != (None, None):
        raise TwinError("--train-freq and --gradient-steps are SAC settings; PPO updates once per rollout")


def _check_warm_start(options: TrainOptions) -> None:
    if options.safe_from not in SAFE_FROM:
        raise TwinError(f"--safe-from is one of {', '.join(SAFE_FROM)}, got {options.safe_from!r}")
    if options.safe_from == "clone" and (options.safe_kl is None or not options.warm_start):
        raise TwinError("--safe-from clone makes the warm start's clone the KL term's pi_safe; add --safe-kl and "
                        "--warm-start")
    if not options.dagger_rounds:
        return
    if not options.warm_start:
        raise TwinError("--dagger-rounds refines the clone of --warm-start; add --warm-start")
    if not can_label(options.scenario):
        raise TwinError(f"--dagger-rounds needs a scripted policy that labels states another driver reached; "
                        f"the {options.scenario} scenario's cannot (home's can)")


def check(options: TrainOptions) -> Path:
    """Refuses what cannot be trained, in one line, before any work is done (and before torch is imported:
    `twin train` checks here first); returns the run's folder."""
    cls = scenarios.get(options.scenario)
    check_algorithm(options, cls.make_task(cls.configure(options.config, seed=options.seed)))
    _check_warm_start(options)
    if options.history_of != "ticks" and not options.history:
        raise TwinError(f"--history-of {options.history_of} says what --history's states are; add --history STATES")
    out = Path(options.out or f"runs/{options.scenario}-{options.algo}{'' if options.intent else '-no-intent'}")
    if out.exists() and any(out.iterdir()):
        raise TwinError(f"{out} exists and is not empty; pick another --out, or continue it with --resume {out}")
    return out
