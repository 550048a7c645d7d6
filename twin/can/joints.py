"""The joint-level CAN protocol of a robot's motor drivers.

Down the bus: one <command>_<joint> frame per joint and control tick, carrying
a setpoint (a torque for the arm, a wheel speed for a mobile base). Up the
bus: one <state>_<joint> frame per joint and tick from its encoder. Every
frame carries the tick modulo 256 (Counter), so a receiver knows which tick a
frame belongs to and can reject late ones, and so that lockstep stays exact
when frames cross process boundaries.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from twin.can.driver import MotorDriver
from twin.can.node import CanNode

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class JointMessages:
    """Names of one kind of joint's messages in the DBC."""

    command: str  # message prefix of the commands, e.g. "TorqueCommand"
    setpoint: str  # the commanded signal, e.g. "Torque"
    state: str  # message prefix of the encoder reports, e.g. "JointState"

    def command_of(self, joint: str) -> str:
        return f"{self.command}_{joint}"

    def state_of(self, joint: str) -> str:
        return f"{self.state}_{joint}"


TORQUE = JointMessages("TorqueCommand", "Torque", "JointState")
WHEEL_SPEED = JointMessages("WheelCommand", "Velocity", "WheelState")


def counter(tick: int) -> int:
    return tick % 256


def _range(node: CanNode, message: str, signal: str) -> tuple[float, float]:
    spec = node.db.get_message_by_name(message).get_signal_by_name(signal)
    return spec.minimum, spec.maximum


def _clamp(value: float, bounds: tuple[float, float]) -> float:
    return min(max(float(value), bounds[0]), bounds[1])


class DriverSide:
    """The robot's end: motor drivers that take commands, encoders that report joint state.

    limits: each driver clamps its setpoint to [-limit, limit].
    """

    def __init__(self, node: CanNode, joints: list[str], limits: list[float], watchdog_s: float,
                 messages: JointMessages = TORQUE) -> None:
        self.node, self.joints, self.messages = node, list(joints), messages
        self.drivers = [MotorDriver(limit, watchdog_s) for limit in limits]
        self.safe_torque_off = False
        self._position = [_range(node, messages.state_of(j), "Position") for j in self.joints]
        self._velocity = [_range(node, messages.state_of(j), "Velocity") for j in self.joints]
        self._state_names = [messages.state_of(j) for j in self.joints]
        self._command_names = [messages.command_of(j) for j in self.joints]
        # Counted for the run's summary: a driver's watchdog going off (from running to zero torque), a
        # command beyond its driver's limit (clamped), a command frame expected but not there in time.
        self.watchdog_trips = self.clamped_commands = self.missing_command_frames = 0
        self._tripped = [False] * len(self.drivers)

    def receive_commands(self, tick: int, now_s: float, expected: int, safe_torque_off: bool,
                         timeout: float) -> np.ndarray:
        """Applies the commands for `tick` and returns the setpoints to apply over the next step."""
        frames = self.node.collect(counter(tick), 0 if safe_torque_off else expected, timeout)
        self.safe_torque_off = safe_torque_off
        if safe_torque_off:
            return np.zeros(len(self.joints))
        for name, driver in zip(self._command_names, self.drivers):
            frame = frames.get(name)
            if frame is not None:
                driver.accept(frame[self.messages.setpoint], bool(frame["Enable"]), now_s)
                self.clamped_commands += driver.limited
        self.missing_command_frames += max(0, min(expected, len(self.joints)) - len(frames))
        for i, driver in enumerate(self.drivers):
            tripped = driver.last_command_s is not None and driver.tripped(now_s)
            self.watchdog_trips += tripped and not self._tripped[i]
            self._tripped[i] = tripped
        return np.array([d.torque(now_s) for d in self.drivers])

    def report(self) -> dict[str, int]:
        return {"watchdog_trips": self.watchdog_trips, "clamped_commands": self.clamped_commands,
                "missing_command_frames": self.missing_command_frames}

    def send_state(self, tick: int, now_s: float, positions, velocities) -> int:
        """Encoder frames for the state at `tick`; returns how many were sent."""
        positions, velocities = np.asarray(positions, float).tolist(), np.asarray(velocities, float).tolist()
        for name, driver, q, qd, q_range, qd_range in zip(self._state_names, self.drivers, positions, velocities,
                                                           self._position, self._velocity):
            self.node.send(name, {
                "Position": _clamp(q, q_range),
                "Velocity": _clamp(qd, qd_range),
                "Counter": counter(tick),
                "WatchdogTripped": int(driver.tripped(now_s)),
                "TorqueLimited": int(driver.limited),
                "SafeTorqueOff": int(self.safe_torque_off),
                "VelocitySaturated": int(abs(qd) > qd_range[1]),
            }, checked=False)
        return len(self.joints)


class ControllerSide:
    """The policy's end: reads joint state from the encoders, sends commands."""

    def __init__(self, node: CanNode, joints: list[str], messages: JointMessages = TORQUE) -> None:
        self.node, self.joints, self.messages = node, list(joints), messages
        self._setpoint = [_range(node, messages.command_of(j), messages.setpoint) for j in self.joints]
        self._state_names = [messages.state_of(j) for j in self.joints]
        self._command_names = [messages.command_of(j) for j in self.joints]
        self.positions = np.zeros(len(self.joints))
        self.velocities = np.zeros(len(self.joints))
        self.missing_state_frames = 0
        self.non_finite_commands = 0
        self.clamped_setpoints = 0  # setpoints beyond what their CAN signal can carry

    def read_state(self, tick: int, expected: int, timeout: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions and velocities sampled at `tick`; a joint whose frame is missing keeps its last value."""
        frames = self.node.collect(counter(tick), expected, timeout)
        for i, name in enumerate(self._state_names):
            frame = frames.get(name)
            if frame is None:
                self.missing_state_frames += 1
                continue
            self.positions[i], self.velocities[i] = frame["Position"], frame["Velocity"]
        return self.positions.copy(), self.velocities.copy()

    def send_commands(self, tick: int, setpoints) -> int:
        """Command frames for `tick`; returns how many were sent."""
        setpoints = np.asarray(setpoints, float).tolist()
        for joint, name, value, bounds in zip(self.joints, self._command_names, setpoints, self._setpoint):
            if not math.isfinite(value):
                # A policy's NaN must not reach a motor: command zero instead, and say so.
                self.non_finite_commands += 1
                if self.non_finite_commands <= 3:
                    log.warning("non-finite command %r for %s at tick %d replaced by 0", value, joint, tick)
                value = 0.0
            self.clamped_setpoints += not bounds[0] <= value <= bounds[1]
            self.node.send(name, {self.messages.setpoint: _clamp(value, bounds),
                                                             "Counter": counter(tick), "Enable": 1}, checked=False)
        return len(self.joints)
