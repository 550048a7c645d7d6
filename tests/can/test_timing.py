"""Exact CAN frame lengths for bus-load figures."""

import random

import pytest

from twin.can.timing import _crc15, bus_load, crc15_bitwise, frame_bits, stuffed_length_bitwise


def test_crc15_has_the_can_check_value():
    bits = "".join(f"{b:08b}" for b in b"123456789")
    assert crc15_bitwise(bits) == 0x059E  # CRC-15/CAN check value
    assert _crc15(int(bits, 2), len(bits)) == 0x059E


def test_stuffing_inserts_a_bit_after_five_equal_bits():
    assert stuffed_length_bitwise("01010") == 5
    assert stuffed_length_bitwise("00000") == 6
    assert stuffed_length_bitwise("0000011111") == 12  # the stuff bit after the zeros starts the run of ones
    assert stuffed_length_bitwise("0" * 10) == 12


def _frame_bits_bitwise(arbitration_id: int, data: bytes, extended: bool) -> int:
    """frame_bits as the standard spells it out, bit by bit."""
    if extended:
        head = f"0{arbitration_id >> 18:011b}11{arbitration_id & 0x3FFFF:018b}000"
    else:
        head = f"0{arbitration_id:011b}000"
    body = head + f"{len(data):04b}" + "".join(f"{byte:08b}" for byte in data)
    return stuffed_length_bitwise(body + f"{crc15_bitwise(body):015b}") + 13


def test_the_table_driven_lengths_agree_with_the_bitwise_definitions():
    rng = random.Random(3)
    for _ in range(3000):
        length = rng.randrange(1, 120)
        bits = "0" + "".join(rng.choice("01") if rng.random() < 0.5 else rng.choice(["00000", "11111"])
                             for _ in range(length))[:length]
        assert _crc15(int(bits, 2), len(bits)) == crc15_bitwise(bits), bits
    for _ in range(3000):
        extended = rng.random() < 0.3
        arbitration_id = rng.randrange(1 << (29 if extended else 11))
        data = bytes(rng.choice([0x00, 0xFF, rng.randrange(256)]) for _ in range(rng.randrange(9)))
        assert frame_bits(arbitration_id, data, extended) == _frame_bits_bitwise(arbitration_id, data, extended)


@pytest.mark.parametrize("length", range(9))
def test_frame_lengths_lie_between_the_unstuffed_and_worst_case(length):
    base = 47 + 8 * length  # standard data frame with 3 bits of intermission
    worst = base + (34 + 8 * length - 1) // 4
    for data in (bytes(length), bytes([0xFF] * length), bytes(range(length)), bytes([0x55] * length)):
        assert base <= frame_bits(0x101, data) <= worst


def test_extended_frames_are_longer():
    assert frame_bits(0x101, bytes(8), extended=True) > frame_bits(0x101, bytes(8))


def test_bus_load_is_bits_over_capacity():
    assert bus_load(500_000, 2.0) == pytest.approx(0.25)
    assert bus_load(1000, 0.0) == 0.0
