"""The policy service: any policy, as a co-simulation participant on the robot's CAN bus.

Each tick the participant reads the joint state the encoders sent over CAN,
has the scenario's controller build the observation from its inputs, asks
the policy for a decision when the controller needs one, and sends the
controller's setpoints to the motor drivers as CAN frames. It runs in the
master's process or in its own (then its frames cross the bus over Zenoh).
With policy "external" the decisions come from a program outside twin that
answers the participant protocol over Zenoh (docs/protocol.md).

Inputs: the scenario's observation inputs and joint_frames (encoder frames to expect).
Outputs: the controller's outputs, can_frames (command frames sent) and safe
(False; True only in the safe outputs the master applies on a miss).
"""

from __future__ import annotations

from typing import Any

from policies.controllers.core import Controller
from policies.core import Observation, Policy
from twin.can import database
from twin.can.bus import open_bus
from twin.can.joints import ControllerSide
from twin.can.node import CanNode
from twin.clock import Clock
from twin.errors import TwinError
from twin.participant import Participant, ParticipantSpec, Values

POLICIES = ("scripted", "random", "external")


def controller_for(scenario: str, config: dict[str, Any] | None = None) -> Controller:
    """The controller of a scenario; config is the scenario's configuration as JSON."""
    if scenario == "reaching":
        from policies.controllers.reaching import ReachingController

        return ReachingController()
    if scenario == "hallway":
        from policies.controllers.hallway import HallwayController

        return HallwayController(config or {})
    if scenario == "home":
        from policies.controllers.home import HomeController

        return HomeController(config or {})
    raise TwinError(f"no controller for scenario '{scenario}'")


def scripted_for(scenario: str, controller: Controller) -> Policy:
    """The scripted baseline of a scenario."""
    if scenario == "reaching":
        from policies.scripted.reaching import ReachingPD

        return ReachingPD()
    if scenario == "hallway":
        from policies.scripted.hallway import HallwayBaseline

        return HallwayBaseline(controller)
    if scenario == "home":
        from policies.scripted.home import HomeBaseline

        return HomeBaseline(controller)
    raise TwinError(f"no scripted policy for scenario '{scenario}'")


class ExternalPolicy(Policy):
    """A policy outside twin, reached over Zenoh as participant `name`.

    The program answers step queries (inputs: the controller's external_inputs)
    with outputs the controller reads a decision from (docs/protocol.md).
    """

    def __init__(self, controller: Controller, session, twin_id: str, name: str, step_timeout: float,
                 connect_timeout: float, description: dict[str, Any]) -> None:
        from twin.transport.remote import RemoteParticipant

        if session is None:
            raise TwinError("an external policy needs a Zenoh session")
        self.controller, self.connect_timeout = controller, connect_timeout
        self.remote = RemoteParticipant(name, session, twin_id, ParticipantSpec("external-policy", name, description),
                                        step_timeout=step_timeout, init_timeout=connect_timeout)

    def start(self, clock: Clock) -> None:
        self.remote.wait_until_present(self.connect_timeout)
        self.remote.initialize(clock)

    def act(self, observation: Observation):
        outputs = self.remote.step(observation.tick, self.controller.external_inputs(observation))
        return self.controller.external_decision(outputs)

    def close(self) -> None:
        self.remote.terminate()


def make_policy(kind: str, scenario: str, controller: Controller, config: dict[str, Any], session=None) -> Policy:
    """The policy named by `kind` for `scenario`."""
    if kind == "scripted":
        return scripted_for(scenario, controller)
    if kind == "random":
        from policies.random import RandomPolicy

        return RandomPolicy(controller.decision_space)
    if kind == "external":
        return ExternalPolicy(controller, session, config["twin_id"], config.get("external_name", "policy"),
                              config.get("step_timeout", 2.0), config.get("connect_timeout", 60.0),
                              {"scenario": scenario, "observation_shape": list(controller.observation_space.shape or ()),
                               "joints": list(controller.joints), **controller.external_description()})
    from policies.agents.common.store import is_agent

    if kind.startswith("service:"):
        from policies.agents.serve import DEFAULT_ENDPOINT, ServedPolicy
        from twin.scenarios import scenario_class

        # Half the master's step timeout: an answer that comes late still leaves time to apply the safe action.
        return ServedPolicy(kind.removeprefix("service:"), config.get("service_endpoint", DEFAULT_ENDPOINT), scenario,
                            scenario_class(scenario).config_class(**config["controller"]),
                            config.get("step_timeout", 2.0) / 2, config.get("connect_timeout", 60.0))
    if is_agent(kind):
        from policies.agents.trained import TrainedPolicy
        from twin.scenarios import scenario_class

        return TrainedPolicy(kind, scenario, scenario_class(scenario).config_class(**config["controller"]))
    raise TwinError(f"unknown policy '{kind}' (known: {', '.join(POLICIES)}, service:NAME, or a folder of twin train)")


class PolicyParticipant(Participant):
    """A policy on the CAN bus.

    controller: the scenario's robot-side half. policy: decides.
    can: the CAN bus spec (see twin.can.bus). seed: passed to reset.
    can_timeout: seconds to wait for a tick's encoder frames.
    """

    def __init__(self, name: str, controller: Controller, policy: Policy, can: dict[str, Any], seed: int = 0,
                 session=None, can_timeout: float = 2.0) -> None:
        self.name, self.controller, self.policy, self.can_spec, self.seed = name, controller, policy, dict(can), seed
        self.can_timeout = can_timeout
        self._session = session
        self.can: ControllerSide | None = None
        self.observation: Observation | None = None
        self._prepared = -1
        self.decisions = 0

    @classmethod
    def from_spec(cls, spec: ParticipantSpec, session=None) -> "PolicyParticipant":
        c = spec.config
        scenario = c.get("scenario", "reaching")
        controller = controller_for(scenario, c.get("controller"))
        policy = make_policy(c["policy"], scenario, controller, c, session)
        return cls(spec.name, controller, policy, c["can"], c.get("seed", 0), session, c.get("can_timeout", 2.0))

    def initialize(self, clock: Clock) -> Values:
        node = CanNode(open_bus(self.can_spec, session=self._session), database.load(self.controller.dbc),
                       consumes={self.controller.messages.state_of(j) for j in self.controller.joints})
        self.can = ControllerSide(node, self.controller.joints, self.controller.messages)
        self.controller.reset(self.seed)
        self.policy.reset(self.seed)
        if isinstance(self.policy, ExternalPolicy):
            self.policy.start(clock)
        return {**self.controller.idle_outputs(), "can_frames": 0, "safe": False}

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
            self.controller.decide(self.policy.act(self.observation))
            self.decisions += 1
        setpoints, outputs = self.controller.command(tick, self.observation)
        frames = self.can.send_commands(tick, setpoints)
        return {**outputs, "can_frames": frames, "safe": False}

    def safe_outputs(self, last: Values) -> Values:
        return {**self.controller.idle_outputs(), "can_frames": 0, "safe": True}

    def terminate(self) -> dict[str, Any]:
        report: dict[str, Any] = {"decisions": self.decisions}
        if self.can:
            report["can"] = self.can.node.report()
            report["missing_state_frames"] = self.can.missing_state_frames
            report["non_finite_commands"] = self.can.non_finite_commands
            self.can.node.close()
            self.can = None
        report.update(self.policy.report())
        self.policy.close()
        return report
