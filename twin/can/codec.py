"""DBC messages encoded and decoded by codecs compiled once, frame for frame what cantools gives.

cantools stays the source of truth: the DBC is parsed by it, the scaling is its own conversion objects'
(`numeric_scaled_to_raw`, `raw_to_scaled`), and a message the fast path does not cover (big-endian or
floating-point signals, multiplexing) is left to cantools. What the codec saves is cantools' general
packing machinery (bitstruct formats, dictionaries rebuilt per frame), which was most of a tick's CAN
cost; tests/can/test_codec.py checks it against cantools on random values of every message.
"""

from __future__ import annotations

from functools import lru_cache

import cantools
from cantools.database.conversion import IdentityConversion, LinearConversion

_IDENTITY, _LINEAR, _OTHER = 0, 1, 2  # how a signal's conversion is done (inlined for the first two)


def _kind(conversion) -> tuple[int, object]:
    """The conversion's kind, and the conversion that does the work: a named-value conversion without its
    names (twin decodes with decode_choices=False) is the numeric one inside it."""
    conversion = getattr(conversion, "_conversion", conversion)
    if isinstance(conversion, IdentityConversion):
        return _IDENTITY, conversion
    if type(conversion) is LinearConversion:
        return _LINEAR, conversion
    return _OTHER, conversion


class MessageCodec:
    """One message of little-endian integer signals, packed as shifts of one integer. The identity and
    linear conversions are inlined: the same expressions as cantools', so the same floats."""

    def __init__(self, message: cantools.database.can.Message) -> None:
        self.message = message
        self.length = message.length
        self._signals = []
        for s in message.signals:
            raw_min, raw_max = (-(1 << (s.length - 1)), (1 << (s.length - 1)) - 1) if s.is_signed \
                else (0, (1 << s.length) - 1)
            kind, conversion = _kind(s.conversion)
            self._signals.append((s.name, s.start, s.length, (1 << s.length) - 1, s.is_signed, kind, conversion,
                                  conversion.scale, conversion.offset, raw_min, raw_max))

    @staticmethod
    def covers(message: cantools.database.can.Message) -> bool:
        return not message.is_multiplexed() and not message.is_container and all(
            s.byte_order == "little_endian" and not s.is_float and not s.is_multiplexer and s.multiplexer_ids is None
            for s in message.signals)

    def encode(self, signals: dict) -> bytes:
        """cantools' encode(signals, scaling=True, strict=False)."""
        packed = 0
        try:
            for name, start, _, mask, _, kind, conversion, scale, offset, raw_min, raw_max in self._signals:
                value = signals[name]
                if not isinstance(value, (int, float)):
                    raise TypeError(name)
                if kind == _LINEAR:
                    raw = round((value - offset) / scale)
                elif kind == _IDENTITY:
                    raw = round(value)
                else:
                    raw = conversion.numeric_scaled_to_raw(value)
                if not raw_min <= raw <= raw_max:
                    raise ValueError(name)
                packed |= (raw & mask) << start
        except (KeyError, TypeError, ValueError):  # whatever cantools does with it (an error, mostly)
            return self.message.encode(signals, scaling=True, strict=False)
        return packed.to_bytes(self.length, "little")

    def decode(self, data: bytes) -> dict:
        """cantools' decode(data, decode_choices=False, scaling=True), for data of the message's length."""
        packed = int.from_bytes(data, "little")
        decoded = {}
        for name, start, length, mask, signed, kind, conversion, scale, offset, _, _ in self._signals:
            raw = (packed >> start) & mask
            if signed and raw >> (length - 1):
                raw -= 1 << length
            if kind == _LINEAR:
                decoded[name] = raw * scale + offset
            elif kind == _IDENTITY:
                decoded[name] = raw
            else:
                decoded[name] = conversion.raw_to_scaled(raw, False)
        return decoded


@lru_cache(maxsize=None)
def codec(message: cantools.database.can.Message) -> MessageCodec | None:
    """The compiled codec of a message, or None where cantools must do it itself."""
    return MessageCodec(message) if MessageCodec.covers(message) else None
