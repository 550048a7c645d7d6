"""`twin router`: a Zenoh router that joins the hosts of a deployment across machines.

The master, the FMU host, the policy service and external clients each connect to the router (their Zenoh
configurations in mode "client", `twin keys DIR --router` writes them) and listen nowhere; the router alone
listens, on the endpoints given. It is Zenoh's own router (a zenoh-python session in router mode: the same
routing as `zenohd`), with multicast and gossip scouting off, so it meets only the hosts that connect to it.
"""

from __future__ import annotations

import json
import threading

import zenoh

from twin.errors import TwinError
from twin.transport.session import configured_endpoints, configured_mode, read_config


def open_router(listen: list[str] = (), config_file: str | None = None) -> zenoh.Session:
    """A router session listening on `listen` (or where config_file, a router configuration, says)."""
    if config_file is not None:
        mode = configured_mode(config_file)
        if mode != "router":
            raise TwinError(f"{config_file} is not a router configuration (its mode is {mode}, not router)")
        config = read_config(config_file)
        listen = list(listen) or configured_endpoints(config_file)
    else:
        config = zenoh.Config()
        config.insert_json5("mode", '"router"')
    if not listen:
        raise TwinError("a router needs an endpoint to listen on (--listen tcp/HOST:PORT)")
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("scouting/gossip/enabled", "false")
    config.insert_json5("listen/endpoints", json.dumps(list(listen)))
    try:
        return zenoh.open(config)
    except zenoh.ZError as error:
        raise TwinError(f"cannot open the Zenoh router on {', '.join(listen)}: {str(error).split(' at ')[0]}") from None


def run_router(listen: list[str] = (), config_file: str | None = None, stop: threading.Event | None = None,
               on_ready=lambda endpoints: None) -> None:
    """Routes until `stop` is set (or the process is interrupted)."""
    session = open_router(listen, config_file)
    try:
        on_ready(list(listen) or configured_endpoints(config_file))
        stop = stop or threading.Event()
        while not stop.wait(0.5):  # in slices: Ctrl-C and SIGTERM are taken between them
            pass
    finally:
        session.close()
