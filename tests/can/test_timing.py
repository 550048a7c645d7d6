"""Exact CAN frame lengths for bus-load figures."""

import pytest

from twin.can.timing import _crc15, _stuffed_length, bus_load, frame_bits


def test_crc15_has_the_can_check_value():
    bits = "".join(f"{b:08b}" for b in b"123456789")
    assert _crc15(bits) == 0x059E  # CRC-15/CAN check value


def test_stuffing_inserts_a_bit_after_five_equal_bits():
    assert _stuffed_length("01010") == 5
    assert _stuffed_length("00000") == 6
    assert _stuffed_length("0000011111") == 12  # the stuff bit after the zeros starts the run of ones
    assert _stuffed_length("0" * 10) == 12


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
