"""A CAN bus's frames for a recording (twin.recording.Tap): a listener on the bus, as a logger on a real wire,
that sends nothing; every frame it hears is written with its DBC message and signals, decoded by the bus's
database (cantools; twin.can.codec where it covers the message), values as sent, not range-checked."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import orjson

from twin.can import database
from twin.can.bus import open_bus
from twin.can.codec import codec
from twin.can.local_bus import LocalBus
from twin.recording import Tap, json_text

FRAME_SCHEMA = {"type": "object", "required": ["id", "extended", "data", "message", "signals"], "properties": {
    "id": {"type": "integer", "minimum": 0, "description": "arbitration id"},
    "extended": {"type": "boolean", "description": "29-bit id"},
    "data": {"type": "string", "pattern": "^([0-9a-f]{2}){0,8}$", "description": "the data bytes, hex"},
    "message": {"type": ["string", "null"], "description": "the DBC message of the id (null: none)"},
    "signals": {"type": "object", "additionalProperties": {"type": "number"},
                "description": "the DBC signals, scaled (physical units)"}}}


def schema(bus: str) -> dict[str, Any]:
    """The JSON Schema of a /twin/can/<bus> message."""
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": "urn:twin:recording:can",
            "title": f"the CAN frames on bus {bus} during one tick, with their DBC signals", "type": "object",
            "required": ["v", "type", "bus", "tick", "time", "frames"],
            "properties": {"v": {"const": 1}, "type": {"const": "can"}, "bus": {"const": bus},
                           "tick": {"type": "integer", "minimum": 0, "description": "the tick that ended"},
                           "time": {"type": "number", "minimum": 0},
                           "frames": {"type": "array", "items": FRAME_SCHEMA,
                                      "description": "in the order they were sent"}}}


class _Heard:
    """A LocalBus's queue that keeps its frames in a list."""

    def __init__(self, frames: list) -> None:
        self.put = frames.append


class CanTap(Tap):
    """bus: its name (the topic is /twin/can/<bus>). spec: the bus the CAN nodes join (twin.can.bus). dbc: its
    database. Opened before the nodes send their first frames (the world's at initialisation)."""

    def __init__(self, bus: str, spec: dict[str, Any], dbc: str | Path) -> None:
        self.topic = f"/twin/can/{bus}"
        self.channels = {self.topic: (f"twin.can.{bus}", schema(bus))}
        self.db = database.load(dbc)
        self._bus = open_bus(spec)
        self._heard: list | None = None
        if isinstance(self._bus, LocalBus) and not self._bus.receive_own_messages:
            # In this process (local, carried): what the other buses hand it goes straight into a list, read
            # once a tick, instead of through a queue, frame by frame
            self._heard = []
            self._bus._queue = _Heard(self._heard)
        self._head = f'{{"v":1,"type":"can","bus":{json_text(bus)},"tick":'
        self._messages: dict[tuple[int, bool], tuple[str, Any]] = {}

    def _message(self, arbitration_id: int, extended: bool) -> tuple[str, Any, int]:
        """The id's message name (as JSON), its decoder and its length."""
        key = (arbitration_id, extended)
        known = self._messages.get(key)
        if known is None:
            try:
                message = self.db.get_message_by_frame_id(arbitration_id)
                if message.is_extended_frame != extended:
                    raise KeyError(arbitration_id)
                fast = codec(message)
                decode = fast.decode if fast else (
                    lambda data, m=message: m.decode(bytes(data), decode_choices=False, scaling=True))
                known = (json_text(message.name), decode, message.length)
            except KeyError:
                known = ("null", None, 0)
            self._messages[key] = known
        return known

    def _frames(self) -> list:
        heard = self._heard
        if heard is not None:
            frames = heard[:]
            heard.clear()
            return frames
        frames = []
        while (frame := self._bus.recv(timeout=0.0)) is not None:
            frames.append(frame)
        return frames

    def take(self, master, tick: int):
        texts, known, dumps = [], self._messages, orjson.dumps
        for frame in self._frames():
            data, extended = frame.data, frame.is_extended_id
            name, decode, length = known.get((frame.arbitration_id, extended)) or \
                self._message(frame.arbitration_id, extended)
            signals = "{}"
            if decode is not None and len(data) == length and not frame.is_remote_frame:
                try:
                    signals = dumps(decode(data)).decode()  # a DBC's values are finite numbers
                except Exception:  # a frame the database cannot read: its bytes say what it was
                    signals = "{}"
            texts.append(f'{{"id":{frame.arbitration_id},"extended":{"true" if extended else "false"},'
                         f'"data":"{data.hex()}","message":{name},"signals":{signals}}}')
        return ((self.topic, tick, f'{self._head}{tick},"time":{master.time!r},"frames":[{",".join(texts)}]}}'),)

    def close(self) -> None:
        self._bus.shutdown()
