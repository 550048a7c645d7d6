"""The scenarios' participant kinds, `world` and `policy` (the `twin.participants` plug-in group): each
finds its scenario by the name in its spec, so the same spec builds the same participant in any process (in a
host process, with its end of a carried CAN bus: twin.deploy.carried)."""

from __future__ import annotations

from twin import scenarios
from twin.deploy import carried
from twin.participant import Participant, ParticipantSpec
from twin.policy.factory import PolicyRequest, make_policy
from twin.policy.participant import PolicyParticipant
from twin.policy.tap import TappedPolicy
from twin.scenarios.schemas import recording_schemas


def world(spec: ParticipantSpec, session=None) -> Participant:
    """The scenario's physics participant."""
    scenario = scenarios.get(spec.config["scenario"])
    return carried(scenario.world(spec.name, scenario.config_from_json(spec.config["scenario_config"]),
                                  spec.config["can"], session), spec)


def policy(spec: ParticipantSpec, session=None) -> Participant:
    """The policy the spec names, on the scenario's controller."""
    c = spec.config
    scenario = scenarios.get(c["scenario"])
    config = scenario.config_from_json(c["scenario_config"])
    controller = scenario.controller(config)
    chosen = make_policy(c["policy"], PolicyRequest(scenario.name, config, controller, c.get("options", {}), session))
    inner = PolicyParticipant(spec.name, controller, chosen, c["can"], c.get("seed", 0), session,
                              c.get("can_timeout", 2.0))
    if not c.get("record"):
        return carried(inner, spec)
    # Recorded in another process: what it sees and decides goes to the master's recorder (twin.policy.tap).
    schemas = recording_schemas(scenario.name)
    return TappedPolicy(carried(inner, spec), inner, schemas["observation"], schemas["decision"])
