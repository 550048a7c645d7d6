"""Scenarios: one plug-in package per task, found by name (twin.plugins, group `twin.scenarios`).

    from twin import scenarios
    Reaching = scenarios.get("reaching")

Shared machinery beside the plug-ins: core.py (what a scenario is), physics_twin.py (the world
participants' base), participants.py (building a scenario's participants from specs), env.py (the
co-simulation as a Gymnasium env), task.py (the learner's view), run.py (`twin run`), and
user_behaviour.py (the UserBehaviour FMU's enumerations, generated).
"""

from __future__ import annotations

from twin import plugins

GROUP = "twin.scenarios"


def names() -> list[str]:
    """The scenarios installed."""
    return plugins.names(GROUP)


def get(name: str):
    """The Scenario class registered as `name`."""
    return plugins.load(GROUP, name, "scenario")


def register_envs() -> None:
    """Registers every installed scenario's Gymnasium env (`import twin.scenarios.envs` calls it)."""
    import gymnasium

    for name in names():
        scenario = get(name)
        if scenario.env_id not in gymnasium.registry:
            gymnasium.register(id=scenario.env_id, entry_point=scenario.env)
