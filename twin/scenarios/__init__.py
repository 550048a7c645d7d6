"""Scenarios: which participants a task needs, how they are wired, what a run reports."""

from __future__ import annotations

import importlib

from twin.errors import TwinError

_CLASSES = {
    "reaching": "twin.scenarios.reaching.scenario:ReachingScenario",
    "hallway": "twin.scenarios.hallway.scenario:HallwayScenario",
    "home": "twin.scenarios.home.scenario:HomeScenario",
}
NAMES = tuple(_CLASSES)


def scenario_class(name: str):
    try:
        module, _, attribute = _CLASSES[name].partition(":")
    except KeyError:
        raise TwinError(f"unknown scenario '{name}' (known: {', '.join(NAMES)})") from None
    return getattr(importlib.import_module(module), attribute)
