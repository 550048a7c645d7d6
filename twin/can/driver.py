"""The twin's motor-driver model: torque limit and command watchdog, in simulated time."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class MotorDriver:
    """One joint's torque-controlled motor driver.

    torque_limit: the driver clamps every command to [-limit, limit] N.m.
    watchdog_s: when no valid command arrived for longer than this, the
        driver applies zero torque, as real drivers do when their master
        goes quiet.
    """

    torque_limit: float
    watchdog_s: float
    command: float = 0.0
    last_command_s: float | None = None
    limited: bool = False

    def accept(self, torque: float, enabled: bool, now_s: float) -> None:
        """A valid command frame arrived at simulated time now_s."""
        requested = float(torque) if enabled else 0.0
        self.command = max(-self.torque_limit, min(self.torque_limit, requested))
        self.limited = abs(requested) > self.torque_limit
        self.last_command_s = now_s

    def tripped(self, now_s: float) -> bool:
        return self.last_command_s is None or now_s - self.last_command_s > self.watchdog_s + 1e-12

    def torque(self, now_s: float) -> float:
        """Torque the motor applies from now_s on."""
        return 0.0 if self.tripped(now_s) else self.command
