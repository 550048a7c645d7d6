"""The co-simulation master: integer-tick lockstep over participants.

Algorithm: Gauss-Seidel. Within a tick the participants step one after the
other in the scenario's order, each with the newest outputs of the others:
a participant earlier in the order sees the later ones' outputs of the
previous tick. The master knows nothing about robots or people; observers
(logging, hashing, visualisation) watch it without being able to change it.

A participant that does not answer within its step timeout (StepTimeout) has
its safe outputs applied for that tick, and the miss is counted. Any other
failure ends the run with a ParticipantError naming the participant and time.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Iterable, Protocol, Sequence

from twin.clock import Clock
from twin.errors import TwinError
from twin.participant import Participant, ParticipantError, StepTimeout, Values

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Connection:
    """Output `source` of one participant feeds input `target` of another, as "participant.variable"."""

    source: str
    target: str

    @staticmethod
    def parse(text: str) -> tuple[str, str]:
        participant, _, variable = text.partition(".")
        return participant, variable


def connect(pairs: Iterable[tuple[str, str]]) -> list[Connection]:
    """Connections from (source, target) pairs."""
    return [Connection(source, target) for source, target in pairs]


class Observer:
    """Watches a run: reads the master's outputs after each tick, never changes them."""

    def on_start(self, master: "Master") -> None:
        """After every participant has initialised (outputs at t_0 are in master.outputs)."""

    def on_participant_step(self, master: "Master", name: str) -> None:
        """After participant `name` stepped within a tick (its new outputs are in master.outputs): where a
        quantity that one participant computes is read as soon as it exists, e.g. the FMU's reward."""

    def on_tick(self, master: "Master", tick: int) -> None:
        """After tick `tick` completed: master.outputs hold the values at t_tick."""

    def on_stop(self, master: "Master") -> None:
        """After the participants terminated (their reports are in master.reports)."""


class Pacer(Protocol):
    """Decides when the next tick may start (as fast as possible, or wall-clock paced)."""

    def start(self) -> None: ...

    def wait(self, sim_time: float) -> None: ...


class Master:
    """Steps participants in lockstep on an integer clock.

    participants: in Gauss-Seidel order.
    connections: how outputs feed inputs; an input without a connection keeps
        the participant's own default.
    """

    def __init__(
        self,
        participants: Sequence[Participant],
        connections: Iterable[Connection],
        clock: Clock,
        observers: Iterable[Observer] = (),
        pacer: Pacer | None = None,
    ) -> None:
        self.participants = list(participants)
        names = [p.name for p in self.participants]
        if len(set(names)) != len(names):
            raise TwinError(f"participant names must be unique, got {names}")
        self.clock = clock
        self.observers = list(observers)
        # Only the observers that watch single steps are told of them (most watch whole ticks).
        self._step_observers = [o for o in self.observers
                                if type(o).on_participant_step is not Observer.on_participant_step]
        self.pacer = pacer
        self.tick = 0
        self.outputs: dict[str, Values] = {}
        self.misses: dict[str, int] = {name: 0 for name in names}
        self.reports: dict[str, dict] = {}
        self._stage = 0
        self._routes: dict[str, list[tuple[str, str, str]]] = {name: [] for name in names}
        for c in connections:
            src, out = Connection.parse(c.source)
            dst, inp = Connection.parse(c.target)
            for participant in (src, dst):
                if participant not in self._routes:
                    raise TwinError(f"connection {c.source} -> {c.target} names unknown participant '{participant}'")
            self._routes[dst].append((inp, src, out))

    @property
    def time(self) -> float:
        return self.clock.time(self.tick)

    def participant(self, name: str) -> Participant:
        for p in self.participants:
            if p.name == name:
                return p
        raise KeyError(name)

    def inputs_for(self, name: str) -> Values:
        """The inputs `name` would get if it stepped now."""
        inputs: Values = {}
        for inp, src, out in self._routes[name]:
            try:
                inputs[inp] = self.outputs[src][out]
            except KeyError:
                raise ParticipantError(f"participant '{src}' has no output '{out}' (wanted by {name}.{inp})") from None
        return inputs

    def initialize(self) -> None:
        for p in self.participants:
            self.outputs[p.name] = self._call(p, "initialize", lambda p=p: p.initialize(self.clock))
        self._notify("on_start")
        if self.pacer:
            self.pacer.start()

    def advance(self, until: str | None = None) -> None:
        """Runs participants' steps in order until the next one to step is `until`.

        With until=None it runs exactly one whole tick. Ticks roll over as
        they complete; observers see every completed tick.
        """
        ran = False
        while True:
            if until is not None and ran and self.participants[self._stage].name == until:
                return
            self._step_stage()
            ran = True
            if self._stage == 0 and until is None:
                return

    def run(self, ticks: int) -> None:
        """Runs whole ticks from the current one."""
        for _ in range(ticks):
            self.advance()

    def terminate(self) -> dict[str, dict]:
        """Terminates every participant (even after a failure) and returns their reports."""
        first_error: Exception | None = None
        for p in self.participants:
            try:
                self.reports[p.name] = p.terminate() or {}
            except Exception as error:  # keep terminating the others, report the first failure
                log.warning("terminating %s failed: %s", p.name, error)
                first_error = first_error or error
        self._notify("on_stop")
        if first_error is not None and not isinstance(first_error, TwinError):
            raise ParticipantError(f"terminating failed: {first_error}") from first_error
        return self.reports

    def _step_stage(self) -> None:
        p = self.participants[self._stage]
        inputs = self.inputs_for(p.name)
        try:
            self.outputs[p.name] = self._call(p, "step", lambda: p.step(self.tick, inputs))
        except StepTimeout:
            self.misses[p.name] += 1
            if self.misses[p.name] in (1, 10, 100) or self.misses[p.name] % 1000 == 0:
                log.warning("%s missed step %d (t=%.3f s); applying its safe outputs (%d misses)",
                            p.name, self.tick, self.time, self.misses[p.name])
            self.outputs[p.name] = p.safe_outputs(self.outputs[p.name])
        for observer in self._step_observers:
            observer.on_participant_step(self, p.name)
        self._stage = (self._stage + 1) % len(self.participants)
        if self._stage == 0:
            self.tick += 1
            self._notify("on_tick", self.tick)
            if self.pacer:
                self.pacer.wait(self.time)

    def _call(self, p: Participant, what: str, call):
        try:
            return call()
        except (StepTimeout, TwinError):
            raise
        except Exception as error:
            raise ParticipantError(f"participant '{p.name}' failed in {what} at t={self.time:g} s: {error}") from error

    def _notify(self, event: str, *args) -> None:
        for observer in self.observers:
            getattr(observer, event)(self, *args)
