"""Exact on-the-wire length of classical CAN frames, for bus-load figures.

A data frame is SOF, arbitration, control, data and CRC-15 (the part that is
bit-stuffed: after five equal bits the transmitter inserts one of the other
value), then CRC delimiter, ACK slot and delimiter, seven EOF bits and three
bits of intermission.
"""

from __future__ import annotations

from functools import lru_cache

_CRC15_POLY = 0x4599
_UNSTUFFED_TAIL = 1 + 2 + 7 + 3  # CRC delimiter, ACK slot + delimiter, EOF, intermission


def _crc15(bits: str) -> int:
    crc = 0
    for bit in bits:
        if (bit == "1") != bool(crc & 0x4000):
            crc = ((crc << 1) & 0x7FFF) ^ _CRC15_POLY
        else:
            crc = (crc << 1) & 0x7FFF
    return crc


def _stuffed_length(bits: str) -> int:
    length, run, last = 0, 0, ""
    for bit in bits:
        length += 1
        if bit == last:
            run += 1
            if run == 5:
                length += 1  # the stuff bit, of the opposite value, starts a new run
                last, run = ("0" if bit == "1" else "1"), 1
        else:
            last, run = bit, 1
    return length


@lru_cache(maxsize=8192)
def frame_bits(arbitration_id: int, data: bytes, extended: bool = False) -> int:
    """Bits a data frame occupies on the bus, stuff bits and intermission included."""
    if extended:
        head = f"0{arbitration_id >> 18:011b}11{arbitration_id & 0x3FFFF:018b}000"
    else:
        head = f"0{arbitration_id:011b}000"
    body = head + f"{len(data):04b}" + "".join(f"{byte:08b}" for byte in data)
    return _stuffed_length(body + f"{_crc15(body):015b}") + _UNSTUFFED_TAIL


def bus_load(bits: int, seconds: float, bitrate: int = 1_000_000) -> float:
    """Fraction of the bus's capacity the bits used over `seconds`."""
    return bits / (bitrate * seconds) if seconds > 0 else 0.0
