"""JSON Schemas of what an external policy of each scenario is told at init, sent at every step and must
answer, and of what a twin asks a policy service of the scenario and is answered: the protocol's envelopes
(twin.transport.schema) refined by the scenario's controller (its observation size, drivers, decision
ranges, a learner's action space), so they cannot drift from what the twin sends and checks.

    twin protocol schema [--out DIR]     # writes them all; docs/protocol.md renders them
"""

from __future__ import annotations

import copy
from typing import Any

import gymnasium

from twin import scenarios
from twin.policy.external import description
from twin.transport.protocol import VERSION
from twin.transport.schema import DRAFT, MESSAGES, envelope_schemas, message_schema


def external_policy_schemas(scenario: str) -> dict[str, dict[str, Any]]:
    """What an external policy of `scenario` is told at init, sent at each step and must reply with."""
    cls = scenarios.get(scenario)
    controller = cls.controller(cls.configure(None))
    told = description(scenario, controller)
    config = {"type": "object", "required": sorted(told),
              "properties": {key: {"const": value} for key, value in told.items()}}
    spec = copy.deepcopy(MESSAGES["init"][0]["spec"])
    spec["properties"].update(kind={"const": "external-policy"}, name={"const": "policy"}, config=config)
    name = f"{scenario}-policy"
    schemas = {"init": message_schema("init", spec=spec),
               "step": message_schema("step", inputs=controller.external_inputs_schema()),
               # the reply to init holds outputs too, which the twin ignores ({} will do): the envelope's
               "step-reply": message_schema("outputs", outputs=controller.external_decision_schema())}
    what = {"init": "the init query it is told its scenario in", "step": "the step query it decides on",
            "step-reply": "its decision, the reply to a step"}
    for kind, schema in schemas.items():
        schema["$id"] = f"urn:twin:protocol:{VERSION}:{name}:{kind}"
        schema["title"] = f"{scenario} external policy: {what[kind]}"
    return schemas


def action_schema(space: gymnasium.Space) -> dict[str, Any]:
    """A learner's action as the policy service sends it (np.ravel(action).tolist())."""
    if isinstance(space, gymnasium.spaces.Discrete):
        items = [{"type": "integer", "minimum": int(space.start), "maximum": int(space.start + space.n - 1)}]
    elif isinstance(space, gymnasium.spaces.MultiDiscrete):
        items = [{"type": "integer", "minimum": 0, "maximum": int(n) - 1} for n in space.nvec.ravel()]
    elif isinstance(space, gymnasium.spaces.Box):
        items = [{"type": "number", "minimum": float(low), "maximum": float(high)}
                 for low, high in zip(space.low.ravel(), space.high.ravel())]
    else:
        raise TypeError(f"no JSON Schema for a {type(space).__name__} action space")
    return {"type": "array", "prefixItems": items, "minItems": len(items), "maxItems": len(items),
            "description": f"the agent's action in its {type(space).__name__} space"}


def policy_service_schemas(scenario: str) -> dict[str, dict[str, Any]]:
    """What a twin of `scenario` asks a policy service (`act`) and is answered (`action`)."""
    cls = scenarios.get(scenario)
    controller = cls.controller(cls.configure(None))
    size = cls.observation.SIZE
    vector = {"type": "array", "items": {"type": "number"}, "minItems": size, "maxItems": size,
              "description": f"a {scenario} observation: {size} numbers (docs/scenarios.md)"}
    observations = {"type": "array", "minItems": 1, "items": vector,
                    "description": "the observations since the last answered query, oldest first"}
    schemas = {"act": message_schema("act", observations=observations),
               "action": message_schema("action", action=action_schema(controller.action_space))}
    what = {"act": "a twin's query", "action": "the service's answer"}
    for kind, schema in schemas.items():
        schema["$id"] = f"urn:twin:protocol:{VERSION}:{scenario}-service:{kind}"
        schema["title"] = f"{scenario} policy service: {what[kind]}"
    return schemas


def all_schemas(scenario_names: list[str] | None = None) -> dict[str, dict[str, Any]]:
    """file name -> schema: the envelopes, and each scenario's external-policy and policy-service messages."""
    found = {f"{t}.schema.json": s for t, s in envelope_schemas().items()}
    for scenario in scenario_names or scenarios.names():
        for kind, schema in external_policy_schemas(scenario).items():
            found[f"{scenario}/policy-{kind}.schema.json"] = schema
        for kind, schema in policy_service_schemas(scenario).items():
            found[f"{scenario}/service-{kind}.schema.json"] = schema
    return found


def recording_schemas(scenario: str) -> dict[str, dict[str, Any]]:
    """The JSON Schemas of a recording's /twin/policy/observation and /twin/policy/decision messages of
    `scenario` (twin.policy.tap): what an external policy is sent and answers, with the tick they belong to."""
    cls = scenarios.get(scenario)
    controller = cls.controller(cls.configure(None))
    tick = {"tick": {"type": "integer", "minimum": 0, "description": "the control tick"},
            "time": {"type": "number", "minimum": 0, "description": "its simulated time, s"}}
    made = {}
    for kind, field, schema, what in (
            ("observation", "observation", controller.external_inputs_schema(), "what the policy saw"),
            ("decision", "decision", controller.external_decision_schema(), "what the policy decided")):
        made[kind] = {"$schema": DRAFT, "$id": f"urn:twin:recording:{scenario}:{kind}",
                      "title": f"{scenario}: {what} at a tick", "type": "object",
                      "required": ["v", "type", "tick", "time", field],
                      "properties": {"v": {"const": VERSION}, "type": {"const": kind}, **tick, field: schema}}
    return made
