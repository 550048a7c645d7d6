"""What the policy participant saw and decided, for a recording (twin.recording.Tap), and what its policy
exchanged with a policy service: /twin/policy/observation every tick, /twin/policy/decision at every tick
the policy decided, /twin/policy/<exchange> (e.g. service/query, service/reply) as they happened.

The observation and the decision are written as an external policy is sent and answers them (the
controller's external_inputs and external_outputs), under the scenario's own JSON Schemas of those
(twin.scenarios.schemas.recording_schemas), so `twin replay --policy` can put another policy in its place.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from twin.policy.controller import Controller
from twin.policy.participant import PolicyParticipant
from twin.recording import Tap, fast_text

OBSERVATION, DECISION = "/twin/policy/observation", "/twin/policy/decision"


def exchange_topic(name: str) -> str:
    return f"/twin/policy/{name}"


class PolicyTap(Tap):
    """participant: the run's policy participant, in the master's process. observation_schema,
    decision_schema: the JSON Schemas of the two channels' messages."""

    def __init__(self, participant: PolicyParticipant, observation_schema: dict[str, Any],
                 decision_schema: dict[str, Any]) -> None:
        self.participant, self.controller = participant, participant.controller
        self.channels = {OBSERVATION: ("twin.policy.observation", observation_schema),
                         DECISION: ("twin.policy.decision", decision_schema)}
        policy = participant.policy
        for name, schema in policy.exchanges.items():
            self.channels[exchange_topic(name)] = (f"twin.policy.{name.replace('/', '.')}", schema)
        if policy.exchanges:
            policy.exchanged = []
        self._seen = -1
        # The controller's external_inputs where it is Controller's own, with the arrays as they are (orjson
        # writes them)
        self._inputs = _inputs if type(self.controller).external_inputs is Controller.external_inputs \
            else self.controller.external_inputs

    def take(self, master, tick: int):
        p, found = self.participant, []
        observation = p.observation
        if observation is not None and observation.tick != self._seen:
            at = observation.tick
            self._seen, time = at, master.clock.time(at)
            found.append((OBSERVATION, at, f'{{"v":1,"type":"observation","tick":{at},"time":{time!r},'
                                           f'"observation":{fast_text(self._inputs(observation))}}}'))
            if p.decided_at == at:
                found.append((DECISION, at, f'{{"v":1,"type":"decision","tick":{at},"time":{time!r},"decision":'
                                            f'{fast_text(self.controller.external_outputs(p.decision))}}}'))
        exchanged = p.policy.exchanged
        if exchanged:
            for name, payload in exchanged:
                found.append((exchange_topic(name), tick, payload.decode()))
            exchanged.clear()
        return found


def _inputs(observation) -> dict[str, Any]:
    """Controller.external_inputs, faster."""
    return {"observation": np.ravel(np.asarray(observation.vector, dtype=np.float64)),
            "joint_position": np.asarray(observation.joint_positions, dtype=np.float64),
            "joint_velocity": np.asarray(observation.joint_velocities, dtype=np.float64)}
