"""A policy as a co-simulation participant on the robot's CAN bus.

Each tick the participant reads the joint state the encoders sent over CAN,
has the scenario's controller build the observation from its inputs, asks
the policy for a decision when the controller needs one, and sends the
controller's setpoints to the motor drivers as CAN frames. It runs in the
master's process or in its own (then its frames cross the bus over Zenoh).

Inputs: the scenario's observation inputs and joint_frames (encoder frames to expect).
Outputs: the controller's outputs, can_frames (command frames sent) and safe
(False; True only in the safe outputs the master applies on a miss).
"""

from __future__ import annotations

from typing import Any

from twin.can import database
from twin.can.bus import open_bus
from twin.can.joints import ControllerSide
from twin.can.node import CanNode
from twin.clock import Clock
from twin.participant import Participant, Values
from twin.policy.controller import Controller
from twin.policy.core import Observation, Policy


class PolicyParticipant(Participant):
    """controller: the scenario's robot-side half. policy: decides.
    can: the CAN bus spec (see twin.can.bus). seed: passed to reset.
    can_timeout: seconds to wait for a tick's encoder frames.
    """

    skips_stale_steps = True  # a late decision is worthless; the newest tick's is the one to make

    def __init__(self, name: str, controller: Controller, policy: Policy, can: dict[str, Any], seed: int = 0,
                 session=None, can_timeout: float = 2.0) -> None:
        self.name, self.controller, self.policy, self.can_spec, self.seed = name, controller, policy, dict(can), seed
        self.can_timeout = can_timeout
        self._session = session
        self.can: ControllerSide | None = None
        self.observation: Observation | None = None
        self._prepared = -1
        self.decisions = 0
        self.decision: Any = None  # the last decision, made at tick decided_at (what a recording reads)
        self.decided_at = -1

    def initialize(self, clock: Clock) -> Values:
        node = CanNode(open_bus(self.can_spec, session=self._session), database.load(self.controller.dbc),
                       consumes={self.controller.messages.state_of(j) for j in self.controller.joints})
        self.can = ControllerSide(node, self.controller.joints, self.controller.messages)
        self.controller.reset(self.seed)
        self.policy.reset(self.seed)
        self.policy.start(clock)
        return self.idle_outputs(safe=False)

    def prepare(self, tick: int, inputs: Values) -> Observation:
        """Reads the tick's encoder frames and builds the observation (once per tick)."""
        if self._prepared != tick:
            positions, velocities = self.can.read_state(tick, int(inputs.get("joint_frames", 0)), self.can_timeout)
            self.observation = self.controller.observe(tick, inputs, positions, velocities)
            self._prepared = tick
            self.policy.observe(self.observation)
        return self.observation

    def step(self, tick: int, inputs: Values) -> Values:
        self.prepare(tick, inputs)
        if self.controller.needs_decision():
            self.decision = self.policy.act(self.observation)
            self.decided_at = tick
            self.controller.decide(self.decision)
            self.decisions += 1
        setpoints, outputs = self.controller.command(tick, self.observation)
        frames = self.can.send_commands(tick, setpoints)
        return {**outputs, "can_frames": frames, "safe": False}

    def idle_outputs(self, safe: bool = True) -> Values:
        """The controller's idle outputs, no frames sent; safe: whether the master applied them on a miss."""
        return {**self.controller.idle_outputs(), "can_frames": 0, "safe": safe}

    def safe_outputs(self, last: Values) -> Values:
        return self.idle_outputs()

    def terminate(self) -> dict[str, Any]:
        report: dict[str, Any] = {"decisions": self.decisions}
        if self.can:
            report["can"] = self.can.node.report()
            report["missing_state_frames"] = self.can.missing_state_frames
            report["non_finite_commands"] = self.can.non_finite_commands
            report["clamped_setpoints"] = self.can.clamped_setpoints
            self.can.node.close()
            self.can = None
        report.update(self.policy.report())
        self.policy.close()
        return report
