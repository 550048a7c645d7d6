"""Exact on-the-wire length of classical CAN frames, for bus-load figures.

A data frame is SOF, arbitration, control, data and CRC-15 (the part that is
bit-stuffed: after five equal bits the transmitter inserts one of the other
value), then CRC delimiter, ACK slot and delimiter, seven EOF bits and three
bits of intermission.

Every frame a twin sends is measured, so the CRC and the stuffing work a
byte at a time from tables built once, from the state after the frame's
header (the same for every frame of a message) (the bit-by-bit definitions they are
built from, and checked against in tests/can/test_timing.py, are
`crc15_bitwise` and `stuffed_length_bitwise`).
"""

from __future__ import annotations

from functools import lru_cache

_CRC15_POLY = 0x4599
_UNSTUFFED_TAIL = 1 + 2 + 7 + 3  # CRC delimiter, ACK slot + delimiter, EOF, intermission


def crc15_bitwise(bits: str) -> int:
    """CRC-15/CAN of a bit string ("0101..."), one bit at a time as the standard defines it."""
    crc = 0
    for bit in bits:
        if (bit == "1") != bool(crc & 0x4000):
            crc = ((crc << 1) & 0x7FFF) ^ _CRC15_POLY
        else:
            crc = (crc << 1) & 0x7FFF
    return crc


def stuffed_length_bitwise(bits: str) -> int:
    """Length of a bit string once stuffed, one bit at a time."""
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


def _crc_table() -> list[int]:
    # The register after eight zero input bits from (byte << 7): CRC-15 processed a byte at a time.
    table = []
    for byte in range(256):
        crc = byte << 7
        for _ in range(8):
            crc = ((crc << 1) & 0x7FFF) ^ _CRC15_POLY if crc & 0x4000 else (crc << 1) & 0x7FFF
        table.append(crc)
    return table


def _stuff_step(last: int, run: int, bit: int) -> tuple[int, int, int]:
    """(stuff bits inserted, last bit, run length) after one more bit."""
    if bit != last:
        return 0, bit, 1
    if run + 1 == 5:
        return 1, 1 - bit, 1
    return 0, last, run + 1


def _stuffing(state: int, bits: int, width: int) -> tuple[int, int]:
    """(stuff bits inserted, state after) for `width` more bits (most significant first) from `state`
    (last bit, run of 1-4, as index last * 4 + run - 1)."""
    stuffed, last, run = 0, state >> 2, (state & 3) + 1
    for shift in range(width - 1, -1, -1):
        inserted, last, run = _stuff_step(last, run, (bits >> shift) & 1)
        stuffed += inserted
    return stuffed, last * 4 + run - 1


# For each state and byte, at [state << 8 | byte]: the stuff bits inserted, times 8, plus the state after it.
_STUFF = [stuffed << 3 | after for state in range(8) for stuffed, after in
          (_stuffing(state, byte, 8) for byte in range(256))]
# Stuff bits inserted in the CRC's last 7 bits, at [state << 7 | bits].
_TAIL = [_stuffing(state, bits, 7)[0] for state in range(8) for bits in range(128)]
_CRC = _crc_table()


def _crc15(stream: int, length: int) -> int:
    crc, head = 0, length % 8
    for shift in range(length - 1, length - 1 - head, -1):  # the bits before the first whole byte
        crc = ((crc << 1) & 0x7FFF) ^ _CRC15_POLY if ((stream >> shift) & 1) != (crc >> 14) else (crc << 1) & 0x7FFF
    for shift in range(length - head - 8, -1, -8):
        crc = ((crc << 8) & 0x7FFF) ^ _CRC[((crc >> 7) ^ (stream >> shift)) & 0xFF]
    return crc


@lru_cache(maxsize=None)
def _header(arbitration_id: int, extended: bool, dlc: int) -> tuple[int, int, int, int]:
    """SOF, arbitration and control bits of a frame: (their number, the CRC register and the stuffing state
    after them, stuff bits inserted in them), so that per frame only the data and the CRC are worked out."""
    if extended:  # SOF, 11 id bits, SRR, IDE, 18 id bits, RTR, r1, r0
        head, length = (((arbitration_id >> 18) << 2 | 0b11) << 18 | (arbitration_id & 0x3FFFF)) << 3, 35
    else:  # SOF, 11 id bits, RTR, IDE, r0
        head, length = arbitration_id << 3, 15
    head, length = head << 4 | dlc, length + 4
    stuffed, state = _stuffing(0, head, length - 1)  # from the SOF bit: a run of one 0
    return length, _crc15(head, length), state, stuffed


def frame_bits(arbitration_id: int, data: bytes, extended: bool = False) -> int:
    """Bits a data frame occupies on the bus, stuff bits and intermission included."""
    length, crc, state, stuffed = _header(arbitration_id, extended, len(data))
    for byte in data:
        crc = ((crc << 8) & 0x7FFF) ^ _CRC[((crc >> 7) ^ byte) & 0xFF]
        step = _STUFF[state << 8 | byte]
        stuffed += step >> 3
        state = step & 7
    # The 15 CRC bits: the first 8, then the last 7.
    step = _STUFF[state << 8 | crc >> 7]
    stuffed += (step >> 3) + _TAIL[(step & 7) << 7 | (crc & 0x7F)]
    return length + 8 * len(data) + 15 + stuffed + _UNSTUFFED_TAIL


def bus_load(bits: int, seconds: float, bitrate: int = 1_000_000) -> float:
    """Fraction of the bus's capacity the bits used over `seconds`."""
    return bits / (bitrate * seconds) if seconds > 0 else 0.0
