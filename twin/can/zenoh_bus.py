"""A python-can interface that carries CAN frames over Zenoh.

Registered as python-can interface "zenoh" (entry point `can.interface`), so
`can.Bus(interface="zenoh", channel="twin/0/can/arm", ...)` works anywhere
python-can does. Every bus on the same channel (a Zenoh key expression) sees
every frame the others send, as on a wire; a bus does not receive its own
frames unless asked to.

Wire format of one sample: one frame in the layout of twin.can.frames (Linux
SocketCAN's struct can_frame, 16 bytes).
"""

from __future__ import annotations

import os
import queue
from typing import Any

import can
import zenoh

from twin.can.frames import FRAME, pack, unpack
from twin.transport.session import open_session


class ZenohBus(can.BusABC):
    """CAN over Zenoh.

    channel: the key expression of the bus, e.g. "twin/<twin_id>/can/arm".
    session: an open zenoh.Session to use; else one is opened from `connect`.
    connect: Zenoh endpoints to connect to when opening a session (e.g.
        ["tcp/127.0.0.1:7447"]); such a session listens on nothing.
    receive_own_messages: also deliver this bus's own frames to itself.
    """

    def __init__(self, channel: str, session: zenoh.Session | None = None, connect: list[str] | None = None,
                 receive_own_messages: bool = False, **kwargs: Any) -> None:
        super().__init__(channel=channel, **kwargs)
        self.channel_info = f"Zenoh CAN bus on {channel}"
        self._owns_session = session is None
        if session is None:
            session = open_session(connect=list(connect or []))
        self._session = session
        self._tag = os.urandom(8)
        self._receive_own = receive_own_messages
        self._queue: queue.Queue[can.Message] = queue.Queue()
        self._publisher = session.declare_publisher(channel, encoding=zenoh.Encoding.APPLICATION_OCTET_STREAM,
                                                    congestion_control=zenoh.CongestionControl.BLOCK, express=True)
        self._subscriber = session.declare_subscriber(channel, self._on_sample)

    def _on_sample(self, sample: zenoh.Sample) -> None:
        attachment = sample.attachment
        if not self._receive_own and attachment is not None and attachment.to_bytes() == self._tag:
            return
        payload = sample.payload.to_bytes()
        if len(payload) != FRAME.size:
            return  # not a CAN frame; the bus carries nothing else
        message = unpack(payload)
        message.channel = self.channel_info
        self._queue.put(message)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self._publisher.put(pack(msg), attachment=self._tag)

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        try:
            if timeout is None:
                return self._queue.get(), False
            if timeout <= 0:
                return self._queue.get_nowait(), False
            return self._queue.get(timeout=timeout), False
        except queue.Empty:
            return None, False

    def shutdown(self) -> None:
        super().shutdown()
        self._subscriber.undeclare()
        self._publisher.undeclare()
        if self._owns_session:
            self._session.close()
