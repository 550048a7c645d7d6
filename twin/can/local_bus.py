"""CAN inside one process without copies: python-can interface "local".

python-can's `virtual` interface deep-copies every message for every receiver, which was a third of a
tick's CAN cost. Here a frame is handed to the other nodes on its channel as it is: twin's nodes only read
the frames they receive, never change them. Everything else is python-can's (BusABC: recv, filters,
context manager), so any python-can code can use it: can.Bus(interface="local", channel="arm").
"""

from __future__ import annotations

import queue
import threading
from typing import Any

import can

_channels: dict[str, list["LocalBus"]] = {}
_lock = threading.Lock()


class LocalBus(can.BusABC):
    """channel: buses on the same channel in this process hear each other.
    receive_own_messages: also deliver this bus's own frames to itself."""

    def __init__(self, channel: Any = "default", receive_own_messages: bool = False, **kwargs: Any) -> None:
        super().__init__(channel=channel, **kwargs)
        self.channel_info = f"twin local CAN bus {channel}"
        self._channel = str(channel)
        self.receive_own_messages = receive_own_messages
        self._queue: queue.SimpleQueue[can.Message] = queue.SimpleQueue()
        with _lock:
            self._peers = _channels.setdefault(self._channel, [])
            self._peers.append(self)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        for bus in self._peers:
            if bus is not self or self.receive_own_messages:
                bus._queue.put(msg)

    def recv(self, timeout: float | None = None) -> can.Message | None:
        if self._filters:  # python-can's loop applies them
            return super().recv(timeout)
        try:  # without filters, straight from the queue (BusABC.recv's loop was a tenth of a tick's CAN cost)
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
            if self in self._peers:
                self._peers.remove(self)
            if not self._peers:
                _channels.pop(self._channel, None)
