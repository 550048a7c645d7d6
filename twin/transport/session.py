"""Zenoh sessions as twin opens them: peer mode, loopback TCP only, no multicast scouting."""

from __future__ import annotations

import json
import socket

import zenoh

from twin.errors import TwinError

LOOPBACK = "127.0.0.1"


def endpoint(port: int, host: str = LOOPBACK) -> str:
    return f"tcp/{host}:{port}"


# Where `twin policy serve` listens unless told otherwise.
POLICY_SERVICE_ENDPOINT = "tcp/127.0.0.1:7460"


def free_port(host: str = LOOPBACK) -> int:
    """A TCP port nobody listens on right now (for tests and child processes)."""
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def open_session(listen: list[str] = (), connect: list[str] = ()) -> zenoh.Session:
    """Opens a peer session that listens and connects only where told.

    Multicast and gossip scouting are off: peers find each other through the
    explicit endpoints, so nothing leaves loopback unless an endpoint says so.
    """
    config = zenoh.Config()
    config.insert_json5("mode", '"peer"')
    config.insert_json5("listen/endpoints", json.dumps(list(listen)))
    config.insert_json5("connect/endpoints", json.dumps(list(connect)))
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("scouting/gossip/enabled", "false")
    try:
        return zenoh.open(config)
    except zenoh.ZError as error:
        text = str(error)
        if "Address already in use" in text:
            where = ", ".join(listen)
            raise TwinError(f"Zenoh endpoint {where} is already in use; choose another port (--zenoh-port)") from None
        raise TwinError(f"cannot open a Zenoh session: {text.split(' at ')[0]}") from None
