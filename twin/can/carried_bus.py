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

from typing import Any, ClassVar

import can

from twin.can.frames import pack, unpack_all
from twin.can.local_bus import LocalBus


class CarriedBus(LocalBus):
    """channel: the bus's name; buses on it in this process hear each other (as `local` buses do, on a
    channel of their own), and `deliver` and `take` move its frames to and from the step messages."""

    channels: ClassVar[dict[str, list[LocalBus]]] = {}

    def __init__(self, channel: Any = "default", receive_own_messages: bool = False, **kwargs: Any) -> None:
        super().__init__(channel, receive_own_messages, **kwargs)
        self.channel_info = f"twin CAN bus {channel}, carried in step messages"
        self._sent: list[bytes] = []

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self._sent.append(pack(msg))
        super().send(msg, timeout)


def deliver(channel: str, frames: bytes) -> None:
    """Frames from the other side (packed, see twin.can.frames) to every bus on `channel` in this process."""
    messages = unpack_all(frames)
    for bus in CarriedBus.channels.get(channel, ()):
        for message in messages:
            bus._queue.put(message)


def take(channel: str) -> bytes:
    """The frames the buses on `channel` sent since the last take, packed, bus by bus in the order sent."""
    sent = []
    for bus in CarriedBus.channels.get(channel, ()):
        sent.extend(bus._sent)
        bus._sent.clear()
    return b"".join(sent)
