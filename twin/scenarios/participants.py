"""The scenarios' participant kinds, `world` and `policy` (the `twin.participants` plug-in group): each
finds its scenario by the name in its spec, so the same spec builds the same participant in any process."""

from __future__ import annotations

from twin import scenarios
from twin.participant import Participant, ParticipantSpec
from twin.policy.factory import PolicyRequest, make_policy
from twin.policy.participant import PolicyParticipant


def world(spec: ParticipantSpec, session=None) -> Participant:
    """The scenario's physics participant."""
    scenario = scenarios.get(spec.config["scenario"])
    return scenario.world(spec.name, scenario.config_from_json(spec.config["scenario_config"]),
                          spec.config["can"], session)


def policy(spec: ParticipantSpec, session=None) -> PolicyParticipant:
    """The policy the spec names, on the scenario's controller."""
    c = spec.config
    scenario = scenarios.get(c["scenario"])
    config = scenario.config_from_json(c["scenario_config"])
    controller = scenario.controller(config)
    chosen = make_policy(c["policy"], PolicyRequest(scenario.name, config, controller, c.get("options", {}), session))
    return PolicyParticipant(spec.name, controller, chosen, c["can"], c.get("seed", 0), session,
                             c.get("can_timeout", 2.0))
