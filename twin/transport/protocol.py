"""The twin's Zenoh protocol: key expressions and messages (see docs/protocol.md).

Keys, for a twin with id <id>:
    twin/<id>/participant/<name>/init       query: master -> participant
    twin/<id>/participant/<name>/step       query: master -> participant
    twin/<id>/participant/<name>/terminate  query: master -> participant
    twin/<id>/participant/<name>/alive      liveliness token of a participant
    twin/<id>/master/alive                  liveliness token of the master
    twin/<id>/clock                         put: tick and time after every tick
    twin/<id>/world/state                   put: the world participant's outputs (the robot, sensors, people)
    twin/<id>/user/observation              put: the user-behaviour outputs
    twin/<id>/policy/action                 put: the policy's outputs
    twin/<id>/can/<bus>                     put: a copy of every CAN frame, for watchers (16-byte SocketCAN layout)

Messages are UTF-8 JSON objects (Zenoh encoding application/json) with a
protocol version "v" and a "type"; floats use shortest round-trip notation,
so values cross unchanged, bit for bit.
"""

from __future__ import annotations

import json
from typing import Any

import zenoh

from twin.errors import TwinError

VERSION = 1
ENCODING = zenoh.Encoding.APPLICATION_JSON
OPERATIONS = ("init", "step", "terminate")


class ProtocolError(TwinError):
    """A message that is not valid under this protocol."""


def participant_key(twin_id: str, name: str, operation: str) -> str:
    return f"twin/{twin_id}/participant/{name}/{operation}"


def master_alive_key(twin_id: str) -> str:
    return f"twin/{twin_id}/master/alive"


def topic_key(twin_id: str, topic: str) -> str:
    return f"twin/{twin_id}/{topic}"


def encode(message_type: str, **fields: Any) -> bytes:
    try:
        return json.dumps({"v": VERSION, "type": message_type, **fields}, separators=(",", ":"),
                          allow_nan=False).encode()
    except ValueError as error:
        raise ProtocolError(f"cannot encode {message_type} message: {error}") from None


def decode(payload: bytes | None, *expected_types: str) -> dict[str, Any]:
    """Parses and checks a message; raises ProtocolError naming what is wrong."""
    if payload is None:
        raise ProtocolError("empty message")
    try:
        message = json.loads(payload)
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ProtocolError(f"message is not JSON: {error}") from None
    if not isinstance(message, dict):
        raise ProtocolError("message is not a JSON object")
    if message.get("v") != VERSION:
        raise ProtocolError(f"unsupported protocol version {message.get('v')!r} (this twin speaks {VERSION})")
    if expected_types and message.get("type") not in expected_types:
        raise ProtocolError(f"expected a {' or '.join(expected_types)} message, got {message.get('type')!r}")
    return message
