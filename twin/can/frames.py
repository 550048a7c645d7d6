"""CAN frames as bytes, wherever they leave a python-can bus: the 16 bytes of Linux SocketCAN's struct
can_frame, little-endian: u32 can_id (bit 31 extended id, bit 30 remote, bit 29 error), u8 length, 3 bytes
padding, 8 data bytes. Readable from any language with its standard library (Python:
struct.unpack("<IB3x8s", frame))."""

from __future__ import annotations

import struct

import can

FRAME = struct.Struct("<IB3x8s")
EFF_FLAG, RTR_FLAG, ERR_FLAG = 0x80000000, 0x40000000, 0x20000000


def pack(message: can.Message) -> bytes:
    can_id = message.arbitration_id
    if message.is_extended_id:
        can_id |= EFF_FLAG
    if message.is_remote_frame:
        can_id |= RTR_FLAG
    if message.is_error_frame:
        can_id |= ERR_FLAG
    data = bytes(message.data)
    return FRAME.pack(can_id, message.dlc if message.is_remote_frame else len(data), data.ljust(8, b"\0"))


def unpack(payload: bytes) -> can.Message:
    can_id, length, data = FRAME.unpack(payload)
    extended, remote = bool(can_id & EFF_FLAG), bool(can_id & RTR_FLAG)
    length = min(length, 8)
    return can.Message(arbitration_id=can_id & (0x1FFFFFFF if extended else 0x7FF), is_extended_id=extended,
                       is_remote_frame=remote, is_error_frame=bool(can_id & ERR_FLAG),
                       dlc=length, data=b"" if remote else data[:length], check=False)


def unpack_all(payload: bytes) -> list[can.Message]:
    """The frames of a run of packed frames; a run whose length is not a whole number of frames is refused."""
    if len(payload) % FRAME.size:
        raise ValueError(f"{len(payload)} bytes are not a whole number of {FRAME.size}-byte CAN frames")
    return [unpack(payload[i:i + FRAME.size]) for i in range(0, len(payload), FRAME.size)]
