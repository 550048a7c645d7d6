"""A process that hosts one participant for a master, over Zenoh.

    python -m twin.transport.host --twin-id 0 --name user --connect tcp/127.0.0.1:7447 [--zenoh-config FILE]

The participant itself arrives with the master's init query, as a spec. The run's credentials arrive on
standard input, one JSON line ({"credentials": {"user": ..., "password": ...} or null with --zenoh-config,
"run": the run's id}), so that no other process can read them from the command line, and the host serves
that run alone.
"""

from __future__ import annotations

import argparse
import ctypes
import faulthandler
import json
import logging
import signal
import sys

from twin import registry
from twin.errors import TwinError
from twin.transport.remote import serve
from twin.transport.session import Credentials, open_session


def die_with_parent() -> None:
    """Linux: ask for SIGTERM when the parent dies, so no host outlives its master."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="twin-host")
    parser.add_argument("--twin-id", required=True)
    parser.add_argument("--name", required=True)
    parser.add_argument("--connect", required=True, help="the master's Zenoh endpoint")
    parser.add_argument("--zenoh-config", default=None, help="the user's Zenoh configuration")
    args = parser.parse_args(argv)
    faulthandler.enable()  # a participant's native code that crashes this process says where (twin.fmu.probe)
    logging.basicConfig(level=logging.WARNING, format=f"twin[{args.name}]: %(message)s")
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    try:
        handed = json.loads(sys.stdin.readline() or "{}")
        secret, run = handed.get("credentials"), handed.get("run")
        credentials = Credentials.from_json(secret) if secret is not None else None
        session = open_session(connect=[args.connect], credentials=credentials, config_file=args.zenoh_config)
    except ValueError:
        print(f"twin[{args.name}]: error: the credentials on standard input are not JSON", file=sys.stderr)
        return 1
    except TwinError as error:
        print(f"twin[{args.name}]: error: {error}", file=sys.stderr)
        return 1
    try:
        serve(session, args.twin_id, args.name, lambda spec: registry.build(spec, session=session), run)
    finally:
        session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
