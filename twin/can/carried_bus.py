"""CAN for a participant in its own process, its frames riding in its step messages: python-can interface
"carried".

A tick of a participant in another process was one step query and its reply, plus a Zenoh put per CAN frame
each way (eight a tick for the arm), each with its own wake-ups on both sides. Instead the frames travel in
the step exchange: the master's end (twin.deploy.CanCarrier) puts the frames its in-process nodes sent into
the step query, and the participant's reply brings back the frames it sent. On this side the bus is this
one: `deliver` hands it a query's frames before the participant steps, `take` collects what it sent for the
reply. The frames are real frames of the DBC, checked and counted by the nodes as on any bus; the order is
the in-process one, so a trajectory is the same wherever its participants run.
"""

from __future__ import annotations

import queue
import threading
from typing import Any

import can

from twin.can.frames import pack, unpack_all

_buses: dict[str, list["CarriedBus"]] = {}
_lock = threading.Lock()


class CarriedBus(can.BusABC):
    """channel: the bus's name (its frames are delivered and taken by it)."""

    def __init__(self, channel: Any = "default", receive_own_messages: bool = False, **kwargs: Any) -> None:
        super().__init__(channel=channel, **kwargs)
        self.channel_info = f"twin CAN bus {channel}, carried in step messages"
        self._channel = str(channel)
        self.receive_own_messages = receive_own_messages
        self._queue: queue.SimpleQueue[can.Message] = queue.SimpleQueue()
        self._sent: list[bytes] = []
        with _lock:
            _buses.setdefault(self._channel, []).append(self)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self._sent.append(pack(msg))
        for bus in _buses.get(self._channel, ()):  # other nodes on the channel in this process hear it too
            if bus is not self or self.receive_own_messages:
                bus._queue.put(msg)

    def recv(self, timeout: float | None = None) -> can.Message | None:
        if self._filters:
            return super().recv(timeout)
        try:
            if timeout is not None and timeout <= 0:
                return self._queue.get_nowait()
            return self._queue.get(timeout=timeout)
        except queue.Empty:
            return None

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        try:
            if timeout is not None and timeout <= 0:
                return self._queue.get_nowait(), False
            return self._queue.get(timeout=timeout), False
        except queue.Empty:
            return None, False

    def shutdown(self) -> None:
        super().shutdown()
        with _lock:
            peers = _buses.get(self._channel, [])
            if self in peers:
                peers.remove(self)
            if not peers:
                _buses.pop(self._channel, None)


def deliver(channel: str, frames: bytes) -> None:
    """Frames from the other side (packed, see twin.can.frames) to every bus on `channel` in this process."""
    messages = unpack_all(frames)
    for bus in _buses.get(channel, ()):
        for message in messages:
            bus._queue.put(message)


def take(channel: str) -> bytes:
    """The frames the buses on `channel` sent since the last take, packed, in the order they were sent."""
    sent = []
    for bus in _buses.get(channel, ()):
        sent.extend(bus._sent)
        bus._sent.clear()
    return b"".join(sent)
