"""The in-process bus: frames reach the other nodes on the channel, uncopied, and nobody else."""

import can


def _frame(value: int) -> can.Message:
    return can.Message(arbitration_id=0x101, data=bytes([value]), is_extended_id=False)


def test_frames_reach_the_other_buses_on_the_channel_only():
    with (can.Bus(interface="local", channel="t-a") as sender, can.Bus(interface="local", channel="t-a") as peer,
          can.Bus(interface="local", channel="t-b") as elsewhere):
        frame = _frame(1)
        sender.send(frame)
        assert peer.recv(timeout=0.0) is frame  # handed over as it is, not copied
        assert sender.recv(timeout=0.0) is None and elsewhere.recv(timeout=0.0) is None


def test_own_frames_only_when_asked_for():
    with can.Bus(interface="local", channel="t-own", receive_own_messages=True) as bus:
        bus.send(_frame(2))
        assert bus.recv(timeout=0.0).data == bytearray([2])


def test_a_bus_shut_down_hears_nothing_more_and_frees_its_channel():
    from twin.can import local_bus

    sender = can.Bus(interface="local", channel="t-shut")
    with can.Bus(interface="local", channel="t-shut") as peer:
        sender.shutdown()
        peer.send(_frame(3))
        assert peer.recv(timeout=0.01) is None
    assert "t-shut" not in local_bus._channels


def test_filters_apply_as_on_any_python_can_bus():
    with can.Bus(interface="local", channel="t-filter") as sender, can.Bus(interface="local", channel="t-filter",
                                                                         can_filters=[{"can_id": 0x200,
                                                                                       "can_mask": 0x7FF}]) as peer:
        sender.send(_frame(4))  # id 0x101: filtered out
        sender.send(can.Message(arbitration_id=0x200, data=b"\x05", is_extended_id=False))
        assert peer.recv(timeout=0.01).arbitration_id == 0x200 and peer.recv(timeout=0.0) is None
