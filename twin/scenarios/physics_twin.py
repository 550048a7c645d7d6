"""What every scenario's physics participant has: a PyBullet world, the robot's motor drivers on the CAN bus,
and what a viewer needs to draw it."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import numpy as np

from twin.can import database
from twin.can.bus import open_bus
from twin.can.joints import DriverSide, JointMessages
from twin.can.node import CanNode
from twin.clock import Clock
from twin.participant import Participant, Values
from twin.physics.pybullet import Physics


class PhysicsTwin(Participant):
    """name: the participant's name. config: the scenario's configuration (with watchdog_s and
    can_timeout_s). can: the CAN bus spec (see twin.can.bus). session: a Zenoh session, for a bus over Zenoh.

    A viewer draws `bodies` (name -> PyBullet body), hides those whose `visible` callable says so, centres
    the view on `camera_target` and puts its camera at `camera_view` from there (world axes, m).
    """

    camera_target: Any = (0.0, 0.0, 0.0)
    camera_view: Any = (3.0, -3.0, 2.0)

    def __init__(self, name: str, config, can: dict[str, Any], session=None) -> None:
        self.name, self.config, self.can_spec, self._session = name, config, dict(can), session
        self.physics: Physics | None = None
        self.drivers: DriverSide | None = None
        self._clock: Clock | None = None

    @property
    def bodies(self) -> dict[str, int]:
        return {}

    @property
    def visible(self) -> dict[str, Callable[[], bool]]:
        return {}

    def _join_bus(self, dbc: Path, joints: list[str], limits: list[float], messages: JointMessages) -> DriverSide:
        """The robot's motor drivers, one CAN node taking their command messages."""
        node = CanNode(open_bus(self.can_spec, session=self._session), database.load(dbc),
                       consumes={messages.command_of(j) for j in joints})
        return DriverSide(node, joints, limits, self.config.watchdog_s, messages)

    def _receive_commands(self, tick: int, inputs: Values) -> np.ndarray:
        """The drivers' setpoints for the step from `tick`, from the policy's frames for it."""
        return self.drivers.receive_commands(tick, self._clock.time(tick), int(inputs.get("command_frames", 0)),
                                             bool(inputs.get("safe_torque_off", False)), self.config.can_timeout_s)

    def terminate(self) -> dict[str, Any]:
        report = {"can": self.drivers.node.report(), **self.drivers.report()} if self.drivers else {}
        if self.drivers:
            self.drivers.node.close()
            self.drivers = None
        if self.physics:
            self.physics.close()
            self.physics = None
        return report
