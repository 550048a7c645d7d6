"""Plain CDR (OMG XCDR version 1), little endian, as ROS 2 puts it on the wire: what rmw_zenoh_cpp publishes.

A payload starts with the 4-byte encapsulation header 00 01 00 00 (CDR_LE, no options). After it every
primitive is aligned to its own size (at most 8), counted from the first byte after the header; a string is
a uint32 length that counts its terminating NUL, the bytes, the NUL; a sequence is a uint32 element count
and the elements. No padding follows the last field (rmw_zenoh's Fast-CDR buffer ends at the last byte
written, and so do the payloads rosbags writes; tests/ros2/test_conventions.py compares the two byte for
byte).

Hand-written for the few standard types the bridge speaks (twin.ros2.messages) rather than a dependency: the
rules above are all of it, and struct does them exactly.
"""

from __future__ import annotations

import struct

from twin.errors import TwinError

HEADER = b"\x00\x01\x00\x00"  # CDR_LE (ROS 2's only encapsulation), options 0
MAX_SEQUENCE = 1 << 20  # elements or bytes a received sequence may claim: more is a malformed message


class CdrError(TwinError):
    """A payload that is not the CDR of the type it was read as."""


class Writer:
    def __init__(self) -> None:
        self._buffer = bytearray(HEADER)

    def _align(self, size: int) -> None:
        self._buffer.extend(b"\x00" * (-(len(self._buffer) - len(HEADER)) % size))

    def _pack(self, code: str, size: int, value) -> "Writer":
        self._align(size)
        self._buffer.extend(struct.pack("<" + code, value))
        return self

    def uint8(self, value: int) -> "Writer":
        return self._pack("B", 1, value)

    def boolean(self, value: bool) -> "Writer":
        return self._pack("B", 1, 1 if value else 0)

    def int32(self, value: int) -> "Writer":
        return self._pack("i", 4, value)

    def uint32(self, value: int) -> "Writer":
        return self._pack("I", 4, value)

    def float32(self, value: float) -> "Writer":
        return self._pack("f", 4, value)

    def float64(self, value: float) -> "Writer":
        return self._pack("d", 8, value)

    def string(self, value: str) -> "Writer":
        data = value.encode()
        self.uint32(len(data) + 1)
        self._buffer.extend(data + b"\x00")
        return self

    def float64s(self, values, count: int | None = None) -> "Writer":
        """A sequence of float64 (with its count), or with `count`, an array of exactly that many (without)."""
        values = [float(v) for v in values]
        if count is None:
            self.uint32(len(values))
        elif len(values) != count:
            raise ValueError(f"an array of {count} float64 needs {count} values, got {len(values)}")
        if values:
            self._align(8)
            self._buffer.extend(struct.pack(f"<{len(values)}d", *values))
        return self

    def float32s(self, values) -> "Writer":
        values = [float(v) for v in values]
        self.uint32(len(values))
        if values:
            self._buffer.extend(struct.pack(f"<{len(values)}f", *values))  # aligned: it follows a uint32
        return self

    def strings(self, values) -> "Writer":
        self.uint32(len(values))
        for value in values:
            self.string(value)
        return self

    def bytes(self) -> bytes:
        return bytes(self._buffer)


class Reader:
    """Reads a payload field by field; any field that does not fit raises CdrError naming it."""

    def __init__(self, payload: bytes) -> None:
        payload = bytes(payload)
        if len(payload) < 4:
            raise CdrError(f"a CDR payload has a 4-byte encapsulation header, got {len(payload)} bytes")
        if payload[:2] != HEADER[:2]:
            kind = payload[:2].hex()
            raise CdrError(f"encapsulation {kind} is not CDR little endian (0001), the only one ROS 2 sends")
        self._data, self._at = payload, len(HEADER)

    def _take(self, size: int, align: int, what: str) -> bytes:
        self._at += -(self._at - len(HEADER)) % align
        if self._at + size > len(self._data):
            raise CdrError(f"the payload ends inside {what} (byte {self._at}, {len(self._data)} bytes)")
        chunk = self._data[self._at:self._at + size]
        self._at += size
        return chunk

    def _unpack(self, code: str, size: int, what: str):
        return struct.unpack("<" + code, self._take(size, size, what))[0]

    def uint8(self, what: str = "a uint8") -> int:
        return self._unpack("B", 1, what)

    def boolean(self, what: str = "a bool") -> bool:
        value = self._unpack("B", 1, what)
        if value > 1:
            raise CdrError(f"{what} is {value}, a bool is 0 or 1")
        return bool(value)

    def int32(self, what: str = "an int32") -> int:
        return self._unpack("i", 4, what)

    def uint32(self, what: str = "a uint32") -> int:
        return self._unpack("I", 4, what)

    def float32(self, what: str = "a float32") -> float:
        return self._unpack("f", 4, what)

    def float64(self, what: str = "a float64") -> float:
        return self._unpack("d", 8, what)

    def _count(self, what: str) -> int:
        count = self.uint32(f"the length of {what}")
        if count > MAX_SEQUENCE:
            raise CdrError(f"{what} claims {count} elements, more than the {MAX_SEQUENCE} accepted")
        return count

    def string(self, what: str = "a string") -> str:
        size = self._count(what)
        if size == 0:
            raise CdrError(f"{what} has length 0: a CDR string counts its terminating NUL")
        data = self._take(size, 1, what)
        if data[-1] != 0:
            raise CdrError(f"{what} does not end in NUL")
        try:
            return data[:-1].decode()
        except UnicodeDecodeError:
            raise CdrError(f"{what} is not UTF-8") from None

    def float64s(self, what: str = "a float64 sequence", count: int | None = None) -> list[float]:
        count = self._count(what) if count is None else count
        if count == 0:
            return []
        return list(struct.unpack(f"<{count}d", self._take(8 * count, 8, what)))

    def float32s(self, what: str = "a float32 sequence") -> list[float]:
        count = self._count(what)
        return list(struct.unpack(f"<{count}f", self._take(4 * count, 4, what))) if count else []

    def strings(self, what: str = "a string sequence") -> list[str]:
        return [self.string(f"{what}[{i}]") for i in range(self._count(what))]

    def end(self, what: str) -> None:
        """Everything was read: bytes left over beyond alignment padding mean it was another type."""
        left = len(self._data) - self._at
        if left > 7:
            raise CdrError(f"{left} bytes left over after {what}: not this type's CDR")
