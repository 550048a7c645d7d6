"""CAN nodes on a virtual bus: round trips through the DBC, and frames that must never be applied."""

import itertools

import can
import pytest

from twin.can import database
from twin.can.joints import ControllerSide, DriverSide
from twin.can.node import CanNode
from twin.robots.arm import CAN_JOINTS, TORQUE_LIMITS

_channels = itertools.count()


@pytest.fixture(params=["local", "virtual"])
def sides(request):
    channel, interface = f"test-node-{next(_channels)}", request.param
    db = database.load()
    controller = ControllerSide(CanNode(can.Bus(interface=interface, channel=channel), db,
                                        {f"JointState_{j}" for j in CAN_JOINTS}), CAN_JOINTS)
    drivers = DriverSide(CanNode(can.Bus(interface=interface, channel=channel), db,
                                 {f"TorqueCommand_{j}" for j in CAN_JOINTS}), CAN_JOINTS, TORQUE_LIMITS, watchdog_s=0.1)
    injector = can.Bus(interface=interface, channel=channel)
    yield controller, drivers, injector
    for bus in (controller.node.bus, drivers.node.bus, injector):
        bus.shutdown()


def test_database_describes_every_joint():
    db = database.load()
    for joint in CAN_JOINTS:
        command = db.get_message_by_name(f"TorqueCommand_{joint}")
        state = db.get_message_by_name(f"JointState_{joint}")
        assert command.get_signal_by_name("Torque").unit == "N.m"
        assert state.get_signal_by_name("Position").unit == "rad"
        assert command.senders == ["Controller"] and state.senders == [joint]


def test_torque_commands_round_trip_at_the_signal_resolution(sides):
    controller, drivers, _ = sides
    assert controller.send_commands(7, [1.2346, -2.0, 0.0004, 3.0]) == 4
    torque = drivers.receive_commands(7, now_s=0.14, expected=4, safe_torque_off=False, timeout=1.0)
    assert list(torque) == pytest.approx([1.235, -2.0, 0.0, 3.0], abs=1e-12)
    assert drivers.node.frames_accepted == 4 and drivers.node.frames_rejected == 0


def test_joint_state_round_trips(sides):
    controller, drivers, _ = sides
    drivers.send_state(3, 0.06, [0.1, -0.2, 1.5, -3.0], [0.5, -1.0, 70.0, 0.0])
    q, qd = controller.read_state(3, expected=4, timeout=1.0)
    assert list(q) == pytest.approx([0.1, -0.2, 1.5, -3.0], abs=1e-5)
    assert list(qd) == pytest.approx([0.5, -1.0, 65.0, 0.0], abs=2e-3)  # velocity saturates at the signal range


def test_drivers_clamp_to_their_torque_limits(sides):
    controller, drivers, _ = sides
    controller.send_commands(0, [25.0, -25.0, 25.0, -25.0])
    torque = drivers.receive_commands(0, 0.0, 4, False, 1.0)
    assert list(torque) == [12.0, -12.0, 8.0, -8.0]
    assert all(d.limited for d in drivers.drivers)


def test_safe_torque_off_applies_zero_torque(sides):
    controller, drivers, _ = sides
    controller.send_commands(0, [5.0, 5.0, 5.0, 5.0])
    assert list(drivers.receive_commands(0, 0.0, 4, True, 1.0)) == [0.0] * 4


@pytest.mark.parametrize("frame, reason", [
    (can.Message(arbitration_id=0x7F0, data=bytes(4), is_extended_id=False), "unknown id"),
    (can.Message(arbitration_id=0x101, data=bytes(4), is_extended_id=True), "unknown id"),
    (can.Message(arbitration_id=0x101, data=bytes(3), is_extended_id=False), "wrong length"),
    # 32.0 N.m: representable in the signal's 16 bits, outside its [-30, 30] range
    (can.Message(arbitration_id=0x101, data=(32000).to_bytes(2, "little", signed=True) + bytes([0, 1]),
                 is_extended_id=False), "out of range"),
    (can.Message(arbitration_id=0x101, data=(1000).to_bytes(2, "little", signed=True) + bytes([200, 1]),
                 is_extended_id=False), "stale"),  # counter 200 at tick 0: 56 ticks old
    (can.Message(arbitration_id=0x101, is_error_frame=True), "error frame"),
])
def test_invalid_frames_are_counted_and_never_applied(sides, frame, reason):
    _, drivers, injector = sides
    injector.send(frame)
    torque = drivers.receive_commands(0, 0.0, expected=0, safe_torque_off=False, timeout=0.0)
    assert list(torque) == [0.0] * 4  # nothing applied: no driver has had a command
    assert drivers.node.rejected == {reason: 1}
    assert drivers.drivers[0].last_command_s is None


def test_other_nodes_traffic_is_ignored_not_rejected(sides):
    controller, drivers, _ = sides
    drivers.send_state(0, 0.0, [0.0] * 4, [0.0] * 4)  # the controller consumes these...
    controller.send_commands(0, [1.0] * 4)
    controller.node.collect(0, 4, 1.0)
    drivers.node.collect(0, 4, 1.0)  # ...and the drivers see only the commands, never their own frames
    assert controller.node.frames_rejected == drivers.node.frames_rejected == 0


def test_a_frame_that_comes_before_its_tick_is_held_for_it(sides):
    controller, drivers, _ = sides
    controller.send_commands(3, [1.0] * 4)
    assert list(drivers.receive_commands(2, 0.0, 4, False, 0.01)) == [0.0] * 4  # tick 2's are missing...
    assert list(drivers.receive_commands(3, 0.0, 4, False, 0.0)) == [1.0] * 4  # ...tick 3's were kept for it
    assert drivers.node.frames_rejected == 0 and drivers.node.frames_accepted == 4


def test_held_frames_whose_tick_passed_are_rejected_as_stale(sides):
    controller, drivers, _ = sides
    controller.send_commands(3, [1.0] * 4)
    drivers.receive_commands(2, 0.0, 4, False, 0.01)
    assert list(drivers.receive_commands(4, 0.0, 4, False, 0.0)) == [0.0] * 4  # tick 3 never collected
    assert drivers.node.rejected == {"stale": 4}


def test_a_node_that_fell_behind_catches_up_at_once(sides):
    """The livelock a stalled policy host met: waiting for a tick whose frames were lost, it received (and
    threw away) the next ticks' frames, so it missed those too, and so on, for ever."""
    controller, drivers, _ = sides
    drivers.send_state(11, 0.0, [0.5] * 4, [0.0] * 4)
    drivers.send_state(12, 0.0, [0.6] * 4, [0.0] * 4)  # tick 10's were lost; 11's and 12's came during the wait
    controller.read_state(10, expected=4, timeout=0.01)
    q, _ = controller.read_state(12, expected=4, timeout=0.0)  # the master moved on to 12 meanwhile
    assert list(q) == pytest.approx([0.6] * 4, abs=1e-4) and controller.missing_state_frames == 4


def test_missing_state_frames_are_counted(sides):
    controller, _, _ = sides
    controller.read_state(5, expected=4, timeout=0.05)
    assert controller.missing_state_frames == 4


def test_a_non_finite_command_is_replaced_by_zero(sides):
    controller, drivers, _ = sides
    controller.send_commands(0, [float("nan"), 1.0, float("inf"), -1.0])
    torque = drivers.receive_commands(0, 0.0, 4, False, 1.0)
    assert list(torque) == [0.0, 1.0, 0.0, -1.0]
    assert controller.non_finite_commands == 2


def test_watchdog_trips_clamped_and_missing_commands_are_counted(sides):
    controller, drivers, _ = sides
    controller.send_commands(0, [20.0, 0.0, 0.0, 0.0])  # beyond Shoulder1's 12 N.m: the driver clamps it
    drivers.receive_commands(0, 0.0, 4, False, 1.0)
    assert drivers.report() == {"watchdog_trips": 0, "clamped_commands": 1, "missing_command_frames": 0}
    drivers.receive_commands(1, 0.05, 4, False, 0.05)  # nothing sent: four frames missing, within the watchdog
    assert drivers.report()["missing_command_frames"] == 4 and drivers.report()["watchdog_trips"] == 0
    for tick in (2, 3):  # still nothing, past the 0.1 s watchdog: each driver trips once, not once a tick
        drivers.receive_commands(tick, 0.1 * tick, 4, False, 0.01)
    assert drivers.report() == {"watchdog_trips": 4, "clamped_commands": 1, "missing_command_frames": 12}
    controller.send_commands(4, [1e9, 0.0, 0.0, 0.0])  # beyond what the CAN signal carries
    assert controller.clamped_setpoints == 1
