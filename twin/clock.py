"""Simulation time as integer ticks: t = n * h, never a running float sum."""

from __future__ import annotations

from dataclasses import dataclass

NS_PER_S = 1_000_000_000


@dataclass(frozen=True)
class Clock:
    """The master's communication clock.

    step_ns: communication step h in integer nanoseconds, so that every
    communication point n * h is exact however long the run.
    """

    step_ns: int

    def __post_init__(self) -> None:
        if self.step_ns <= 0:
            raise ValueError(f"the communication step must be positive, got {self.step_ns} ns")

    @classmethod
    def from_seconds(cls, step_s: float) -> "Clock":
        return cls(round(step_s * NS_PER_S))

    @property
    def step(self) -> float:
        """h in seconds."""
        return self.step_ns / NS_PER_S

    def time(self, tick: int) -> float:
        """t_n in seconds for tick n."""
        return tick * self.step_ns / NS_PER_S

    def ticks_in(self, duration_s: float) -> int:
        """Whole ticks in a duration; a duration that is not a whole number of steps is an error."""
        ticks = round(duration_s * NS_PER_S / self.step_ns)
        if abs(ticks * self.step_ns - duration_s * NS_PER_S) > 1e-6 * self.step_ns:
            raise ValueError(f"{duration_s} s is not a whole number of {self.step} s steps")
        return ticks
