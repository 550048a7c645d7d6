"""A process that hosts one participant for a master, over Zenoh.

    python -m twin.transport.host --twin-id 0 --name user --connect tcp/127.0.0.1:7447 [--zenoh-config FILE]

is what a master starts for a participant it runs in its own process (twin.transport.launcher). The
participant itself arrives with the master's init query, as a spec. The run's credentials arrive on
standard input, one JSON line ({"credentials": {"user": ..., "password": ...} or null with --zenoh-config,
"run": the run's id}), so that no other process can read them from the command line, and the host serves
that run alone.

`twin host NAME --zenoh-config FILE` (host_runs) is the same host started by a user, on any machine that
reaches the master's Zenoh (through a router, `twin router`): it serves the runs of masters that were told
the participant is hosted (`twin run --hosted NAME`), one after another.
"""

from __future__ import annotations

import argparse
import ctypes
import faulthandler
import json
import logging
import signal
import sys
from pathlib import Path

from twin import registry
from twin.errors import TwinError
from twin.fmu.build import fmu_sha256
from twin.participant import ParticipantSpec
from twin.transport.remote import serve
from twin.transport.session import Credentials, open_session


def die_with_parent() -> None:
    """Linux: ask for SIGTERM when the parent dies, so no host outlives its master."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def local_spec(spec: ParticipantSpec, fmu: str | Path | None = None) -> ParticipantSpec:
    """The spec with its FMU where this host has it: `fmu` if given, else the master's path. Refused when
    it is not the master's FMU (another sha256): the run would silently differ from the master's."""
    if spec.kind != "fmu":
        return spec
    path = Path(fmu or spec.config["path"])
    if not path.is_file():
        raise TwinError(f"the master's FMU {spec.config['path']} is not on this host; give twin host --fmu FILE")
    expected = spec.config.get("sha256")
    if expected and fmu_sha256(path) != expected:
        raise TwinError(f"{path} is not the master's FMU (its sha256 differs); the run would not be the master's")
    return ParticipantSpec(spec.kind, spec.name, {**spec.config, "path": str(path)})


def host_runs(name: str, twin_id: str, config_file: str, connect: list[str] = (), fmu: str | None = None,
              runs: int | None = None, on_ready=lambda: None) -> int:
    """Serves participant `name` of twin `twin_id` for one run after another (`runs` of them; None: until
    stopped), joined with the user's Zenoh configuration (and `connect` endpoints, if given). Returns the
    number of runs served. on_ready: called once its session is open and it is waiting for a master."""
    session = open_session(connect=list(connect), config_file=config_file)
    served = 0
    try:
        on_ready()
        while runs is None or served < runs:
            serve(session, twin_id, name, lambda spec: registry.build(local_spec(spec, fmu), session=session))
            served += 1
    finally:
        session.close()
    return served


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
        serve(session, args.twin_id, args.name, lambda spec: registry.build(local_spec(spec), session=session), run)
    finally:
        session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
