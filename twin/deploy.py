"""Placement: which participants run in the master's process and which in their own.

A Deployment owns what placement needs: the master's Zenoh session (opened
only when something runs outside), the host processes it starts, and the
choice of CAN bus. It turns participant specs into participants: built
in-process, or started in a host process and reached through a
RemoteParticipant.

The session is closed to strangers: the deployment makes credentials for the
run, its listener admits only them, its host processes get them on their
standard input (never on a command line others can read), and an external
client gets them in a file only the user can read (client_config). With the
user's own Zenoh configuration (config_file) that configuration decides
instead, for the master and its hosts alike: where it listens, or, when it
only connects (to a Zenoh router, `twin router`), that the master listens
nowhere and everything reaches it through the router.

A participant may also be hosted: served by a `twin host NAME` that someone
started elsewhere (another machine, joined through the router); the master
then starts nothing for it and waits for it to appear.
"""

from __future__ import annotations

import base64
import json
import sys
from pathlib import Path
from typing import Iterable

import can
import zenoh

from twin import registry
from twin.can.carried_bus import deliver, take
from twin.can.frames import FRAME, pack, unpack_all
from twin.errors import TwinError
from twin.participant import Participant, ParticipantSpec, Values
from twin.transport import protocol
from twin.transport.launcher import HostProcess
from twin.transport.remote import RemoteParticipant, new_run_id
from twin.transport.session import Credentials, Gate, endpoint, open_session, placement, write_private
from twin.transport.session import client_config as client_config_of

INIT_SECONDS = 60.0  # what building a participant and loading its models may take in its host process


class Deployment:
    """twin_id: the twin's id in key expressions. port: loopback TCP port of the master's session.
    remote: names of participants to run in their own process, which the deployment starts. hosted: names
    of participants served by hosts started elsewhere (`twin host`; needs config_file, since they cannot be
    handed the run's credentials). zenoh: open a session even if nothing is remote (for external participants
    and observers). config_file: the user's Zenoh configuration (None: the run's own credentials).
    client_config: where to write, mode 0600, the configuration an external client joins the run with."""

    def __init__(self, twin_id: str, port: int, remote: Iterable[str] = (), zenoh: bool = False,
                 step_timeout: float = 2.0, connect_timeout: float = 60.0, config_file: str | None = None,
                 client_config: str | Path | None = None, grace: float = 60.0, on_loss: str = "stop",
                 hosted: Iterable[str] = ()) -> None:
        self.twin_id, self.port = twin_id, port
        self.run_id, self.grace, self.on_loss = new_run_id(), grace, on_loss
        self.hosted = set(hosted)
        self.remote = set(remote) | self.hosted
        if self.hosted and config_file is None:
            raise TwinError(f"participant {', '.join(sorted(self.hosted))} hosted elsewhere needs a Zenoh "
                            f"configuration its host shares (--zenoh-config; twin keys DIR --router makes one)")
        self.step_timeout, self.connect_timeout = step_timeout, connect_timeout
        self.config_file = config_file
        # With the user's configuration the master listens where it says (a tls/ endpoint, say), if it says;
        # if it only connects (to a router), the master listens nowhere and is reached through the router.
        listen, self.router = placement(config_file, endpoint(port))
        self.endpoint = (listen or self.router)[0]
        self.session = self._gate = self.client_config = None
        if self.remote or zenoh:
            self._gate = None if config_file else Gate(Credentials.new())
            try:
                self.session = open_session(listen=listen, connect=self.router,
                                            gate=self._gate, config_file=config_file)
            except TwinError:
                if self._gate is not None:
                    self._gate.close()
                raise
            if client_config is not None and self._gate is not None:
                self.client_config = write_private(Path(client_config), json.dumps(
                    client_config_of([self.endpoint], self._gate.credentials), indent=2) + "\n")
        self._token = self.session.liveliness().declare_token(protocol.master_alive_key(twin_id)) \
            if self.session else None
        self.hosts: dict[str, HostProcess] = {}
        self._proxies: list[RemoteParticipant] = []

    def participant(self, spec: ParticipantSpec, safe: Values | None = None) -> Participant:
        if spec.name not in self.remote:
            return registry.build(spec, session=self.session)
        can_bus = spec.config.get("can", {})
        carried = can_bus.get("interface") == "local"  # its CAN frames ride in its step messages (CanCarrier)
        if carried:
            spec = ParticipantSpec(spec.kind, spec.name, {**spec.config, "can": {
                "interface": "carried", "channel": can_bus["channel"], "ignore_config": True}})
        death = lambda: None  # noqa: E731  (a host started elsewhere: only its liveliness tells)
        if spec.name not in self.hosted:
            host = self.hosts[spec.name] = HostProcess(spec.name, self.twin_id, self.endpoint, self.config_file,
                                                       self._gate.credentials if self._gate else None, self.run_id)
            death = host.death
        # Its init may itself wait connect_timeout for a service (a served policy), then build and load.
        proxy = RemoteParticipant(spec.name, self.session, self.twin_id, spec, safe, self.step_timeout,
                                  self.connect_timeout + INIT_SECONDS, self.run_id, self.grace, death,
                                  self.on_loss)
        self._proxies.append(proxy)
        return CanCarrier(proxy, can_bus["channel"], self.session) if carried else proxy

    def proxies(self) -> dict[str, RemoteParticipant]:
        """The participants in other processes, by name."""
        return {proxy.name: proxy for proxy in self._proxies}

    def lost(self) -> dict[str, str]:
        """Participants in other processes that were lost, and why."""
        return {proxy.name: proxy.lost for proxy in self._proxies if proxy.lost}

    def foreign_messages(self) -> dict[str, int]:
        """Replies that were not this run's participants', by the participant they claimed to answer for."""
        return {proxy.name: proxy.foreign_messages for proxy in self._proxies}

    def wait_until_ready(self) -> None:
        """Returns once every host process has its participant on the bus."""
        for proxy in self._proxies:
            if proxy.name in self.hosted:
                try:
                    proxy.wait_until_present(self.connect_timeout)
                except TwinError:
                    raise TwinError(f"participant '{proxy.name}' is hosted elsewhere but no host served it within "
                                    f"{self.connect_timeout:g} s: start twin host {proxy.name} --twin-id "
                                    f"{self.twin_id} --zenoh-config FILE where it runs") from None
                continue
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
        if self._gate is not None:
            self._gate.close()
        if self.client_config is not None:
            self.client_config.unlink(missing_ok=True)

    def __enter__(self) -> "Deployment":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def note(text: str) -> None:
    print(f"twin: {text}", file=sys.stderr, flush=True)


CARRIED = "can_carried"  # the input and output a carried participant's CAN frames ride in (base64)


class CanCarrier(Participant):
    """The master's end of the CAN bus of a participant in another process (twin.can.carried_bus): a node
    on the in-process channel whose frames (the other nodes', e.g. the world's encoder frames) go into the
    participant's next step query, and which sends on the channel the frames its reply brings back (the
    policy's torque commands). A frame also goes out on Zenoh as twin/<id>/can/<bus>, for anyone with the
    run's credentials who subscribes (read only: nothing from Zenoh reaches the bus).

    remote: the participant's proxy. channel: the in-process CAN channel (also the Zenoh key). session:
    the master's."""

    def __init__(self, remote: RemoteParticipant, channel: str, session: zenoh.Session) -> None:
        self.remote, self.name = remote, remote.name
        self._port = can.Bus(interface="local", channel=channel)
        self._tap = session.declare_publisher(channel, encoding=zenoh.Encoding.APPLICATION_OCTET_STREAM,
                                              express=True)

    @property
    def skips_stale_steps(self) -> bool:
        return self.remote.skips_stale_steps

    def _outgoing(self) -> str:
        frames = []
        while (message := self._port.recv(timeout=0.0)) is not None:
            frames.append(pack(message))
        self._watch(frames)
        return base64.b64encode(b"".join(frames)).decode("ascii")

    def _incoming(self, outputs: Values) -> Values:
        carried = outputs.pop(CARRIED, "")
        if carried:
            data = base64.b64decode(carried, validate=True)
            for message in unpack_all(data):
                self._port.send(message)
            self._watch([data[i:i + FRAME.size] for i in range(0, len(data), FRAME.size)])
        return outputs

    def _watch(self, frames: list[bytes]) -> None:
        if frames and self._tap.matching_status.matching:
            for frame in frames:
                self._tap.put(frame)

    def initialize(self, clock) -> Values:
        return self._incoming(dict(self.remote.initialize(clock)))

    def step(self, tick: int, inputs: Values) -> Values:
        return self._incoming(dict(self.remote.step(tick, {**inputs, CARRIED: self._outgoing()})))

    def safe_outputs(self, last: Values) -> Values:
        return self.remote.safe_outputs(last)

    def terminate(self) -> dict:
        try:
            return self.remote.terminate()
        finally:
            self._port.shutdown()
            self._tap.undeclare()


class CarriedCan(Participant):
    """A participant's own end of a carried CAN bus, in its host process: hands the step query's frames to
    its bus before it steps, and puts the frames it sent into its outputs."""

    def __init__(self, inner: Participant, channel: str) -> None:
        self.inner, self.name, self.channel = inner, inner.name, channel

    @property
    def skips_stale_steps(self) -> bool:
        return self.inner.skips_stale_steps

    def _with_frames(self, outputs: Values) -> Values:
        sent = take(self.channel)
        return {**outputs, CARRIED: base64.b64encode(sent).decode("ascii")} if sent else outputs

    def initialize(self, clock) -> Values:
        return self._with_frames(self.inner.initialize(clock))

    def step(self, tick: int, inputs: Values) -> Values:
        inputs = dict(inputs)
        carried = inputs.pop(CARRIED, "")
        if carried:
            deliver(self.channel, base64.b64decode(carried, validate=True))
        return self._with_frames(self.inner.step(tick, inputs))

    def safe_outputs(self, last: Values) -> Values:
        return self.inner.safe_outputs(last)

    def terminate(self) -> dict:
        return self.inner.terminate()


def carried(participant: Participant, spec: ParticipantSpec) -> Participant:
    """The participant, with its end of a carried CAN bus where its spec's bus is one (in a host process)."""
    can_bus = spec.config.get("can", {})
    return CarriedCan(participant, can_bus["channel"]) if can_bus.get("interface") == "carried" else participant
