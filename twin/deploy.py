"""Placement: which participants run in the master's process and which in their own.

A Deployment owns what placement needs: the master's Zenoh session (opened
only when something runs outside), the host processes it starts, and the
choice of CAN bus. It turns participant specs into participants: built
in-process, or started in a host process and reached through a
RemoteParticipant.
"""

from __future__ import annotations

import sys
from typing import Iterable

from twin import registry
from twin.errors import TwinError
from twin.participant import Participant, ParticipantSpec, Values
from twin.transport import protocol
from twin.transport.launcher import HostProcess
from twin.transport.remote import RemoteParticipant
from twin.transport.session import endpoint, open_session

INIT_SECONDS = 60.0  # what building a participant and loading its models may take in its host process


class Deployment:
    """twin_id: the twin's id in key expressions. port: loopback TCP port of the master's session.
    remote: names of participants to run in their own process. zenoh: open a session even if
    nothing is remote (for external participants and observers)."""

    def __init__(self, twin_id: str, port: int, remote: Iterable[str] = (), zenoh: bool = False,
                 step_timeout: float = 2.0, connect_timeout: float = 60.0) -> None:
        self.twin_id, self.port = twin_id, port
        self.remote = set(remote)
        self.step_timeout, self.connect_timeout = step_timeout, connect_timeout
        self.endpoint = endpoint(port)
        self.session = open_session(listen=[self.endpoint]) if (self.remote or zenoh) else None
        self._token = self.session.liveliness().declare_token(protocol.master_alive_key(twin_id)) \
            if self.session else None
        self.hosts: dict[str, HostProcess] = {}
        self._proxies: list[RemoteParticipant] = []

    def participant(self, spec: ParticipantSpec, safe: Values | None = None) -> Participant:
        if spec.name not in self.remote:
            return registry.build(spec, session=self.session)
        self.hosts[spec.name] = HostProcess(spec.name, self.twin_id, self.endpoint)
        # Its init may itself wait connect_timeout for a service (a served policy), then build and load.
        proxy = RemoteParticipant(spec.name, self.session, self.twin_id, spec, safe, self.step_timeout,
                                  self.connect_timeout + INIT_SECONDS)
        self._proxies.append(proxy)
        return proxy

    def wait_until_ready(self) -> None:
        """Returns once every host process has its participant on the bus."""
        for proxy in self._proxies:
            host = self.hosts[proxy.name]
            try:
                proxy.wait_until_present(self.connect_timeout, host.running)
            except TwinError:
                if not host.running():
                    raise TwinError(f"the process for participant '{proxy.name}' exited: {host.last_error()}") from None
                raise

    def close(self) -> None:
        for host in self.hosts.values():
            host.stop()
        if self._token is not None:
            self._token.undeclare()
        if self.session is not None:
            self.session.close()
            self.session = None

    def __enter__(self) -> "Deployment":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def note(text: str) -> None:
    print(f"twin: {text}", file=sys.stderr, flush=True)
