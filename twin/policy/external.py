"""A policy outside twin, in any language, reached over Zenoh (docs/protocol.md): `--policy external`."""

from __future__ import annotations

from typing import Any

from twin.clock import Clock
from twin.errors import TwinError
from twin.participant import ParticipantSpec
from twin.policy.controller import Controller
from twin.policy.core import Observation, Policy
from twin.policy.factory import PolicyRequest
from twin.transport.remote import RemoteParticipant


def description(scenario: str, controller: Controller) -> dict[str, Any]:
    """The `config` of an external policy's init: the scenario, its observation's shape, the drivers and what
    the decisions are made of (twin.scenarios.schemas describes it)."""
    return {"scenario": scenario, "observation_shape": list(controller.observation_space.shape or ()),
            "joints": list(controller.joints), **controller.external_description()}


class ExternalPolicy(Policy):
    """The program answering as participant `name` of twin `twin_id`.

    It answers step queries (inputs: the controller's external_inputs) with outputs the controller reads a
    decision from. description: what it is told at init.
    """

    def __init__(self, controller: Controller, session, twin_id: str, name: str, step_timeout: float,
                 connect_timeout: float, description: dict[str, Any], grace: float = 60.0,
                 on_loss: str = "stop") -> None:
        if session is None:
            raise TwinError("an external policy needs a Zenoh session")
        self.controller, self.connect_timeout = controller, connect_timeout
        self.remote = RemoteParticipant(name, session, twin_id, ParticipantSpec("external-policy", name, description),
                                        step_timeout=step_timeout, init_timeout=connect_timeout, grace=grace,
                                        on_loss=on_loss)

    @classmethod
    def make(cls, argument: str, request: PolicyRequest) -> "ExternalPolicy":
        """The `twin.policies` factory of `--policy external`."""
        c, o = request.controller, request.options
        return cls(c, request.session, o["twin_id"], o.get("external_name", "policy"), o.get("step_timeout", 2.0),
                   o.get("connect_timeout", 60.0), description(request.scenario, c), o.get("participant_grace", 60.0),
                   o.get("on_participant_loss", "stop"))

    def start(self, clock: Clock) -> None:
        self.remote.wait_until_present(self.connect_timeout)
        self.remote.initialize(clock)

    def act(self, observation: Observation):
        outputs = self.remote.step(observation.tick, self.controller.external_inputs(observation))
        return self.controller.external_decision(outputs)

    def report(self) -> dict[str, Any]:
        return {"external_lost": self.remote.lost, "foreign_messages": self.remote.foreign_messages}

    def close(self) -> None:
        self.remote.terminate()
