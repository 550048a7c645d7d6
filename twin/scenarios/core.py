"""What a scenario is: the one class that names everything a task is made of.

A scenario plug-in is a package with a Scenario subclass, found by name in
the `twin.scenarios` plug-in group (twin.plugins; pyproject.toml registers
the three shipped ones). Its class attributes name its parts, so that
`twin run`, the Gymnasium env, the policy participant and the learners all
take them from one place:

    config_class   the configuration (a frozen dataclass of twin.config settings; its
                   fmu_start_values() give the user model's profile and parameters)
    fmu_model      the user model's FMU, built from fmus/ (UserBehaviour) unless --fmu names another
    world          the physics participant (a PhysicsTwin: PyBullet, the robot on its CAN drivers)
    controller     the robot-side half of every policy (twin.policy.controller.Controller)
    observation    the module that defines the policy's observation vector (named slices, SIZE)
    metrics        the observer that sums a run up and gives the per-tick reward
    env            the scenario's Gymnasium env (twin.scenarios.env.CoSimEnv), registered as env_id
    task           what a learner needs to know: state, masks, deviation, intents, hyperparameters
    user_reads     the user model's outputs the scenario reads besides those its connections() pass on;
                   with them and the start values, contract(): what it sets on and reads from the user model
                   (twin.fmu.contract, docs/user-models.md), and the only user outputs that cross

Participants, in Gauss-Seidel order: user (the UserBehaviour FMU), policy
(a PolicyParticipant: the controller and a policy), world (the physics).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import asdict
from pathlib import Path
from types import ModuleType
from typing import Any, ClassVar

from twin import config as configuration
from twin.errors import TwinError
from twin.fmu import contract as contracts
from twin.fmu.build import fmu_sha256
from twin.master import Connection, Observer
from twin.participant import ParticipantSpec, Values


class Metrics(Observer):
    """An observer that sums a run up for the scenario's summary and scores each step.

    The user-behaviour FMU scores what the robot did in the previous tick, so a step's reward exists once
    the user has stepped: `reward` is then the reward of the transition that just ended (what the env
    gives a learner for its last decision), and episode_return sums it.
    """

    reward = 0.0
    episode_return = 0.0

    def step_reward(self, master) -> float:
        """The reward of the transition that ended with the user's step that just happened."""
        return 0.0

    def on_participant_step(self, master, name: str) -> None:
        if name == "user":
            self.reward = self.step_reward(master)
            self.episode_return += self.reward

    def summary(self, master) -> dict[str, Any]:
        return {"episode_return": self.episode_return}


class Scenario(ABC):
    """A task: who takes part, how they are wired, what a run reports.

    config: the run's configuration. fmu: the user-behaviour FMU. policy: the --policy value.
    """

    name: ClassVar[str]
    title: ClassVar[str]
    config_class: ClassVar[type]
    fmu_model: ClassVar[str] = "UserBehaviour"
    world: ClassVar[type]
    controller: ClassVar[type]
    observation: ClassVar[ModuleType]
    metrics_class: ClassVar[type[Metrics]]
    env: ClassVar[type]
    env_id: ClassVar[str]
    task: ClassVar[type]
    # CLI flags that set configuration fields: flag destination -> field name.
    flags: ClassVar[dict[str, str]] = {}
    order = ("user", "policy", "world")
    topics = {"user": "user/observation", "policy": "policy/action", "world": "world/state"}
    hash_names = {"world": "robot"}  # see twin.observers.TrajectoryHash
    # `twin replay --policy`: None where another policy's decisions may be compared with the recorded ones on
    # the recorded observations (the policy is asked at the same ticks whatever it decides, and what it sees
    # does not hold its own earlier decisions), else why not, in a line.
    rescoring: ClassVar[str | None] = ("the scenario does not say that its policy is asked at fixed ticks and sees "
                                       "nothing of its own earlier decisions")
    # The user model's outputs the scenario reads besides those its connections() pass on: what its metrics,
    # env, task and demonstrator read from master.outputs["user"]. With them the scenario's contract
    # (contract()) is complete; None: not declared, the contract names only what the connections do.
    user_reads: ClassVar[tuple[str, ...] | None] = None
    # Variables the twin sets that a user model need not have (then they are not set): the profile selector
    # of a model with several, and the behaviour step of one that steps at the communication step.
    user_optional: ClassVar[tuple[str, ...]] = ("scenario", "control_period")

    def __init__(self, config, fmu: Path, policy: str = "scripted", names: dict[str, str] | None = None) -> None:
        """names: a map from the contract's variable names to those of the FMU (twin fmu check --map)."""
        self.config, self.fmu, self.policy = config, Path(fmu), policy
        self.names = dict(names or {})

    @classmethod
    def contract(cls, config=None) -> contracts.Contract:
        """What this scenario sets on and reads from its user model (twin.fmu.contract), with `config`'s start
        values (the defaults if None), from the names its connections, user_reads and fmu_start_values() use,
        looked up in the model description of fmu_model in fmus/."""
        scenario = cls(config or cls.config_class(), Path(f"{cls.fmu_model}.fmu"))
        inputs, outputs, peers = [], [], {}
        for c in scenario.connections():
            (source, out), (target, inp) = Connection.parse(c.source), Connection.parse(c.target)
            if target == "user":
                inputs.append(inp)
                peers.setdefault(inp, []).append(c.source)
            if source == "user":
                outputs.append(out)
                peers.setdefault(out, []).append(c.target)
        for name in cls.user_reads or ():
            peers.setdefault(name, []).append("the scenario's metrics, env and task")
        parameters = scenario.config.fmu_start_values()
        optional = [name for name in cls.user_optional
                    if name in parameters or name in inputs or name in (cls.user_reads or ())]
        return contracts.build(cls.name, cls.fmu_model, parameters, inputs, [*outputs, *(cls.user_reads or ())],
                               optional, complete=cls.user_reads is not None, peers=peers)

    @classmethod
    def configure(cls, path: str | Path | None = None, **flags):
        """The configuration: defaults, then the file, then the flags that were given."""
        config = configuration.load(cls.config_class, path, cls.name) if path else cls.config_class()
        given = {k: v for k, v in flags.items() if v is not None}
        for flag in given:
            if flag not in cls.flags:
                raise TwinError(f"--{flag.replace('_', '-')} does not apply to the {cls.name} scenario")
        return configuration.replace(config, **{cls.flags[k]: v for k, v in given.items()})

    @classmethod
    def default_file(cls) -> str:
        return configuration.dump(cls.config_class(), cls.name, cls.title)

    @classmethod
    def config_from_json(cls, data: dict[str, Any]):
        return cls.config_class(**data)

    @classmethod
    def make_task(cls, config=None):
        """The learner's view of this scenario run with `config` (the defaults if None)."""
        config = config or cls.config_class()
        return cls.task(config, cls.controller(config).action_space)

    @property
    def steps(self) -> int:
        return self.config.steps

    @property
    def control_step(self) -> float:
        return self.config.control_step

    def specs(self, can: dict[str, Any], policy_options: dict[str, Any] | None = None) -> list[ParticipantSpec]:
        """Participant specs in stepping order; `can` is the CAN bus spec both CAN nodes join;
        policy_options: the run's settings for the policy's factory (twin.policy.core.PolicyRequest)."""
        config = asdict(self.config)
        user = {"path": str(self.fmu), "sha256": fmu_sha256(self.fmu), "start": self.config.fmu_start_values()}
        # A plug-in whose user model fmus/ does not keep has no contract: it gets every output, sets every value.
        contract = self.contract(self.config) if contracts.has_source(self.fmu_model) else None
        if contract and contract.complete:  # only what the scenario reads crosses; a plug-in that has not said
            user["outputs"] = [v.name for v in contract.outputs]  # what it reads gets everything
        if contract and contract.optional:
            user["optional"] = contract.optional
        if self.names:
            user["names"] = dict(self.names)
        return [
            ParticipantSpec("fmu", "user", user),
            ParticipantSpec("policy", "policy", {
                "scenario": self.name, "policy": self.policy, "seed": self.config.seed, "can": can,
                "can_timeout": self.config.can_timeout_s, "scenario_config": config,
                "options": dict(policy_options or {})}),
            ParticipantSpec("world", "world", {"scenario": self.name, "scenario_config": config, "can": can}),
        ]

    @abstractmethod
    def connections(self) -> list[Connection]:
        """How outputs feed inputs."""

    def safe_outputs(self, name: str) -> Values:
        """What a missed step of a remote participant is replaced by."""
        if name == "policy":
            return {**self.controller(self.config).idle_outputs(), "can_frames": 0, "safe": True}
        return {}

    def metrics(self) -> Metrics:
        """A fresh observer for the scenario's figures."""
        return self.metrics_class(self.config)

    def summary_lines(self, summary: dict[str, Any]) -> list[str]:
        """The scenario's own lines of the printed summary."""
        return []

    @classmethod
    def ros2_mapping(cls):
        """What `twin ros2 bridge` publishes and takes for this scenario (a twin.ros2.bridge.Mapping), or None:
        the scenario has no ROS 2 face."""
        return None
