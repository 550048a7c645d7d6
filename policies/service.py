"""The policy service, `twin policy serve DIR`: one trained agent answering any number of twins over Zenoh.

Protocol (JSON, like the participant protocol, docs/protocol.md):

    twin/policy/<name>/act     query: a twin's observations since its last query, and a decision to make
    twin/policy/<name>/alive   liveliness token of the service

    act     client (an id unique to one run), seed (the run's seed), tick, first (the index in the run
            of the first observation sent), observations (the observation vectors of every tick since
            the last answered query, oldest first)
    action  action (the agent's action, a list), tick

Only twins that have the service's credentials reach it: `twin policy serve`
makes them once per service name and keeps them, with the endpoint, in a
Zenoh client configuration only the user can read (mode 0600,
service_config(NAME) unless told otherwise); ServedPolicy joins with that
file, so a restarted service is found again and a stranger is refused at the
handshake. With --zenoh-config the user's own configuration decides instead.

The service keeps one context (belief, deviation signal) per client; a
client it does not know yet (a new run, or one that was running when the
service restarted) gets a fresh one. Queries that arrive within the
batching window are answered with one forward pass (policies.agents.
common.inference keeps that bit-identical to answering each alone).

On the twin's side, ServedPolicy (`--policy service:NAME`) sends the
queries; when the service does not answer within the step timeout, the
robot gets the controller's safe action
(zero torque, stop, wait), a warning says so, and the misses are counted
(`policy_service_misses` in the run summary) until the service answers again.
"""

from __future__ import annotations

import json
import logging
import queue
import threading
import time
import uuid
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np
import zenoh

from policies.agents.common.inference import BATCH, act
from policies.agents.info import AgentInfo
from policies.agents.store import agent_context, belief_file, load_model
from policies.belief.model import IntentBelief
from twin import scenarios
from twin.errors import TwinError
from twin.fmu.build import cache_dir
from twin.policy.controller import Controller
from twin.policy.core import Observation, Policy
from twin.policy.factory import PolicyRequest
from twin.transport import protocol
from twin.transport.schema import message_schema
from twin.transport.session import POLICY_SERVICE_ENDPOINT as DEFAULT_ENDPOINT
from twin.transport.session import (
    Credentials,
    Gate,
    client_config,
    configured_endpoints,
    open_session,
    read_client_config,
    write_private,
)

log = logging.getLogger(__name__)
MAX_PENDING = 1000  # observations a client keeps for the service while it is away


# What a recording attaches to the exchanges' channels: the protocol's own schemas (twin protocol schema).
QUERY_SCHEMA, REPLY_SCHEMA = message_schema("act"), message_schema("action")


def service_config(name: str) -> Path:
    """Where the service `name` keeps the Zenoh configuration its twins join with."""
    return cache_dir() / "services" / name / "zenoh-client.json5"


def act_key(name: str) -> str:
    return f"twin/policy/{name}/act"


def alive_key(name: str) -> str:
    return f"twin/policy/{name}/alive"


class PolicyServer:
    """folder: the trained agent. name: the service's name in keys. listen: its Zenoh endpoint (None:
    DEFAULT_ENDPOINT, or nowhere if zenoh_config only connects, to a router). window: seconds to wait, after
    a query, for other twins' queries of the same tick. config: where its twins' Zenoh configuration is kept
    (default service_config(name)). zenoh_config: the user's own Zenoh configuration, in place of the
    service's credentials."""

    def __init__(self, folder: Path, name: str | None = None, listen: str | None = None,
                 window: float = 0.002, config: Path | None = None, zenoh_config: str | None = None) -> None:
        self.folder = Path(folder)
        self.info = AgentInfo.load(self.folder)
        self.name = name or self.folder.name
        if not self.name.replace("-", "").replace("_", "").isalnum() or not self.name.isascii():
            raise TwinError(f"a policy service's name is letters, digits, - and _ ('{self.name}' is not; "
                            f"give one with --name)")
        scenario = scenarios.get(self.info.scenario)
        self.config = scenario.configure(self.folder / "config.toml")
        file = belief_file(self.folder, self.info)
        self.belief = IntentBelief.load(file, self.config) if file else None
        space = agent_context(self.folder, self.info, self.config, self.belief).space
        self.model = load_model(self.folder, self.info, space=space)
        self.window = window
        self.contexts: dict[str, Any] = {}
        self._seen: dict[str, int] = {}
        self.observation_size = scenario.observation.SIZE
        self.served = self.batches = self.rejected = 0
        self._queries: queue.Queue = queue.Queue()
        # With a configuration that only connects (to a router) and no --listen, it listens nowhere.
        through = [] if listen or zenoh_config is None or configured_endpoints(zenoh_config) \
            else configured_endpoints(zenoh_config, "connect")
        listening = [] if through else [listen or DEFAULT_ENDPOINT]
        self.endpoint, self.through_router = (listening or through)[0], bool(through)
        self.client_config, self._gate = None, None
        if zenoh_config is None:
            self.client_config = Path(config or service_config(self.name))
            self._gate = Gate(self._credentials())
        try:
            self.session = open_session(listen=listening, connect=through, gate=self._gate, config_file=zenoh_config)
        except TwinError:
            if self._gate is not None:
                self._gate.close()
            raise
        self._queryable = self.session.declare_queryable(act_key(self.name), self._queries.put)
        self._token = self.session.liveliness().declare_token(alive_key(self.name))

    def _credentials(self) -> Credentials:
        """The service's credentials: those of its configuration file if it has one (so twins find a
        restarted service again), else new ones, written there for its twins."""
        if self.client_config.is_file():
            _, credentials = read_client_config(self.client_config)
        else:
            credentials = Credentials.new()
        write_private(self.client_config, json.dumps(client_config([self.endpoint], credentials), indent=2) + "\n")
        return credentials

    def _context(self, client: str, seed: int):
        """The client's context and how many of its observations it has had."""
        context = self.contexts.get(client)
        if context is None:
            belief = self.belief.copy() if self.belief else None
            context = agent_context(self.folder, self.info, self.config, belief)
            context.reset(seed)
            self.contexts[client] = context
            self._seen[client] = 0
            log.info("policy service %s: new twin %s", self.name, client)
        return context, self._seen[client]

    def serve(self, stop: threading.Event | None = None, until: float | None = None) -> None:
        """Answers queries until `stop` is set or `until` (a time.monotonic()) passes."""
        stop = stop or threading.Event()
        while not stop.is_set() and (until is None or time.monotonic() < until):
            try:
                first = self._queries.get(timeout=0.1)
            except queue.Empty:
                continue
            batch, deadline = [first], time.monotonic() + self.window
            while len(batch) < BATCH and (left := deadline - time.monotonic()) > 0:
                try:
                    batch.append(self._queries.get(timeout=left))
                except queue.Empty:
                    break
            self._answer(batch)

    def _answer(self, queries) -> None:
        """One forward pass for every well-formed query of the batch, whatever tick each twin is at."""
        batch = []
        for query in queries:
            try:
                batch.append((query, *self._read(query)))
            except (protocol.ProtocolError, KeyError, TypeError, ValueError) as error:
                self.rejected += 1
                log.warning("policy service %s: rejected a query: %s", self.name, error)
                query.reply_err(protocol.encode("error", message=str(error)))
                query.drop()
        if not batch:
            return
        observations = []
        for _, client, seed, tick, first, vectors in batch:
            context, seen = self._context(client, seed)
            # Observations the service has had already (a query retried after a timeout) count once.
            for vector in vectors[max(0, seen - first):]:
                context.observe(Observation(tick, vector, np.zeros(0), np.zeros(0)))
            self._seen[client] = max(seen, first + len(vectors))
            observations.append(context.observation())
        actions = act(self.model, observations)
        for (_, client, seed, _, _, _), action in zip(batch, actions):
            self._context(client, seed)[0].acted(action)
        # Counted before the replies go out: a stop (SIGTERM) can land between a reply and the next line,
        # and a twin that has its answer must find it in the service's count.
        self.batches += 1
        self.served += len(batch)
        for (query, _, _, tick, _, _), action in zip(batch, actions):
            query.reply(query.key_expr, protocol.encode("action", tick=tick, action=np.ravel(action).tolist()),
                        encoding=protocol.ENCODING)
            query.drop()

    def _read(self, query) -> tuple[str, int, int, int, list[np.ndarray]]:
        message = protocol.decode(query.payload.to_bytes() if query.payload else None, "act")
        client, seed, tick = str(message["client"]), int(message["seed"]), int(message["tick"])
        first = int(message.get("first", 0))
        vectors = [np.asarray(v, dtype=np.float64) for v in message["observations"]]
        if not vectors:
            raise protocol.ProtocolError("an act message needs at least one observation")
        for vector in vectors:
            if vector.shape != (self.observation_size,):
                raise protocol.ProtocolError(f"a {self.info.scenario} observation has {self.observation_size} "
                                             f"numbers, got shape {vector.shape}")
        return client, seed, tick, first, vectors

    def close(self) -> None:
        self._token.undeclare()
        self._queryable.undeclare()
        self.session.close()
        if self._gate is not None:
            self._gate.close()


class ServedPolicy(Policy):
    """The twin's end of a policy service. name: the service's. controller: the run's (it turns the agent's
    actions into decisions). config: the service's Zenoh client configuration (default service_config(name)),
    or zenoh_config: the user's own. endpoint: where the service is, if not where the configuration says.
    timeout: seconds to wait for an answer before the safe action applies. connect_timeout: seconds to wait
    for the service at the start of a run. A recording (twin.policy.tap) gets its queries and the replies
    (exchanges)."""

    exchanges = {"service/query": QUERY_SCHEMA, "service/reply": REPLY_SCHEMA}

    def __init__(self, name: str, controller: Controller, config: Path | None = None, endpoint: str | None = None,
                 zenoh_config: str | None = None, timeout: float = 1.0, connect_timeout: float = 60.0) -> None:
        self.name, self.timeout, self.connect_timeout = name, timeout, connect_timeout
        self.controller = controller
        self.config = None if zenoh_config else Path(config or service_config(name))
        self.endpoint, self.zenoh_config = endpoint, zenoh_config
        self.session = self._liveliness = None
        self.client = uuid.uuid4().hex
        self.misses = self.dropped = 0
        self._away = False
        self._pending: deque = deque(maxlen=MAX_PENDING)
        self._observed = 0  # observations of the run so far; the pending ones are the last of them
        self._seed = 0
        # Presence from the service's liveliness token: while it is gone the safe action applies at once,
        # instead of after a timeout on every tick.
        self._present = threading.Event()

    @classmethod
    def make(cls, argument: str, request: PolicyRequest) -> "ServedPolicy":
        """The `twin.policies` factory of `--policy service:NAME`."""
        o = request.options
        config = o.get("service_config")
        # Half the master's step timeout: an answer that comes late still leaves time to apply the safe action.
        return cls(argument, request.controller, Path(config) if config else None, o.get("service_endpoint"),
                   o.get("zenoh_config"), o.get("step_timeout", 2.0) / 2, o.get("connect_timeout", 60.0))

    def _on_liveliness(self, sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.PUT:
            self._present.set()
        else:
            self._present.clear()

    def _missing(self) -> TwinError:
        where = f" at {self.endpoint}" if self.endpoint else ""
        return TwinError(f"no policy service '{self.name}'{where} within {self.connect_timeout:g} s "
                         f"(start it with twin policy serve DIR --name {self.name})")

    def _connect(self) -> None:
        """Joins the service's session with its credentials (waiting for a service that has not yet made them)."""
        credentials, deadline = None, time.monotonic() + self.connect_timeout
        if self.config is not None:
            while not self.config.is_file():
                if time.monotonic() > deadline:
                    raise self._missing()
                time.sleep(0.1)
            endpoints, credentials = read_client_config(self.config)
            self.endpoint = self.endpoint or endpoints[0]
        # With the user's configuration and no endpoint given: through the router it connects to, if it does.
        router = configured_endpoints(self.zenoh_config, "connect") if self.zenoh_config and not self.endpoint else []
        self.endpoint = self.endpoint or (router[0] if router else DEFAULT_ENDPOINT)
        self.session = open_session(connect=[self.endpoint], credentials=credentials, config_file=self.zenoh_config)
        self._liveliness = self.session.liveliness().declare_subscriber(alive_key(self.name), self._on_liveliness,
                                                                        history=True)

    def reset(self, seed: int) -> None:
        self._seed = seed
        self._pending.clear()
        self._observed = 0
        started = time.monotonic()
        if self.session is None:
            self._connect()
        if not self._present.wait(max(0.0, self.connect_timeout - (time.monotonic() - started))):
            raise self._missing()

    def observe(self, observation: Observation) -> None:
        if len(self._pending) == MAX_PENDING:
            self.dropped += 1
        self._pending.append([float(x) for x in np.ravel(observation.vector)])
        self._observed += 1

    def act(self, observation: Observation):
        action = self._ask(observation.tick)
        if action is None:
            self.misses += 1
            if not self._away:
                self._away = True
                log.warning("policy service '%s' at %s is not answering (tick %d): the robot gets the safe "
                            "action until it is back", self.name, self.endpoint, observation.tick)
            return self.controller.from_action(self.controller.safe_action)
        if self._away:
            self._away = False
            log.warning("policy service '%s' answers again (tick %d)", self.name, observation.tick)
        return self.controller.from_action(np.asarray(action))

    def _ask(self, tick: int):
        if not self._present.is_set():
            return None
        payload = protocol.encode("act", client=self.client, seed=self._seed, tick=tick,
                                  first=self._observed - len(self._pending), observations=list(self._pending))
        exchanged = self.exchanged
        if exchanged is not None:
            exchanged.append(("service/query", payload))
        try:
            replies = self.session.get(act_key(self.name), payload=payload, encoding=protocol.ENCODING,
                                       timeout=self.timeout)
            for reply in replies:
                if reply.ok is None:
                    text = reply.err.payload.to_bytes().decode("utf-8", "replace")
                    if text == "Timeout":
                        return None
                    raise TwinError(f"policy service '{self.name}' refused tick {tick}: {text}")
                answer = reply.ok.payload.to_bytes()
                message = protocol.decode(answer, "action")
                if exchanged is not None:
                    exchanged.append(("service/reply", answer))
                self._pending.clear()
                return message["action"]
        except zenoh.ZError:
            return None
        return None  # no service there at all

    def report(self) -> dict[str, Any]:
        return {"service_misses": self.misses, "service_observations_dropped": self.dropped}

    def close(self) -> None:
        if self.session is not None:
            self._liveliness.undeclare()
            self.session.close()
