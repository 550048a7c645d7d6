"""Participant kinds by name, so that a spec can be built in any process."""

from __future__ import annotations

import importlib

from twin.errors import TwinError
from twin.participant import Participant, ParticipantSpec

KINDS = {
    "fmu": "twin.fmu.participant:FmuParticipant",
    "reaching.robot": "twin.scenarios.reaching.robot:ReachingRobot",
    "hallway.robot": "twin.scenarios.hallway.robot:HallwayRobot",
    "home.robot": "twin.scenarios.home.robot:HomeRobot",
    "policy": "policies.service:PolicyParticipant",
}


def build(spec: ParticipantSpec, session=None) -> Participant:
    """Builds the participant a spec describes (each kind's class has a from_spec constructor).

    session: the process's Zenoh session, for participants that talk over Zenoh themselves.
    """
    try:
        module, _, attribute = KINDS[spec.kind].partition(":")
    except KeyError:
        raise TwinError(f"unknown participant kind '{spec.kind}' (known: {', '.join(sorted(KINDS))})") from None
    return getattr(importlib.import_module(module), attribute).from_spec(spec, session=session)
