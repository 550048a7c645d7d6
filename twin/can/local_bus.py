"""CAN inside one process without copies: python-can interface "local".

python-can's `virtual` interface deep-copies every message for every receiver, which was a third of a
tick's CAN cost. Here a frame is handed to the other nodes on its channel as it is: twin's nodes only read
the frames they receive, never change them. Everything else is python-can's (BusABC: recv, filters,
context manager), so any python-can code can use it: can.Bus(interface="local", channel="arm").
"""

from __future__ import annotations

import queue
import threading
from typing import Any, ClassVar

import can

_channels: dict[str, list["LocalBus"]] = {}
_lock = threading.Lock()


class LocalBus(can.BusABC):
    """channel: buses on the same channel in this process hear each other.
    receive_own_messages: also deliver this bus's own frames to itself."""

    channels: ClassVar[dict[str, list["LocalBus"]]] = _channels  # the buses of each channel, of this kind

    def __init__(self, channel: Any = "default", receive_own_messages: bool = False, **kwargs: Any) -> None:
        super().__init__(channel=channel, **kwargs)
        self.channel_info = f"twin local CAN bus {channel}"
        self._channel = str(channel)
        self.receive_own_messages = receive_own_messages
        self._queue: queue.SimpleQueue[can.Message] = queue.SimpleQueue()
        with _lock:
            self._peers = self.channels.setdefault(self._channel, [])
            self._peers.append(self)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        for bus in self._peers:
            if bus is not self or self.receive_own_messages:
                bus._queue.put(msg)

    def _next(self, timeout: float | None) -> can.Message | None:
        try:
            if timeout is not None and timeout <= 0:
                return self._queue.get_nowait()
            return self._queue.get(timeout=timeout)
        except queue.Empty:
            return None

    def recv(self, timeout: float | None = None) -> can.Message | None:
        if self._filters:  # python-can's loop applies them
            return super().recv(timeout)
        return self._next(timeout)  # straight from the queue (BusABC.recv's loop was a tenth of a tick's CAN cost)

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        return self._next(timeout), False

    def shutdown(self) -> None:
        super().shutdown()
        with _lock:
            if self in self._peers:
                self._peers.remove(self)
            if not self._peers:
                self.channels.pop(self._channel, None)
