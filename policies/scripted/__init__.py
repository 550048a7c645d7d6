"""Scripted baselines, one per scenario, found by scenario name in the `twin.baselines` plug-in group.

A baseline is a Policy class taking the scenario's configuration.
"""

from __future__ import annotations

from twin import plugins
from twin.policy.core import Policy
from twin.policy.factory import PolicyRequest

GROUP = "twin.baselines"


def baseline(scenario: str, config) -> Policy:
    """The scripted baseline of `scenario` for a run configured by `config`."""
    return plugins.load(GROUP, scenario, "scripted baseline for scenario")(config)


def can_label(scenario: str) -> bool:
    """Whether the scripted baseline of `scenario` can label states another driver reached (advise and
    carried_out, as the home robot's): DAgger needs it."""
    cls = plugins.load(GROUP, scenario, "scripted baseline for scenario")
    return hasattr(cls, "advise") and hasattr(cls, "carried_out")


def make(argument: str, request: PolicyRequest) -> Policy:
    """The `twin.policies` factory of `--policy scripted`."""
    return baseline(request.scenario, request.config)
