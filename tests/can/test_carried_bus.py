"""The bus of a participant in its own process, whose frames ride in its step messages."""

import can
import pytest

from twin.can import carried_bus
from twin.can.frames import pack


def _frame(value: int) -> can.Message:
    return can.Message(arbitration_id=0x101, data=bytes([value, 0, 0, 0]), is_extended_id=False)


def test_frames_delivered_are_received_and_frames_sent_are_taken_in_order():
    with can.Bus(interface="carried", channel="c-1") as bus:
        carried_bus.deliver("c-1", pack(_frame(1)) + pack(_frame(2)))
        assert [bytes(bus.recv(timeout=0.0).data)[0] for _ in range(2)] == [1, 2]
        assert bus.recv(timeout=0.0) is None
        bus.send(_frame(3))
        bus.send(_frame(4))
        assert carried_bus.take("c-1") == pack(_frame(3)) + pack(_frame(4))
        assert carried_bus.take("c-1") == b""  # taken once
        assert bus.recv(timeout=0.0) is None  # a bus does not hear itself


def test_other_channels_hear_nothing():
    with can.Bus(interface="carried", channel="c-a") as a, can.Bus(interface="carried", channel="c-b") as b:
        carried_bus.deliver("c-a", pack(_frame(5)))
        a.send(_frame(6))
        assert b.recv(timeout=0.0) is None and carried_bus.take("c-b") == b""
        assert a.recv(timeout=0.0) is not None


def test_a_run_of_bytes_that_is_not_whole_frames_is_refused():
    with can.Bus(interface="carried", channel="c-bad"), pytest.raises(ValueError, match="whole number"):
        carried_bus.deliver("c-bad", bytes(17))
