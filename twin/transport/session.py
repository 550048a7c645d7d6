"""Zenoh sessions as twin opens them: peer mode, loopback TCP only, no multicast scouting, and closed to
strangers.

Every session a run opens carries the run's credentials (Credentials: a Zenoh user and a password made for
the run): the master's listener admits only peers that present them, so a process that does not have them
(another user's, or another run's) is refused at the handshake and gets no message in or out. A user who
runs twin across hosts brings their own Zenoh configuration instead (`--zenoh-config FILE`: TLS, user and
password, access control, as Zenoh documents them); twin then adds only its endpoints.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import socket
import tempfile
from dataclasses import dataclass
from pathlib import Path

import zenoh

from twin.errors import TwinError

LOOPBACK = "127.0.0.1"
USER = "twin"


def endpoint(port: int, host: str = LOOPBACK) -> str:
    return f"tcp/{host}:{port}"


# Where `twin policy serve` listens unless told otherwise.
POLICY_SERVICE_ENDPOINT = "tcp/127.0.0.1:7460"


def free_port(host: str = LOOPBACK) -> int:
    """A TCP port nobody listens on right now (for tests and child processes)."""
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]


@dataclass(frozen=True)
class Credentials:
    """A Zenoh user and password; new() makes a fresh password no other run shares."""

    user: str
    password: str

    @classmethod
    def new(cls) -> "Credentials":
        return cls(USER, secrets.token_urlsafe(32))

    def to_json(self) -> dict[str, str]:
        return {"user": self.user, "password": self.password}

    @classmethod
    def from_json(cls, data: dict) -> "Credentials":
        try:
            return cls(str(data["user"]), str(data["password"]))
        except (KeyError, TypeError):
            raise TwinError("credentials need a 'user' and a 'password'") from None


class Gate:
    """What a listening session admits: the dictionary of Zenoh's user-password authentication, in a private
    folder of its own (mode 0700, the file 0600) that close() removes."""

    def __init__(self, credentials: Credentials) -> None:
        self.credentials = credentials
        self._folder = Path(tempfile.mkdtemp(prefix="twin-gate-"))
        self.dictionary = self._folder / "credentials.txt"
        write_private(self.dictionary, f"{credentials.user}:{credentials.password}\n")

    def close(self) -> None:
        shutil.rmtree(self._folder, ignore_errors=True)


def write_private(path: Path, text: str) -> Path:
    """Writes a file only its owner can read (created 0600, never readable by others in between), whole or not
    at all: it is written beside the path and renamed into place, so a client waiting for its configuration
    never reads it half-written."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    descriptor, partial = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    try:
        os.fchmod(descriptor, 0o600)  # mkstemp's own mode, said again: the secret goes in only after
        with os.fdopen(descriptor, "w") as file:
            file.write(text)
        os.replace(partial, path)
    except BaseException:
        Path(partial).unlink(missing_ok=True)
        raise
    return path


def client_config(connect: list[str], credentials: Credentials) -> dict:
    """The Zenoh configuration (JSON5, here JSON) a client needs to join a session: where, and who it is."""
    return {"mode": "peer", "connect": {"endpoints": list(connect)},
            "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
            "transport": {"auth": {"usrpwd": credentials.to_json()}}}


def read_client_config(path: str | Path) -> tuple[list[str], Credentials]:
    """The endpoints and credentials of a client configuration written by twin (client_config)."""
    try:
        data = json.loads(Path(path).read_text())
        return list(data["connect"]["endpoints"]), Credentials.from_json(data["transport"]["auth"]["usrpwd"])
    except FileNotFoundError:
        raise TwinError(f"no Zenoh client configuration at {path}") from None
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as error:
        raise TwinError(f"{path} is not a Zenoh client configuration written by twin ({error})") from None


def read_config(config_file: str | Path) -> zenoh.Config:
    try:
        return zenoh.Config.from_file(str(config_file))
    except (zenoh.ZError, OSError, ValueError) as error:
        raise TwinError(f"cannot read the Zenoh configuration {config_file}: {error}") from None


def _mode(config: zenoh.Config) -> str:
    return json.loads(config.get_json("mode")) or "peer"


def configured_mode(config_file: str | Path) -> str:
    """The Zenoh mode a configuration file sets: "peer" (also Zenoh's default), "client" (through a router) or
    "router"."""
    return _mode(read_config(config_file))


def configured_endpoints(config_file: str | Path, which: str = "listen") -> list[str]:
    """The endpoints a Zenoh configuration file says to listen on (which="listen") or to connect to
    ("connect"); [] where it leaves Zenoh's default (for listening that would be every address: twin then
    listens on loopback, unless the file connects somewhere)."""
    config = read_config(config_file)
    configured = config.get_json(f"{which}/endpoints")
    if configured == zenoh.Config().get_json(f"{which}/endpoints"):
        return []
    endpoints = json.loads(configured)
    if isinstance(endpoints, dict):  # per mode
        endpoints = endpoints.get(_mode(config), [])
    return [str(e) for e in endpoints]


def placement(config_file: str | Path | None, default: str) -> tuple[list[str], list[str]]:
    """(listen, connect) of a twin process that listens on `default` unless the user's Zenoh configuration
    says otherwise: where the file says to listen; nowhere if it only connects (to a router: everything then
    reaches the process through the router); else on `default`."""
    if config_file is None:
        return [default], []
    listen = configured_endpoints(config_file)
    if listen:
        return listen, []
    connect = configured_endpoints(config_file, "connect")
    return ([], connect) if connect else ([default], [])


def open_session(listen: list[str] = (), connect: list[str] = (), credentials: Credentials | None = None,
                 gate: Gate | None = None, config_file: str | Path | None = None) -> zenoh.Session:
    """Opens a peer session that listens and connects only where told.

    credentials: who this session is (presented to the peers it connects to). gate: whom a listening session
    admits (its credentials too). config_file: the user's own Zenoh configuration, which then decides
    security; twin adds its endpoints. Multicast and gossip scouting are off: peers find each other through
    the explicit endpoints, so nothing leaves loopback unless an endpoint says so.
    """
    if config_file is not None:
        config = read_config(config_file)
    else:
        config = zenoh.Config()
        config.insert_json5("mode", '"peer"')
        config.insert_json5("scouting/multicast/enabled", "false")
        config.insert_json5("scouting/gossip/enabled", "false")
        credentials = gate.credentials if gate is not None else credentials
        if credentials is not None:
            auth = {**credentials.to_json(), **({"dictionary_file": str(gate.dictionary)} if gate else {})}
            config.insert_json5("transport/auth/usrpwd", json.dumps(auth))
    try:
        # A session that only connects never listens, whatever a shared file says; without a file, nothing
        # listens that was not asked for (Zenoh's default would be every address).
        if listen or connect or config_file is None:
            config.insert_json5("listen/endpoints", json.dumps(list(listen)))
        if connect:
            config.insert_json5("connect/endpoints", json.dumps(list(connect)))
        return zenoh.open(config)
    except zenoh.ZError as error:
        text = str(error)
        if "Address already in use" in text:
            where = ", ".join(listen)
            raise TwinError(f"Zenoh endpoint {where} is already in use; choose another port (--zenoh-port)") from None
        raise TwinError(f"cannot open a Zenoh session: {text.split(' at ')[0]}") from None
