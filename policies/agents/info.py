"""An agent's record, agent.json (policies.agents.store has the rest of its folder), and the folder's
file names: what the experiment engine and the CLI read of an agent before they need torch.
"""

from __future__ import annotations

import json
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path
from typing import Any

from policies.agents.options import HISTORY_OF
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
            record = json.loads(path.read_text())
        except FileNotFoundError:
            raise TwinError(f"{folder} is not a trained agent (no {AGENT_FILE}; see twin train)") from None
        except ValueError as error:
            raise TwinError(f"{path} is broken: {error}") from None
        if not isinstance(record, dict):
            raise TwinError(f"{path} is broken: not a JSON object")
        known = {f.name: f for f in fields(cls)}
        missing = [name for name, f in known.items() if name not in record and f.default is MISSING
                   and f.default_factory is MISSING]
        unknown = sorted(set(record) - set(known))
        problems = [f"{what} {', '.join(names)}" for what, names in (("missing", missing), ("unknown", unknown))
                    if names]
        if problems:  # named, rather than as the constructor's TypeError
            raise TwinError(f"{path} is broken: {'; '.join(problems)}")
        info = cls(**record)
        if info.history_of not in HISTORY_OF:
            raise TwinError(f"{path} is broken: history_of is one of {', '.join(HISTORY_OF)}, got {info.history_of!r}")
        if info.state_version != STATE_VERSION:
            raise TwinError(f"{folder} was trained on state version {info.state_version}; this twin gives agents "
                            f"state version {STATE_VERSION}: train it again")
        return info


def is_agent(folder) -> bool:
    return (Path(folder) / AGENT_FILE).is_file()


def check_scenario(folder, info: AgentInfo, scenario: str) -> None:
    """Refuses, in one line, an agent made for another scenario than the run it is to serve."""
    if info.scenario != scenario:
        made = "cloned" if info.algo == "bc" else "trained"
        raise TwinError(f"{folder} was {made} for the {info.scenario} scenario, not {scenario}")


def check_learner(algo: str) -> None:
    """Refuses, in one line, an agent twin train did not make (a `twin dqn` or `twin bc` agent)."""
    if algo not in ("ppo", "sac"):
        raise TwinError(f"a {algo.upper()} agent (twin {algo}) is not one twin train resumes or twin policy serve "
                        "serves; it runs with twin run --policy DIR and twin eval DIR")


def resumable(folder: Path, steps: int | None) -> AgentInfo:
    """The record of the agent in `folder` that `twin train --resume` may continue to `steps` in all
    (None: the steps it was started for); refuses the rest in one line, before any learner is imported."""
    info = AgentInfo.load(folder)
    check_learner(info.algo)
    if (steps or info.target_steps) <= info.steps:
        raise TwinError(f"{folder} has trained {info.steps} steps already; ask for more with --steps")
    return info
