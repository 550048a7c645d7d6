"""What every scenario has: a configuration, participants and their wiring, metrics, a summary."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import asdict
from pathlib import Path
from typing import Any, ClassVar

from twin import config as configuration
from twin.errors import TwinError
from twin.master import Connection, Observer
from twin.participant import ParticipantSpec, Values


class Metrics(Observer):
    """An observer that sums a run up for the scenario's summary."""

    def summary(self, master) -> dict[str, Any]:
        return {}


class Scenario(ABC):
    """A task: who takes part, how they are wired, what a run reports.

    Participants are named user (the UserBehaviour FMU), policy (the policy
    service) and robot (the physics twin) and step in that order.
    """

    name: ClassVar[str]
    title: ClassVar[str]
    config_class: ClassVar[type]
    # CLI flags that set configuration fields: flag destination -> field name.
    flags: ClassVar[dict[str, str]] = {}
    order = ("user", "policy", "robot")
    topics = {"user": "user/observation", "policy": "policy/action", "robot": "robot/state"}

    def __init__(self, config, fmu: Path, policy: str = "scripted") -> None:
        self.config, self.fmu, self.policy = config, Path(fmu), policy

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

    @property
    def steps(self) -> int:
        return self.config.steps

    @property
    def control_step(self) -> float:
        return self.config.control_step

    def config_json(self) -> dict[str, Any]:
        return asdict(self.config)

    def policy_spec(self, can: dict[str, Any], extra: dict[str, Any] | None) -> ParticipantSpec:
        return ParticipantSpec("policy", "policy", {
            "policy": self.policy, "scenario": self.name, "seed": self.config.seed, "can": can,
            "can_timeout": self.config.can_timeout_s, "controller": self.config_json(), **(extra or {})})

    @abstractmethod
    def specs(self, can: dict[str, Any], policy_extra: dict[str, Any] | None = None) -> list[ParticipantSpec]:
        """Participant specs in stepping order; `can` is the CAN bus spec both CAN nodes join."""

    @abstractmethod
    def connections(self) -> list[Connection]:
        """How outputs feed inputs."""

    def safe_outputs(self, name: str) -> Values:
        """What a missed step of a remote participant is replaced by."""
        if name == "policy":
            from policies.service import controller_for

            return {**controller_for(self.name, self.config_json()).idle_outputs(), "can_frames": 0, "safe": True}
        return {}

    @abstractmethod
    def metrics(self) -> Metrics:
        """A fresh observer for the scenario's figures."""

    def summary_lines(self, summary: dict[str, Any]) -> list[str]:
        """The scenario's own lines of the printed summary."""
        return []
