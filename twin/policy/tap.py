"""What the policy participant saw and decided, for a recording (twin.recording.Tap), and what its policy
exchanged with a policy service: /twin/policy/observation every tick, /twin/policy/decision at every tick
the policy decided, /twin/policy/<exchange> (e.g. service/query, service/reply) as they happened.

The observation and the decision are written as an external policy is sent and answers them (the
controller's external_inputs and external_outputs), under the scenario's own JSON Schemas of those
(twin.scenarios.schemas.recording_schemas), so `twin replay --policy` can put another policy in its place.

A policy participant in another process (--policy-process, --hosted policy) is tapped there (TappedPolicy):
its tap's messages ride in its replies under RECORDED, and the master's end (TapReceiver) takes them out
before the master sees the outputs, so the outputs, and the trajectory hash, are the same as unrecorded.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from twin.clock import Clock
from twin.participant import Participant, Values
from twin.policy.controller import Controller
from twin.policy.participant import PolicyParticipant
from twin.recording import Tap, fast_text

RECORDED = "policy_recorded"  # the output a tapped policy in another process sends its tap's messages in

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


class _Clocked:
    """What PolicyTap reads of a master (its clock), in the policy's own process."""

    def __init__(self, clock: Clock) -> None:
        self.clock = clock


class TappedPolicy(Participant):
    """A policy participant in a host process, recorded: after init, its tap's channels, and after every step
    the tap's messages go into its outputs under RECORDED. outer: the participant as the host serves it (with
    its end of a carried CAN bus); inner: the PolicyParticipant in it."""

    def __init__(self, outer: Participant, inner: PolicyParticipant, observation_schema: dict[str, Any],
                 decision_schema: dict[str, Any]) -> None:
        self.outer, self.name = outer, outer.name
        self.tap = PolicyTap(inner, observation_schema, decision_schema)
        self._master: _Clocked | None = None

    @property
    def skips_stale_steps(self) -> bool:
        return self.outer.skips_stale_steps

    def initialize(self, clock: Clock) -> Values:
        self._master = _Clocked(clock)
        outputs = dict(self.outer.initialize(clock))
        outputs[RECORDED] = {"channels": self.tap.channels, "messages": list(self.tap.take(self._master, 0))}
        return outputs

    def step(self, tick: int, inputs: Values) -> Values:
        outputs = dict(self.outer.step(tick, inputs))
        outputs[RECORDED] = {"messages": list(self.tap.take(self._master, tick + 1))}
        return outputs

    def safe_outputs(self, last: Values) -> Values:
        return self.outer.safe_outputs(last)

    def terminate(self) -> dict[str, Any]:
        return self.outer.terminate()


class TapReceiver(Participant, Tap):
    """The master's end of a TappedPolicy: the remote participant with RECORDED taken out of its outputs, and
    a Tap of the messages it brought (its channels are known once it has initialised)."""

    def __init__(self, remote: Participant) -> None:
        self.remote, self.name = remote, remote.name
        self.channels: dict[str, tuple[str, dict]] = {}
        self._messages: list[tuple[str, int, str]] = []

    @property
    def skips_stale_steps(self) -> bool:
        return self.remote.skips_stale_steps

    def _receive(self, outputs: Values) -> Values:
        outputs = dict(outputs)
        recorded = outputs.pop(RECORDED, None) or {}
        self.channels.update({topic: (name, schema) for topic, (name, schema) in recorded.get("channels", {}).items()})
        self._messages += [(topic, int(tick), text) for topic, tick, text in recorded.get("messages", [])]
        return outputs

    def initialize(self, clock: Clock) -> Values:
        return self._receive(self.remote.initialize(clock))

    def step(self, tick: int, inputs: Values) -> Values:
        return self._receive(self.remote.step(tick, inputs))

    def safe_outputs(self, last: Values) -> Values:
        return self.remote.safe_outputs(last)

    def terminate(self) -> dict[str, Any]:
        return self.remote.terminate()

    def take(self, master, tick: int):
        messages, self._messages = self._messages, []
        return messages
