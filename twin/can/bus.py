"""Which CAN bus a node opens.

Default: the `local` interface (twin.can.local_bus), which joins buses inside
one process without copying frames. A participant placed in its own process
gets the `carried` interface instead (twin.can.carried_bus, chosen by
twin.deploy): its frames ride in its step messages. The `zenoh` interface
(zenoh_bus.py) joins buses across processes over Zenoh, for tools of your
own. Only when the user asks for it (`twin run --can-user-config`) does python-can's own configuration choose the
bus: the `[twin]` section (or `[default]`) of ~/.canrc or can.ini, or the
CAN_INTERFACE / CAN_CHANNEL / CAN_BITRATE environment variables, e.g.
CAN_INTERFACE=socketcan CAN_CHANNEL=vcan0, or a real adapter for hardware in
the loop. Otherwise neither file nor variables change a run.
"""

from __future__ import annotations

from typing import Any

import can

from twin.errors import TwinError


def python_can_config() -> dict[str, Any] | None:
    """The user's python-can configuration for twin, or None when there is none."""
    try:
        config = can.util.load_config(context="twin")
    except can.CanInterfaceNotImplementedError as error:
        if 'interface type "None"' in str(error):
            return None
        raise TwinError(f"python-can configuration: {error}") from None
    return dict(config)


def bus_spec(twin_id: str, bus: str, user_config: bool = False) -> dict[str, Any]:
    """JSON description of the bus a twin's CAN nodes should join; user_config: take python-can's
    configuration of the user's (a file or CAN_* variables) where there is one."""
    config = python_can_config() if user_config else None
    if config is not None:
        return {key: value for key, value in config.items() if value is not None}
    return {"interface": "local", "channel": f"twin/{twin_id}/can/{bus}",
            "ignore_config": True}


def open_bus(spec: dict[str, Any], **extra: Any) -> can.BusABC:
    """Opens the bus a spec describes; `extra` goes to the interface (e.g. session=... for zenoh)."""
    options = dict(spec)
    if options.get("interface") != "zenoh":
        extra.pop("session", None)
    try:
        return can.Bus(**options, **extra)
    except Exception as error:
        raise TwinError(f"cannot open CAN bus {spec.get('interface')}:{spec.get('channel')}: {error}") from None
