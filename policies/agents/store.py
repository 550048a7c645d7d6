"""An agent's folder: everything needed to run, evaluate, serve or resume it.

    agent.json        what was trained: scenario, algorithm, options, hyperparameters, steps, wall time
    config.toml       the scenario configuration it was trained with
    model.zip         the Stable-Baselines3 model (its own format)
    belief.pt         the intent belief (unless --no-intent)
    safe_policy.pt    π_safe of the KL penalty (with --safe-kl; --safe-from clone: the clone's weights)
    checkpoints/      model_<steps>_steps.zip, every --checkpoint-every steps
    monitor/          per-episode returns and lengths (Stable-Baselines3 Monitor CSV)
    measures.csv      the scenario's moments of interest through training (reaching: the hand at each ISI end)
    progress.json     steps done and the recent mean return, rewritten every few seconds while it trains
    eval/             periodic evaluations (evaluations.npz)
    tb/               TensorBoard logs
    learning_curve.png
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch

from policies.agents.common.automaton import CounterexampleAutomaton
from policies.agents.common.context import HISTORY_OF, AgentContext, View
from policies.agents.common.safety import ClonedSafePolicy, SafePolicy
from policies.agents.common.view import make_context
from policies.agents.ppo.ppo import IntentPPO
from policies.agents.sac.sac import IntentSAC
from twin.errors import TwinError

AGENT_FILE = "agent.json"
BELIEF_FILE = "belief.pt"
AUTOMATON_FILE = "automaton.json"
STOP_FILE = "stop"  # written into a training run's folder to end it early (common.callbacks.StopFile)
# What the agent's state means: bumped whenever a Task's state (scaling, layout) changes, so that an agent
# trained on other inputs is refused instead of acting on numbers it never saw.
STATE_VERSION = 1


@dataclass
class AgentInfo:
    scenario: str
    algo: str
    intent: bool
    seed: int = 0
    envs: int = 1
    target_steps: int = 0
    steps: int = 0
    wall_time_s: float = 0.0
    kl_weight: float | None = None  # λ_δ, None: no KL penalty
    safe_from: str = "demonstrations"  # π_safe: an MLP cloned from them, or "clone": the warm-started agent, frozen
    warm_start: bool = False  # cloned from the scripted policy before learning
    dagger_rounds: int = 0  # rounds of DAgger's aggregation after the clone (the clone drove, scripted labelled)
    masking: bool = True
    entropy_schedule: bool = False
    consistency_discount: float | None = None
    hyperparameters: dict[str, Any] = field(default_factory=dict)
    # Config changes in force for the first part of training: {"until": fraction, "overrides": {field: value}}
    curriculum: dict[str, Any] | None = None
    state_version: int = STATE_VERSION  # agents saved before the field existed had version 1
    intent_in_state: bool = True  # False: a --no-intent agent whose state has the intent removed (see View)
    history: int = 0  # states in the GRU-encoded interaction history (see View), 0: none
    history_of: str = "ticks"  # what the history's states are: "ticks" or "decisions" (see View)
    previous_action: bool = False  # the previous decision embedded (eq. 1; see View)
    long_term: int = 0  # sub-trajectories the multi-timescale value attends over (eqs. 10-13; see View), 0: none
    automaton: bool = False  # a counterexample automaton (section 3.4) masks its illegal transitions
    automaton_every: int = 0  # policy updates between the automaton's rebuilds in training
    soft_update: float | None = None  # PPO: τ of the soft update (section 3.5), None: none
    critic_warmup: int = 0  # PPO: decisions whose updates trained only the value
    # The run's schedule, which --resume keeps (agents saved before these fields had the defaults)
    eval_every: int = 0  # steps between periodic evaluations (0: ten in the run)
    eval_episodes: int = 2  # episodes per periodic evaluation (0: none)
    checkpoint_every: int = 0  # steps between checkpoints (0: five in the run)

    def save(self, folder: Path) -> None:
        (Path(folder) / AGENT_FILE).write_text(json.dumps(self.__dict__, indent=2) + "\n")

    @classmethod
    def load(cls, folder: Path) -> "AgentInfo":
        path = Path(folder) / AGENT_FILE
        try:
            info = cls(**json.loads(path.read_text()))
        except FileNotFoundError:
            raise TwinError(f"{folder} is not a trained agent (no {AGENT_FILE}; see twin train)") from None
        except (TypeError, ValueError) as error:
            raise TwinError(f"{path} is broken: {error}") from None
        if info.history_of not in HISTORY_OF:
            raise TwinError(f"{path} is broken: history_of is one of {', '.join(HISTORY_OF)}, got {info.history_of!r}")
        if info.state_version != STATE_VERSION:
            raise TwinError(f"{folder} was trained on state version {info.state_version}; this twin gives agents "
                            f"state version {STATE_VERSION}: train it again")
        return info


def belief_file(folder: Path, info: AgentInfo) -> Path | None:
    """The agent's belief model, None for a --no-intent agent."""
    return Path(folder) / BELIEF_FILE if info.intent else None


def agent_context(folder: Path, info: AgentInfo, config, belief=None) -> AgentContext:
    """The context the trained agent in `folder` decides in; belief: its belief model if already loaded."""
    automaton = CounterexampleAutomaton.load(Path(folder) / AUTOMATON_FILE) if info.automaton else None
    return make_context(info.scenario, config, belief or belief_file(folder, info), info.kl_weight, view_of(info),
                        automaton)


def view_of(info: AgentInfo) -> View:
    """How the agent saw its scenario in training."""
    return View(info.masking, info.intent_in_state, info.history, info.previous_action, info.long_term,
                info.history_of)


def is_agent(folder) -> bool:
    return (Path(folder) / AGENT_FILE).is_file()


def algorithm(name: str):
    """The learner class of `twin train`'s agents (a `twin dqn` agent is served by twin run and twin eval only)."""
    try:
        return {"ppo": IntentPPO, "sac": IntentSAC}[name]
    except KeyError:
        raise TwinError(f"a {name.upper()} agent (twin {name}) is not one twin train resumes or twin policy serve "
                        "serves; it runs with twin run --policy DIR and twin eval DIR") from None


def save_safe_policy(policy: SafePolicy | ClonedSafePolicy, folder: Path) -> None:
    if isinstance(policy, ClonedSafePolicy):
        saved = {"kind": "clone", "weights": policy.policy.state_dict()}
    else:
        saved = {"state_size": policy.net[0].in_features, "hidden": policy.net[0].out_features, "std": policy.std,
                 "weights": policy.state_dict()}
    torch.save(saved, Path(folder) / "safe_policy.pt")


def load_safe_policy(folder: Path, model) -> SafePolicy | ClonedSafePolicy:
    """π_safe of the agent in `folder`, whose loaded model is `model` (a cloned π_safe is a copy of its
    policy's structure with the saved weights)."""
    saved = torch.load(Path(folder) / "safe_policy.pt", weights_only=True)
    if saved.get("kind") == "clone":
        policy = ClonedSafePolicy(model.policy)
        policy.policy.load_state_dict(saved["weights"])
        return policy
    policy = SafePolicy(saved["state_size"], model.action_space, saved["hidden"], saved["std"])
    policy.load_state_dict(saved["weights"])
    policy.eval()
    return policy


def load_model(folder: Path, info: AgentInfo, env=None, space=None):
    """The Stable-Baselines3 model of an agent folder, for acting (π_safe, which only training uses, is
    attached by a resumed run: load_safe_policy). space: the observation space it will be given (its
    AgentContext's); a model trained on another is refused."""
    folder = Path(folder)
    model = algorithm(info.algo).load(folder / "model.zip", env=env, device="cpu")
    if space is not None and model.observation_space != space:
        raise TwinError(f"{folder}: the agent's observation space does not match this version of twin "
                        f"or its agent.json")
    return model
