"""Plug-ins: what the floors above hand the core, found by name.

The core never imports the scenarios, the policies or the command line; it
finds what they provide in entry-point groups (declared in pyproject.toml,
or by any installed distribution), or in what a program registered itself:

    twin.participants   participant kinds a spec names: fmu, world, policy
    twin.scenarios      Scenario classes: reaching, hallway, home
    twin.policies       policy factories, by the first word of --policy: scripted, random, external,
                        service (service:NAME), agent (a folder of twin train)
    twin.baselines      each scenario's scripted baseline (a Policy class taking the scenario's config)

A host process finds the same plug-ins as the master, so a spec built in one
process builds the same participant in another.
"""

from __future__ import annotations

from functools import cache
from importlib.metadata import entry_points
from typing import Any

from twin.errors import TwinError

_registered: dict[str, dict[str, Any]] = {}


@cache
def _declared(group: str) -> dict[str, Any]:
    return {ep.name: ep for ep in entry_points(group=group)}


def names(group: str) -> list[str]:
    """Every name in `group`, sorted."""
    return sorted({*_declared(group), *_registered.get(group, {})})


def load(group: str, name: str, what: str) -> Any:
    """The object registered as `name` in `group`; `what` names it in the error (e.g. "scenario")."""
    registered = _registered.get(group, {})
    if name in registered:
        return registered[name]
    entry = _declared(group).get(name)
    if entry is None:
        raise TwinError(f"unknown {what} '{name}' (known: {', '.join(names(group)) or 'none'})")
    return entry.load()


def register(group: str, name: str, obj: Any) -> None:
    """Registers `obj` as `name` in `group` for this process (a plug-in that is not installed: tests,
    notebooks). Installed plug-ins declare an entry point instead, so that host processes find them too."""
    _registered.setdefault(group, {})[name] = obj


def unregister(group: str, name: str) -> None:
    _registered.get(group, {}).pop(name, None)
