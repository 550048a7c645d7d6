"""The joint-level CAN protocol of a torque-controlled robot.

Down the bus: one TorqueCommand_<joint> frame per joint and control tick.
Up the bus: one JointState_<joint> frame per joint and tick from its encoder.
Every frame carries the tick modulo 256 (Counter), so a receiver knows which
tick a frame belongs to and can reject late ones, and so that lockstep stays
exact when frames cross process boundaries.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from twin.can.driver import MotorDriver
from twin.can.node import CanNode


def counter(tick: int) -> int:
    return tick % 256


def _range(node: CanNode, message: str, signal: str) -> tuple[float, float]:
    spec = node.db.get_message_by_name(message).get_signal_by_name(signal)
    return spec.minimum, spec.maximum


def _clamp(value: float, bounds: tuple[float, float]) -> float:
    return min(max(float(value), bounds[0]), bounds[1])


log = logging.getLogger(__name__)


class DriverSide:
    """The robot's end: motor drivers that take torque commands, encoders that report joint state."""

    def __init__(self, node: CanNode, joints: list[str], torque_limits: list[float], watchdog_s: float) -> None:
        self.node, self.joints = node, list(joints)
        self.drivers = [MotorDriver(limit, watchdog_s) for limit in torque_limits]
        self.safe_torque_off = False
        self._position = [_range(node, f"JointState_{j}", "Position") for j in self.joints]
        self._velocity = [_range(node, f"JointState_{j}", "Velocity") for j in self.joints]

    def receive_commands(self, tick: int, now_s: float, expected: int, safe_torque_off: bool, timeout: float) -> np.ndarray:
        """Applies the commands for `tick` and returns the torques to apply over the next step."""
        frames = self.node.collect(counter(tick), 0 if safe_torque_off else expected, timeout)
        self.safe_torque_off = safe_torque_off
        if safe_torque_off:
            return np.zeros(len(self.joints))
        for joint, driver in zip(self.joints, self.drivers):
            frame = frames.get(f"TorqueCommand_{joint}")
            if frame is not None:
                driver.accept(frame["Torque"], bool(frame["Enable"]), now_s)
        return np.array([d.torque(now_s) for d in self.drivers])

    def send_state(self, tick: int, now_s: float, positions, velocities) -> int:
        """Encoder frames for the state at `tick`; returns how many were sent."""
        for joint, driver, q, qd, q_range, qd_range in zip(self.joints, self.drivers, positions, velocities,
                                                            self._position, self._velocity):
            self.node.send(f"JointState_{joint}", {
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
    """The policy's end: reads joint state from the encoders, sends torque commands."""

    def __init__(self, node: CanNode, joints: list[str]) -> None:
        self.node, self.joints = node, list(joints)
        self._torque = [_range(node, f"TorqueCommand_{j}", "Torque") for j in self.joints]
        self.positions = np.zeros(len(self.joints))
        self.velocities = np.zeros(len(self.joints))
        self.missing_state_frames = 0
        self.non_finite_commands = 0

    def read_state(self, tick: int, expected: int, timeout: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions and velocities sampled at `tick`; a joint whose frame is missing keeps its last value."""
        frames = self.node.collect(counter(tick), expected, timeout)
        for i, joint in enumerate(self.joints):
            frame = frames.get(f"JointState_{joint}")
            if frame is None:
                self.missing_state_frames += 1
                continue
            self.positions[i], self.velocities[i] = frame["Position"], frame["Velocity"]
        return self.positions.copy(), self.velocities.copy()

    def send_torques(self, tick: int, torques) -> int:
        """Torque command frames for `tick`; returns how many were sent."""
        for joint, torque, bounds in zip(self.joints, torques, self._torque):
            if not math.isfinite(torque):
                # A policy's NaN must not reach a motor: command zero instead, and say so.
                self.non_finite_commands += 1
                if self.non_finite_commands <= 3:
                    log.warning("non-finite torque %r for %s at tick %d replaced by 0", torque, joint, tick)
                torque = 0.0
            self.node.send(f"TorqueCommand_{joint}", {"Torque": _clamp(torque, bounds), "Counter": counter(tick),
                                                      "Enable": 1}, checked=False)
        return len(self.joints)
