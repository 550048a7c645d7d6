"""A node on a CAN bus: encodes and sends frames, receives and checks the frames meant for it."""

from __future__ import annotations

import collections
import logging
import time

import can
import cantools

from twin.can.codec import codec
from twin.can.database import Rejected, decode
from twin.can.timing import frame_bits

log = logging.getLogger(__name__)


class CanNode:
    """Sends DBC messages on a python-can bus and receives the ones it consumes.

    bus: any python-can bus (virtual, socketcan, zenoh, ...).
    db: the CAN database.
    consumes: message names this node acts on. Valid frames of other messages
        are other nodes' traffic and are ignored; frames that fail a check
        (unknown id, wrong length, out-of-range value, stale counter) are
        counted by reason, logged and never applied.

    Frames carry the control tick's counter (modulo 256). A frame up to
    EARLY_TICKS ahead of the tick being collected is held for its own tick,
    not rejected: a node that fell behind (a stalled process, a late reply)
    would otherwise throw away the very frames it waits for next, wait its
    whole timeout on every tick, and never catch up.
    """

    COUNTER_MODULUS = 256
    EARLY_TICKS = 16

    def __init__(self, bus: can.BusABC, db: cantools.database.can.Database, consumes: set[str]) -> None:
        self.bus, self.db, self.consumes = bus, db, set(consumes)
        self.frames_sent = 0
        self.bits_sent = 0
        self.frames_accepted = 0
        self.rejected: collections.Counter[str] = collections.Counter()
        self._messages = {m.name: m for m in db.messages}
        self._early: dict[int, dict[str, dict]] = {}  # frames that came before their tick, by counter

    @property
    def frames_rejected(self) -> int:
        return sum(self.rejected.values())

    def send(self, message: str, signals: dict[str, float | int], checked: bool = True) -> None:
        """Encodes and sends one frame. With checked=True cantools refuses values outside the DBC
        ranges; callers that have already clamped to those ranges may skip the check."""
        spec = self._messages[message]
        fast = None if checked else codec(spec)
        data = fast.encode(signals) if fast else spec.encode(signals, scaling=True, strict=checked)
        self.bus.send(can.Message(arbitration_id=spec.frame_id, data=data, is_extended_id=spec.is_extended_frame))
        self.frames_sent += 1
        self.bits_sent += frame_bits(spec.frame_id, data, spec.is_extended_frame)

    def collect(self, counter: int, expected: int, timeout: float) -> dict[str, dict]:
        """Frames for control tick `counter`, by message name.

        Waits up to `timeout` seconds until `expected` distinct messages with
        that counter have arrived, then takes whatever else is already queued.
        """
        received = self._early.pop(counter, {})
        self.frames_accepted += len(received)
        for held in [c for c in self._early if not self._ahead(c, counter)]:
            for message in self._early.pop(held):
                self._count(Rejected("stale", f"{message} held for tick {held}, now {counter}"))
        deadline = time.perf_counter() + timeout
        while len(received) < expected:
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                break
            frame = self.bus.recv(timeout=remaining)
            if frame is None:
                break
            self._take(frame, counter, received)
        while (frame := self.bus.recv(timeout=0.0)) is not None:
            self._take(frame, counter, received)
        return received

    def _take(self, frame: can.Message, counter: int, received: dict[str, dict]) -> None:
        try:
            if frame.is_error_frame:
                raise Rejected("error frame", f"id 0x{frame.arbitration_id:X}")
            if frame.is_remote_frame:
                raise Rejected("remote frame", f"id 0x{frame.arbitration_id:X}")
            decoded = decode(self.db, frame.arbitration_id, bytes(frame.data), frame.is_extended_id)
            if decoded.message not in self.consumes:
                return
            sent_for = decoded.signals.get("Counter", counter)
            if sent_for != counter:
                if not self._ahead(sent_for, counter):
                    raise Rejected("stale", f"{decoded.message} for tick {sent_for}, now {counter}")
                self._early.setdefault(sent_for, {})[decoded.message] = decoded.signals
                return
        except Rejected as rejection:
            self._count(rejection)
            return
        self.frames_accepted += 1
        received[decoded.message] = decoded.signals

    def _ahead(self, sent_for: int, counter: int) -> bool:
        return 0 < (sent_for - counter) % self.COUNTER_MODULUS <= self.EARLY_TICKS

    def _count(self, rejection: Rejected) -> None:
        self.rejected[rejection.reason] += 1
        count = self.rejected[rejection.reason]
        if count <= 3 or count % 1000 == 0:
            log.warning("CAN frame rejected (%s, %d so far): %s", rejection.reason, count, rejection)

    def report(self) -> dict:
        return {"frames_sent": self.frames_sent, "bits_sent": self.bits_sent, "frames_accepted": self.frames_accepted,
                "frames_rejected": self.frames_rejected, "rejected_by_reason": dict(self.rejected)}

    def close(self) -> None:
        self.bus.shutdown()
