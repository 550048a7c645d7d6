"""JSON Schemas (draft 2020-12) of the protocol's messages, made from the code's own definitions so they
cannot drift from it: the envelope of every message type (protocol.py, docs/protocol.md). What each
scenario's external policy is told, sent and must answer refines these (twin.scenarios.schemas).

Unknown fields are allowed everywhere (later versions may add fields); known fields are checked.
"""

from __future__ import annotations

import copy
from typing import Any

from twin.transport.protocol import VERSION

DRAFT = "https://json-schema.org/draft/2020-12/schema"
INTEGER = {"type": "integer", "minimum": 0}
TEXT = {"type": "string"}
OBJECT = {"type": "object"}

# type -> (its fields, which of them are required, what it is)
MESSAGES: dict[str, tuple[dict[str, Any], list[str], str]] = {
    "init": ({"twin": {**TEXT, "description": "the twin's id"},
              "run": {**TEXT, "description": "this run's id: every reply names it back"},
              "step_ns": {"type": "integer", "minimum": 1, "description": "communication step h, ns"},
              "spec": {"type": "object", "required": ["kind", "name", "config"],
                       "properties": {"kind": TEXT, "name": TEXT, "config": OBJECT}}},
             ["twin", "run", "step_ns", "spec"], "master -> participant, query on .../init"),
    "step": ({"run": TEXT, "tick": {**INTEGER, "description": "n"},
              "time": {"type": "number", "minimum": 0, "description": "t_n = n h, s"},
              "step": {"type": "number", "exclusiveMinimum": 0, "description": "h, s"},
              "inputs": {**OBJECT, "description": "the participant's inputs for tick n"}},
             ["run", "tick", "time", "step", "inputs"], "master -> participant, query on .../step"),
    "outputs": ({"run": TEXT,
                 "tick": {**INTEGER, "description": "the tick the outputs belong to: 0 after init, n+1 after step n"},
                 "outputs": OBJECT},
                ["run", "tick", "outputs"], "participant -> master, the reply to init and step"),
    "terminate": ({"run": TEXT}, ["run"], "master -> participant, query on .../terminate"),
    "report": ({"run": TEXT, "report": {**OBJECT, "description": "counters, statistics: any JSON object"}},
               ["run", "report"], "participant -> master, the reply to terminate"),
    "error": ({"message": TEXT}, ["message"], "participant -> master, with reply_err: the run ends with it"),
    "clock": ({"tick": INTEGER, "time": {"type": "number", "minimum": 0},
               "step": {"type": "number", "exclusiveMinimum": 0}},
              ["tick", "time", "step"], "master, put on twin/<id>/clock after every tick"),
    "values": ({"participant": TEXT, "tick": INTEGER, "time": {"type": "number", "minimum": 0}, "values": OBJECT},
               ["participant", "tick", "time", "values"],
               "master, put on twin/<id>/world/state, user/observation, policy/action"),
    "act": ({"client": {**TEXT, "description": "an id unique to one run of one twin: the service keeps its belief"},
             "seed": {"type": "integer", "description": "the run's seed"},
             "tick": {**INTEGER, "description": "the tick the decision is for"},
             "first": {**INTEGER, "description": "the count of the client's observations before these"},
             "observations": {"type": "array", "minItems": 1,
                              "items": {"type": "array", "items": {"type": "number"}},
                              "description": "the observations since the last answered query, oldest first"}},
            ["client", "seed", "tick", "observations"], "twin -> policy service, query on twin/policy/<name>/act"),
    "action": ({"tick": INTEGER, "action": {"type": "array", "description": "the agent's action"}},
               ["tick", "action"], "policy service -> twin, the reply to act"),
}


def message_schema(message_type: str, **refine: dict[str, Any]) -> dict[str, Any]:
    """The schema of one message type; `refine` replaces the schema of named fields (a scenario's inputs)."""
    fields, required, what = MESSAGES[message_type]
    properties = {"v": {"const": VERSION}, "type": {"const": message_type}, **copy.deepcopy(fields), **refine}
    return {"$schema": DRAFT, "$id": f"urn:twin:protocol:{VERSION}:{message_type}", "title": f"{message_type} ({what})",
            "type": "object", "required": ["v", "type", *required], "properties": properties}


def envelope_schemas() -> dict[str, dict[str, Any]]:
    """Every message type's schema, any participant, any scenario."""
    return {t: message_schema(t) for t in MESSAGES}
