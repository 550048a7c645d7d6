"""The one interface every co-simulation participant sits behind.

A participant is a simulator the master steps in lockstep: the physics twin,
a user-behaviour FMU, a policy. It declares nothing up front; the scenario
wires outputs to inputs by name. Values are JSON-compatible (float, int,
bool, lists of floats) so that the same participant runs in the master's
process or behind a Zenoh transport in its own.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, Union

from twin.clock import Clock
from twin.errors import TwinError

Value = Union[float, int, bool, list]
Values = dict[str, Value]


class StepTimeout(Exception):
    """The participant did not answer within the master's step timeout."""


class ParticipantError(TwinError):
    """A participant failed (an FMU error status, an exception in a remote process)."""


@dataclass(frozen=True)
class ParticipantSpec:
    """What to build, by registered kind, and with which JSON configuration.

    A spec is what crosses a process boundary: a remote host builds the very
    participant the master would have built in-process.
    """

    kind: str
    name: str
    config: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "name": self.name, "config": self.config}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> "ParticipantSpec":
        return cls(data["kind"], data["name"], dict(data.get("config", {})))


class Participant(ABC):
    """A simulator stepped by the master.

    Subclasses implement initialize and step; safe_outputs says what the
    master substitutes when a step is missed.
    """

    name: str
    # Whether, having fallen behind in another process, it may answer only the newest step and skip the
    # others (a policy may; an FMU, whose time must advance step by step, may not).
    skips_stale_steps = False

    @abstractmethod
    def initialize(self, clock: Clock) -> Values:
        """Prepares the run and returns the outputs at t_0."""

    @abstractmethod
    def step(self, tick: int, inputs: Values) -> Values:
        """Advances from t_tick to t_(tick+1) with the given inputs and returns the outputs at t_(tick+1)."""

    def safe_outputs(self, last: Values) -> Values:
        """Outputs the master applies when this participant misses a step. Default: hold the last ones."""
        return dict(last)

    def terminate(self) -> dict[str, Any]:
        """Ends the run and returns a JSON report (counters, statistics)."""
        return {}
