"""Participant kinds by name, so that a spec can be built in any process.

A kind is a factory `(spec, session) -> Participant` in the `twin.participants`
plug-in group (twin.plugins): the core's `fmu`, and the scenarios' `world`
and `policy`, which find their scenario by the name in the spec.
"""

from __future__ import annotations

from twin import plugins
from twin.participant import Participant, ParticipantSpec

GROUP = "twin.participants"


def build(spec: ParticipantSpec, session=None) -> Participant:
    """Builds the participant a spec describes.

    session: the process's Zenoh session, for participants that talk over Zenoh themselves.
    """
    return plugins.load(GROUP, spec.kind, "participant kind")(spec, session=session)
