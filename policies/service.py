"""The policy service: any policy, as a co-simulation participant on the robot's CAN bus.

Each tick the participant reads the joint state the encoders sent over CAN,
assembles the scenario's observation from its inputs, asks the policy for
joint torques and sends them to the motor drivers as CAN frames. It runs in
the master's process or in its own (then its frames cross the bus over
Zenoh). With policy "external" the decisions come from a program outside
twin that answers the participant protocol over Zenoh (docs/protocol.md).

Inputs: the scenario's observation inputs and joint_frames (encoder frames to expect).
Outputs: torque (commanded, N.m), can_frames (torque frames sent), safe
(False; True only in the safe outputs the master applies on a miss).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from policies.core import Observation, Policy
from twin.can import database
from twin.can.bus import open_bus
from twin.can.joints import ControllerSide
from twin.can.node import CanNode
from twin.clock import Clock
from twin.errors import TwinError
from twin.participant import Participant, ParticipantSpec, Values
from twin.robots.arm import CAN_JOINTS, TORQUE_LIMITS
from twin.scenarios.reaching import observation as reaching_observation

POLICIES = ("scripted", "random", "external")


def safe_outputs(joints: int = len(CAN_JOINTS)) -> Values:
    """What the master applies when the policy misses a tick: no torque, and safe torque off."""
    return {"torque": [0.0] * joints, "can_frames": 0, "safe": True}


class ExternalPolicy(Policy):
    """A policy outside twin, reached over Zenoh as participant `name`.

    The program answers step queries whose inputs are {"observation": [...],
    "joint_position": [...], "joint_velocity": [...]} with outputs
    {"torque": [...]} (N.m, one per joint).
    """

    def __init__(self, session, twin_id: str, name: str, step_timeout: float, connect_timeout: float,
                 description: dict[str, Any]) -> None:
        from twin.transport.remote import RemoteParticipant

        if session is None:
            raise TwinError("an external policy needs a Zenoh session")
        self.connect_timeout = connect_timeout
        self.remote = RemoteParticipant(name, session, twin_id, ParticipantSpec("external-policy", name, description),
                                        step_timeout=step_timeout, init_timeout=connect_timeout)
        self._clock: Clock | None = None

    def start(self, clock: Clock) -> None:
        self.remote.wait_until_present(self.connect_timeout)
        self.remote.initialize(clock)

    def act(self, observation: Observation) -> np.ndarray:
        outputs = self.remote.step(observation.tick, {
            "observation": [float(x) for x in observation.vector],
            "joint_position": [float(x) for x in observation.joint_positions],
            "joint_velocity": [float(x) for x in observation.joint_velocities],
        })
        try:
            torque = np.asarray(outputs["torque"], dtype=float)
        except (KeyError, TypeError, ValueError):
            raise TwinError(f"the external policy's outputs need 'torque': a list of {len(CAN_JOINTS)} numbers") from None
        if torque.shape != (len(CAN_JOINTS),) or not np.all(np.isfinite(torque)):
            raise TwinError(f"the external policy sent torque {outputs['torque']!r}; expected {len(CAN_JOINTS)} finite numbers")
        return torque

    def close(self) -> None:
        self.remote.terminate()


def make_policy(kind: str, scenario: str, config: dict[str, Any], session=None) -> Policy:
    """The policy named by `kind` for `scenario`."""
    if kind == "scripted":
        from policies.scripted.reaching import ReachingPD

        return ReachingPD()
    if kind == "random":
        from policies.random import RandomTorques

        return RandomTorques(TORQUE_LIMITS)
    if kind == "external":
        return ExternalPolicy(session, config["twin_id"], config.get("external_name", "policy"),
                              config.get("step_timeout", 2.0), config.get("connect_timeout", 60.0),
                              {"scenario": scenario, "observation_size": reaching_observation.SIZE,
                               "joints": CAN_JOINTS, "torque_limits": TORQUE_LIMITS})
    raise TwinError(f"unknown policy '{kind}' (known: {', '.join(POLICIES)})")


class PolicyParticipant(Participant):
    """A policy on the CAN bus.

    policy: decides the torques.
    can: the CAN bus spec (see twin.can.bus).
    seed: passed to policy.reset.
    can_timeout: seconds to wait for a tick's encoder frames.
    """

    def __init__(self, name: str, policy: Policy, can: dict[str, Any], seed: int = 0, session=None,
                 can_timeout: float = 2.0) -> None:
        self.name, self.policy, self.can_spec, self.seed = name, policy, dict(can), seed
        self.can_timeout = can_timeout
        self._session = session
        self.controller: ControllerSide | None = None

    @classmethod
    def from_spec(cls, spec: ParticipantSpec, session=None) -> "PolicyParticipant":
        c = spec.config
        policy = make_policy(c["policy"], c.get("scenario", "reaching"), c, session)
        return cls(spec.name, policy, c["can"], c.get("seed", 0), session, c.get("can_timeout", 2.0))

    def initialize(self, clock: Clock) -> Values:
        node = CanNode(open_bus(self.can_spec, session=self._session), database.load(),
                       consumes={f"JointState_{j}" for j in CAN_JOINTS})
        self.controller = ControllerSide(node, CAN_JOINTS)
        self.policy.reset(self.seed)
        if isinstance(self.policy, ExternalPolicy):
            self.policy.start(clock)
        return {"torque": [0.0] * len(CAN_JOINTS), "can_frames": 0, "safe": False}

    def step(self, tick: int, inputs: Values) -> Values:
        q, qd = self.controller.read_state(tick, int(inputs.get("joint_frames", 0)), self.can_timeout)
        vector = reaching_observation.observe(inputs)
        torque = np.asarray(self.policy.act(Observation(tick, vector, q, qd)), dtype=float)
        frames = self.controller.send_torques(tick, torque)
        return {"torque": [float(t) for t in torque], "can_frames": frames, "safe": False}

    def safe_outputs(self, last: Values) -> Values:
        return safe_outputs()

    def terminate(self) -> dict[str, Any]:
        report: dict[str, Any] = {}
        if self.controller:
            report["can"] = self.controller.node.report()
            report["missing_state_frames"] = self.controller.missing_state_frames
            report["non_finite_commands"] = self.controller.non_finite_commands
            self.controller.node.close()
            self.controller = None
        self.policy.close()
        return report
