"""The CAN database (DBC) and the checks a receiving node applies to every frame."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import cantools

import robots
from twin.can.codec import codec
from twin.errors import TwinError

ARM_DBC = robots.path("arm.dbc")


@lru_cache(maxsize=None)
def load(path: str | Path = ARM_DBC) -> cantools.database.can.Database:
    """Parsed DBC file (cached: a database is read-only once loaded)."""
    try:
        return cantools.database.load_file(str(path), strict=True)
    except FileNotFoundError:
        raise TwinError(f"CAN database not found: {path}") from None
    except Exception as error:
        raise TwinError(f"CAN database {path} is invalid: {error}") from None


@dataclass(frozen=True)
class Decoded:
    """A frame that passed every check."""

    message: str
    signals: dict[str, float | int]


class Rejected(Exception):
    """A frame that must not be applied; `reason` says why in a few words."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


def decode(db: cantools.database.can.Database, arbitration_id: int, data: bytes, extended: bool = False) -> Decoded:
    """Decodes a frame, raising Rejected for an unknown id, a wrong length or an out-of-range value."""
    try:
        message = db.get_message_by_frame_id(arbitration_id)
    except KeyError:
        raise Rejected("unknown id", f"0x{arbitration_id:X}") from None
    if message.is_extended_frame != extended:
        raise Rejected("unknown id", f"0x{arbitration_id:X} with the wrong id format")
    if len(data) != message.length:
        raise Rejected("wrong length", f"{message.name} has {len(data)} bytes, expected {message.length}")
    fast = codec(message)
    signals = fast.decode(data) if fast else message.decode(bytes(data), decode_choices=False, scaling=True)
    for name, minimum, maximum in _ranges(message):
        value = signals[name]
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            raise Rejected("out of range", f"{message.name}.{name} = {value:g} outside [{minimum:g}, {maximum:g}]")
    return Decoded(message.name, signals)


@lru_cache(maxsize=None)
def _ranges(message: cantools.database.can.Message) -> tuple[tuple[str, float | None, float | None], ...]:
    return tuple((s.name, s.minimum, s.maximum) for s in message.signals if (s.minimum, s.maximum) != (None, None))
