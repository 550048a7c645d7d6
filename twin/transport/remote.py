"""A participant in another process, and the loop that serves one.

The master holds a RemoteParticipant: every init, step and terminate becomes a
Zenoh query on twin/<id>/participant/<name>/<operation>, answered by `serve`
in the participant's process (or by any program that speaks the protocol,
in any language). Presence is tracked with liveliness tokens, so a vanished
participant is noticed at once instead of after a timeout.

Every message carries the run's id ("run"): a participant serves one run at a
time, and the master takes replies only from the run it started; anything
else is dropped and counted (foreign_messages), never acted on. A participant
that fell behind (a stalled process) answers only the newest step query and
drops the stale ones, so it catches up at once instead of working through a
backlog the master has given up on.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
import uuid
from typing import Any, Callable

import zenoh

from twin.clock import Clock
from twin.errors import TwinError
from twin.participant import Participant, ParticipantError, ParticipantSpec, StepTimeout, Values
from twin.transport import protocol

log = logging.getLogger(__name__)


class ParticipantLost(TwinError):
    """A participant in another process died, or stayed away longer than its grace."""


DEATH_SHOWS_S = 2.0  # how long a query that ended unanswered waits to learn whether the process died


class RemoteParticipant(Participant):
    """Proxy for a participant that answers over Zenoh.

    name: the participant's name (its key chunk).
    session: the master's Zenoh session.
    twin_id: the twin's id. run_id: this run's (new_run_id()).
    spec: what the remote host should build; None for an external participant.
    safe: outputs applied over the last ones when a step is missed.
    step_timeout: seconds a step may take before it counts as missed.
    init_timeout: seconds initialisation may take (building, loading models).
    grace: seconds it may stay away before it counts as lost; death: None while its process runs, then how
    it ended.
    on_loss: "stop" (a lost participant ends the run with ParticipantLost) or "continue" (its safe outputs
    apply until the end).
    """

    def __init__(self, name: str, session: zenoh.Session, twin_id: str, spec: ParticipantSpec | None = None,
                 safe: Values | None = None, step_timeout: float = 2.0, init_timeout: float = 60.0,
                 run_id: str | None = None, grace: float = 60.0, death: Callable[[], str | None] = lambda: None,
                 on_loss: str = "stop") -> None:
        self.name, self.twin_id, self.spec = name, twin_id, spec
        self.run_id = run_id or new_run_id()
        self.safe = dict(safe or {})
        self.step_timeout, self.init_timeout = step_timeout, init_timeout
        self.grace, self._death, self.on_loss = grace, death, on_loss
        self.foreign_messages = 0
        self.stale_queries = 0  # step queries its host dropped as stale, having fallen behind
        self.lost: str | None = None  # why, once it is lost
        self._away_since: float | None = None
        self._session = session
        self._clock: Clock | None = None
        self._present = threading.Event()
        self._left = False
        self._terminating = False
        self._initialized = False
        self._liveliness = session.liveliness().declare_subscriber(
            protocol.participant_key(twin_id, name, "alive"), self._on_liveliness, history=True)
        # Every queryable on the key is asked and every reply kept (no consolidation): a reply of another
        # run's participant must not hide this run's.
        # Express: sent at once, not held up to Zenoh's 1 ms batching window (a tick waits for the reply).
        self._step = session.declare_querier(protocol.participant_key(twin_id, name, "step"), timeout=step_timeout,
                                             target=zenoh.QueryTarget.ALL, consolidation=zenoh.ConsolidationMode.NONE,
                                             express=True)

    def _on_liveliness(self, sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.PUT:
            self._present.set()
            self._away_since = None
            if self._left:
                log.warning("participant '%s' is back", self.name)
                self._left = False
        else:
            self._present.clear()
            self._left = True
            self._away_since = time.monotonic()
            if not self._terminating and self._initialized:
                log.warning("participant '%s' left; its safe outputs apply until it returns", self.name)

    @property
    def present(self) -> bool:
        return self._present.is_set()

    def wait_until_present(self, timeout: float, still_starting: Callable[[], bool] = lambda: True) -> None:
        """Blocks until the participant's liveliness token appears."""
        waited = 0.0
        while not self._present.wait(0.1):
            waited += 0.1
            if waited >= timeout:
                raise TwinError(f"participant '{self.name}' did not appear on "
                                f"{protocol.participant_key(self.twin_id, self.name, '*')} within {timeout:g} s")
            if not still_starting():
                raise TwinError(f"participant '{self.name}' stopped before it was ready")

    def _call(self, operation: str, payload: bytes, timeout: float) -> tuple[dict[str, Any] | None, float]:
        """A query's first reply of this run, waited for while the participant's process lives (None if none
        came), and the seconds after which its replies ended."""
        started = time.monotonic()
        replies = self._session.get(protocol.participant_key(self.twin_id, self.name, operation), payload=payload,
                                    encoding=protocol.ENCODING, timeout=timeout, target=zenoh.QueryTarget.ALL,
                                    consolidation=zenoh.ConsolidationMode.NONE)
        while True:
            try:
                reply = replies.try_recv()
            except zenoh.ZError:  # no more replies: timed out, or the participant vanished
                ended = time.monotonic() - started
                # A process that died closed its socket (ending the query) a moment before its parent can
                # reap it, and before its liveliness token's end arrives: give the death a moment to show.
                self._raise_if_dead(operation, wait=DEATH_SHOWS_S)
                return None, ended
            if reply is not None:
                message = self._first([reply], operation)
                if message is not None:
                    return message, time.monotonic() - started
            else:
                self._raise_if_dead(operation)
                time.sleep(0.01)

    def _raise_if_dead(self, operation: str, wait: float = 0.0) -> None:
        """ParticipantError naming how its process ended, if it did (waiting up to `wait` s to know)."""
        deadline = time.monotonic() + wait
        while (cause := self._death()) is None and time.monotonic() < deadline:
            time.sleep(0.05)
        if cause is not None:
            raise ParticipantError(f"participant '{self.name}' died in {operation}: {cause}")

    def _first(self, replies, operation: str) -> dict[str, Any] | None:
        """The first reply of this run's participant (others are counted as foreign and skipped)."""
        for reply in replies:
            if reply.ok is not None:
                try:
                    message = protocol.decode(reply.ok.payload.to_bytes(), "outputs", "report")
                except protocol.ProtocolError:
                    self.foreign_messages += 1
                    continue
                if message.get("run") != self.run_id:
                    self.foreign_messages += 1
                    continue
                return message
            raw = reply.err.payload.to_bytes()
            try:
                error = protocol.decode(raw, "error")
                if "run" in error and error["run"] != self.run_id:
                    self.foreign_messages += 1
                    continue
                text = error.get("message", "")
            except protocol.ProtocolError:
                text = raw.decode("utf-8", "replace")
                if text == "Timeout":  # Zenoh's own error reply when the query's timeout expires
                    return None
            raise ParticipantError(f"participant '{self.name}' failed in {operation}: {text}")
        return None

    def initialize(self, clock: Clock) -> Values:
        self._clock = clock
        payload = protocol.encode("init", twin=self.twin_id, run=self.run_id, step_ns=clock.step_ns,
                                  spec=self.spec.to_json() if self.spec else None)
        foreign = self.foreign_messages
        reply, ended = self._call("init", payload, self.init_timeout)
        if reply is None:
            key = protocol.participant_key(self.twin_id, self.name, "init")
            if self.foreign_messages > foreign:
                raise TwinError(f"participant '{self.name}' did not answer init: only another run's participant "
                                f"on {key} did ({self.foreign_messages - foreign} replies)")
            if ended < 0.9 * self.init_timeout:  # the query ended early: nothing there answers (a host that left)
                raise TwinError(f"participant '{self.name}' ended init unanswered after {ended:.1f} s: nothing "
                                f"on {key} answered it (a host that left, or one serving another run)")
            raise TwinError(f"participant '{self.name}' did not answer init within {self.init_timeout:g} s")
        self._initialized = True
        return reply["outputs"]

    def _check_lost(self) -> None:
        """Marks it lost when its process died or it stayed away past the grace; stops the run if asked to."""
        if self.lost is None:
            if (cause := self._death()) is not None:
                self.lost = f"its process died: {cause}"
            elif self._away_since is not None and time.monotonic() - self._away_since > self.grace:
                self.lost = f"it stayed away longer than {self.grace:g} s"
            if self.lost is not None:
                log.warning("participant '%s' is lost: %s", self.name, self.lost)
        if self.lost is not None and self.on_loss == "stop":
            raise ParticipantLost(f"participant '{self.name}' was lost ({self.lost}); the run stops "
                                  f"(--on-participant-loss continue keeps going on its safe outputs)")

    def step(self, tick: int, inputs: Values) -> Values:
        if not self._present.is_set():
            self._check_lost()
            raise StepTimeout(self.name)
        payload = protocol.encode("step", run=self.run_id, tick=tick, time=self._clock.time(tick),
                                  step=self._clock.step, inputs=inputs)
        reply = self._first(self._step.get(payload=payload, encoding=protocol.ENCODING), "step")
        if reply is None:
            self._check_lost()
            raise StepTimeout(self.name)
        if reply.get("tick") != tick + 1:
            raise ParticipantError(f"participant '{self.name}' answered step {tick} with tick {reply.get('tick')}")
        return reply["outputs"]

    def safe_outputs(self, last: Values) -> Values:
        return {**last, **self.safe}

    def terminate(self) -> dict[str, Any]:
        self._terminating = True
        try:
            if not self._present.is_set():
                return {}
            reply, _ = self._call("terminate", protocol.encode("terminate", run=self.run_id), self.init_timeout)
            report = dict(reply.get("report", {})) if reply else {}
            self.stale_queries = int(report.pop("stale_queries", 0))
            self.foreign_messages += int(report.pop("foreign_queries", 0))
            return report
        finally:
            self._step.undeclare()
            self._liveliness.undeclare()


def new_run_id() -> str:
    return uuid.uuid4().hex


def _newest(requests: queue.SimpleQueue, query: zenoh.Query) -> tuple[zenoh.Query, int]:
    """The newest of the step queries waiting after `query` (a step), and how many stale ones were dropped.
    A query of another kind is put back for after it."""
    dropped, held = 0, []
    while True:
        try:
            following = requests.get_nowait()
        except queue.Empty:
            break
        if str(following.key_expr).endswith("/step") and not held:
            query.drop()
            query, dropped = following, dropped + 1
        else:
            held.append(following)
    for other in held:
        requests.put(other)
    return query, dropped


MASTER_GRACE = 15.0  # s the master's token may stay away before its participants stop (a host outlives no master:
# it also gets SIGTERM when its parent dies)


def serve(session: zenoh.Session, twin_id: str, name: str, build: Callable[[ParticipantSpec], Participant],
          run: str | None = None, wait_for_init: float | None = None, stop: Callable[[], bool] = lambda: False
          ) -> None:
    """Answers the master's queries for participant `name` until it terminates or the master leaves (its
    liveliness token stays away MASTER_GRACE s).

    Queries are handled on this thread one at a time, in arrival order, except that for a participant that
    may skip steps (Participant.skips_stale_steps: a policy, not an FMU, whose time must advance step by
    step) only the newest of the step queries waiting is answered: the master has given up on the others.
    run: the only run whose queries it takes (its host process is told on standard input); None: the run of
    the first init. Queries of any other run are dropped unanswered and counted, never acted on.
    wait_for_init: seconds to wait for the first init before giving up with TwinError (None: for ever, as a host
    process does, whose master started it). stop: checked after every query and every 0.2 s idle; True ends
    serving (a participant whose init failed and was answered with an error, say).
    """
    requests: queue.SimpleQueue[zenoh.Query] = queue.SimpleQueue()
    master_away_since: list[float] = []  # when the master's token went, while it is away

    def on_master(sample: zenoh.Sample) -> None:
        # Its token also goes when this process stalled past Zenoh's lease and its session is being rebuilt:
        # the master is gone only if it stays away.
        if sample.kind == zenoh.SampleKind.DELETE:
            master_away_since[:] = [time.monotonic()]
        else:
            master_away_since.clear()

    queryable = session.declare_queryable(protocol.participant_key(twin_id, name, "*"), requests.put)
    master = session.liveliness().declare_subscriber(protocol.master_alive_key(twin_id), on_master, history=True)
    token = session.liveliness().declare_token(protocol.participant_key(twin_id, name, "alive"))
    participant: Participant | None = None
    stale = foreign = 0
    started, initialized = time.monotonic(), False
    try:
        while not stop():
            try:
                query = requests.get(timeout=0.2)
            except queue.Empty:
                if master_away_since and time.monotonic() - master_away_since[0] > MASTER_GRACE:
                    log.warning("the master left; %s stops", name)
                    return
                if not initialized and wait_for_init is not None and time.monotonic() - started > wait_for_init:
                    where = protocol.participant_key(twin_id, name, "*")
                    raise TwinError(f"no twin asked for participant '{name}' on {where} within {wait_for_init:g} s"
                                    ) from None
                continue
            if str(query.key_expr).endswith("/step") and getattr(participant, "skips_stale_steps", False):
                query, dropped = _newest(requests, query)
                stale += dropped
            with query:
                operation = str(query.key_expr).rsplit("/", 1)[-1]
                try:
                    message = protocol.decode(query.payload.to_bytes() if query.payload else None, operation)
                    claimed = message.get("run")
                    if (run is not None or operation != "init") and claimed != run:
                        foreign += 1  # another run's: not ours to answer, not even with an error
                        if foreign in (1, 100):
                            log.warning("%s dropped a %s query of another run (%d so far)", name, operation, foreign)
                        continue
                    if operation == "init":
                        if participant is not None:
                            participant.terminate()
                        run, initialized = claimed, True
                        participant = build(ParticipantSpec.from_json(message["spec"]))
                        outputs = participant.initialize(Clock(int(message["step_ns"])))
                        reply = protocol.encode("outputs", run=run, tick=0, outputs=outputs)
                    elif operation == "step":
                        if participant is None:
                            raise TwinError("step before init")
                        outputs = participant.step(int(message["tick"]), message["inputs"])
                        reply = protocol.encode("outputs", run=run, tick=int(message["tick"]) + 1, outputs=outputs)
                    elif operation == "terminate":
                        report = participant.terminate() if participant else {}
                        participant = None
                        query.reply(query.key_expr, protocol.encode("report", run=run, report={
                            **report, "stale_queries": stale, "foreign_queries": foreign}), encoding=protocol.ENCODING)
                        return
                    else:
                        raise protocol.ProtocolError(f"unknown operation '{operation}'")
                    query.reply(query.key_expr, reply, encoding=protocol.ENCODING, express=True)
                except Exception as error:  # the master must hear about every failure, not a timeout
                    text = str(error) if isinstance(error, TwinError) else f"{type(error).__name__}: {error}"
                    query.reply_err(protocol.encode("error", run=run, message=text), encoding=protocol.ENCODING)
    finally:
        if participant is not None:
            participant.terminate()
        token.undeclare()
        master.undeclare()
        queryable.undeclare()
