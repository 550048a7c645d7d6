"""Scenarios: which participants a task needs, how they are wired, what a run reports."""

from __future__ import annotations

from twin.errors import TwinError

NAMES = ("reaching",)


def scenario_class(name: str):
    if name == "reaching":
        from twin.scenarios.reaching.scenario import ReachingScenario

        return ReachingScenario
    raise TwinError(f"unknown scenario '{name}' (known: {', '.join(NAMES)})")
