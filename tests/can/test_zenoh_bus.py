"""The python-can interface "zenoh": CAN frames between processes' sessions, SocketCAN layout."""

import can
import pytest

from twin.can.frames import FRAME, pack, unpack
from twin.transport.session import endpoint, open_session


def test_frames_keep_their_fields():
    frames = [
        can.Message(arbitration_id=0x101, data=bytes([1, 2, 3, 4]), is_extended_id=False),
        can.Message(arbitration_id=0x1ABCDE, data=bytes(8), is_extended_id=True),
        can.Message(arbitration_id=0x7FF, data=b"", is_extended_id=False),
    ]
    for frame in frames:
        payload = pack(frame)
        assert len(payload) == FRAME.size == 16
        back = unpack(payload)
        assert (back.arbitration_id, bytes(back.data), back.is_extended_id) == \
               (frame.arbitration_id, bytes(frame.data), frame.is_extended_id)


def test_buses_on_a_channel_see_each_others_frames_but_not_their_own(port):
    server = open_session(listen=[endpoint(port)])
    try:
        channel = "twin/test/can/arm"
        a = can.Bus(interface="zenoh", channel=channel, session=server)
        b = can.Bus(interface="zenoh", channel=channel, connect=[endpoint(port)])
        try:
            import time
            time.sleep(0.5)  # let the subscriptions propagate
            a.send(can.Message(arbitration_id=0x181, data=bytes(range(8)), is_extended_id=False))
            received = b.recv(timeout=5.0)
            assert received is not None and received.arbitration_id == 0x181 and bytes(received.data) == bytes(range(8))
            assert a.recv(timeout=0.2) is None
            b.send(can.Message(arbitration_id=0x101, data=bytes(4), is_extended_id=False))
            assert a.recv(timeout=5.0).arbitration_id == 0x101
        finally:
            b.shutdown()
            a.shutdown()
    finally:
        server.close()


def test_user_python_can_configuration_is_taken_only_when_asked_for(monkeypatch, tmp_path):
    from twin.can.bus import bus_spec, open_bus

    monkeypatch.setenv("CAN_INTERFACE", "socketcan")
    monkeypatch.setenv("CAN_CHANNEL", "vcan0")
    monkeypatch.setenv("CAN_BITRATE", "250000")
    monkeypatch.setenv("HOME", str(tmp_path))
    # A ~/.canrc that would make a bus echo every frame back to its sender.
    (tmp_path / ".canrc").write_text("[default]\ninterface = virtual\nreceive_own_messages = True\n")
    own = {"interface": "local", "channel": "twin/7/can/arm", "ignore_config": True}
    assert bus_spec("7", "arm") == own
    bus = open_bus(own)
    try:
        assert bus.receive_own_messages is False  # neither the file nor the variables reach twin's own bus
    finally:
        bus.shutdown()
    spec = bus_spec("7", "arm", user_config=True)
    assert spec["interface"] == "socketcan" and spec["channel"] == "vcan0"


def test_unknown_user_interface_is_a_clear_error(monkeypatch):
    from twin.can.bus import bus_spec
    from twin.errors import TwinError

    monkeypatch.setenv("CAN_INTERFACE", "nonsense")
    assert bus_spec("7", "arm")["interface"] == "local"  # not asked for: ignored
    with pytest.raises(TwinError, match="python-can configuration"):
        bus_spec("7", "arm", user_config=True)
