"""How a run asks the plug-ins for the policy its --policy value names (the `twin.policies` group)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from twin import plugins
from twin.policy.controller import Controller
from twin.policy.core import Policy

GROUP = "twin.policies"


@dataclass
class PolicyRequest:
    """What a policy factory is given to build the policy a run names.

    scenario: the scenario's name. config: its configuration (the scenario's config dataclass).
    controller: the run's controller (its spaces, and how a learner's action becomes a decision).
    options: the run's settings a policy may need (twin_id, step_timeout, connect_timeout,
    service_endpoint). session: the process's Zenoh session, if it has one.
    """

    scenario: str
    config: Any
    controller: Controller
    options: dict[str, Any] = field(default_factory=dict)
    session: Any = None


def policy_kind(text: str) -> tuple[str, str]:
    """(factory name, its argument) for a --policy value: "service:NAME" -> ("service", "NAME"), a trained
    agent's folder -> ("agent", folder), "scripted" -> ("scripted", "")."""
    kind, colon, argument = text.partition(":")
    if colon and kind.isidentifier():
        return kind, argument
    if text in plugins.names(GROUP):
        return text, ""
    return "agent", text


def make_policy(text: str, request: PolicyRequest) -> Policy:
    """The policy a --policy value names, built by its factory in the `twin.policies` plug-in group."""
    kind, argument = policy_kind(text)
    return plugins.load(GROUP, kind, "policy")(argument, request)
