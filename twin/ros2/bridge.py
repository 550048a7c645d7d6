"""The ROS 2 bridge: the twin's external policy on one side, a ROS 2 node on rmw_zenoh on the other.

    twin run hallway --policy external --zenoh-port 7448 --client-config twin.json5
    twin ros2 bridge hallway --client-config twin.json5      # the ROS side: rmw_zenoh's router on 7447

Two Zenoh sessions, on purpose: the twin's is closed to strangers (the run's credentials, from the client
configuration the twin wrote, docs/protocol.md) and carries only twin/** keys; the ROS side's is open to the
ROS graph the way rmw_zenoh's own sessions are, and carries only ROS keys. Nothing of one reaches the other
except through the bridge.

Each step the master sends, the bridge publishes the step's state on the ROS topics and replies at once with
the latest command it has: commands are sampled per step, whenever the ROS nodes sent them, and the twin
never waits for ROS (so no policy timeouts however slow the ROS side). What a scenario publishes and accepts
is its Mapping (the hallway's: twin.scenarios.hallway.ros2).
"""

from __future__ import annotations

import json
import struct
import threading
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, ClassVar

import zenoh

from twin.clock import Clock
from twin.errors import TwinError
from twin.participant import Participant, ParticipantSpec, Values
from twin.ros2.messages import Message, MessageType
from twin.ros2.rmw_zenoh import Node, Publisher, open_ros_session, zenoh_message
from twin.transport.remote import serve

PARTICIPANT = "policy"  # the name `twin run --policy external` waits for


class Mapping(ABC):
    """A scenario's ROS 2 face: the topics it publishes and takes, and how they become the twin's decisions.

    The bridge calls receive() from the ROS side's threads and decision() from the twin's, never at once (it
    holds one lock around both), so a mapping needs no locking of its own.
    """

    scenario: ClassVar[str]
    publications: ClassVar[dict[str, MessageType]]  # topic -> type, in publishing order
    subscriptions: ClassVar[dict[str, MessageType]]

    def start(self, description: dict[str, Any]) -> None:
        """The init's config (docs/protocol.md, "Being the policy"); TwinError if it is not this scenario's."""
        if description.get("scenario") != self.scenario:
            raise TwinError(f"this bridge speaks the {self.scenario} scenario; the twin runs "
                            f"{description.get('scenario')!r} (start the bridge with that scenario)")

    @abstractmethod
    def state(self, tick: int, time_ns: int, inputs: Values) -> dict[str, Message]:
        """The messages of step `tick` at simulated time `time_ns`, by topic."""

    @abstractmethod
    def receive(self, topic: str, message: Message) -> None:
        """A message from ROS; ValueError refuses it (counted, with the reason)."""

    @abstractmethod
    def decision(self) -> Values:
        """The step's outputs, from the commands received so far."""

    def report(self) -> dict[str, Any]:
        return {}

    def summary_lines(self) -> list[str]:
        """What the bridge prints about the commands, when the episode is over."""
        return []


class BridgeParticipant(Participant):
    """The bridge as the twin's policy participant: each step publishes the state and answers with a decision."""

    skips_stale_steps = True  # a policy: having fallen behind, it answers the newest step only

    def __init__(self, mapping: Mapping, spec: ParticipantSpec, publishers: dict[str, Publisher],
                 lock: threading.Lock) -> None:
        self.name, self.mapping, self.spec, self.publishers, self._lock = spec.name, mapping, spec, publishers, lock
        self.steps = 0
        self.failure: str | None = None  # why it could not serve the run, once that happened
        self._clock: Clock | None = None

    def initialize(self, clock: Clock) -> Values:
        self._clock = clock
        try:
            self.mapping.start(self.spec.config)
        except TwinError as error:
            self.failure = str(error)  # serve answers the master with it; the bridge then stops with it too
            raise
        return {}

    def step(self, tick: int, inputs: Values) -> Values:
        try:
            messages = self.mapping.state(tick, tick * self._clock.step_ns, inputs)
            now = time.time_ns()  # rmw_zenoh's source timestamp: the sender's system time
            for topic, message in messages.items():
                self.publishers[topic].publish(message, now)
        except (KeyError, TypeError, ValueError, IndexError, OverflowError, struct.error) as error:
            # Inputs of another shape than the scenario's (a twin of another version): say so and stop.
            self.failure = f"step {tick}: inputs the {self.mapping.scenario} bridge cannot translate ({error!r})"
            raise TwinError(self.failure) from None
        with self._lock:
            decision = self.mapping.decision()
        self.steps += 1
        return decision

    def terminate(self) -> dict[str, Any]:
        with self._lock:
            return {"steps": self.steps, **self.mapping.report()}


@dataclass
class RosSide:
    """Where the ROS side's session listens and connects, or the user's own Zenoh configuration for it."""

    listen: list[str] = field(default_factory=list)
    connect: list[str] = field(default_factory=list)
    config_file: str | None = None

    def describe(self) -> str:
        if self.config_file:
            return f"from the Zenoh configuration {self.config_file}"
        return (f"listens on {', '.join(self.listen) or 'nothing'}, "
                f"connects to {', '.join(self.connect) or 'nothing'}")


def _wait_for(path: Path, timeout: float) -> None:
    """The twin writes its client configuration once it listens: a bridge started with it waits (bounded)."""
    deadline = time.monotonic() + timeout
    while not path.exists():
        if time.monotonic() >= deadline:
            raise TwinError(f"no Zenoh client configuration at {path} after {timeout:g} s (is `twin run SCENARIO "
                            f"--policy external --client-config {path}` running?)")
        time.sleep(0.1)


def open_twin_session(client_config: Path) -> tuple[zenoh.Session, list[str]]:
    """The twin side's session from the configuration the twin wrote (or `twin keys`' client.json5), and the
    endpoints it connects to. It listens nowhere: it only joins the twin."""
    try:
        config = zenoh.Config.from_file(str(client_config))
        endpoints = json.loads(config.get_json("connect/endpoints") or "[]")
        config.insert_json5("listen/endpoints", "[]")
        return zenoh.open(config), [str(e) for e in endpoints] if isinstance(endpoints, list) else []
    except (zenoh.ZError, OSError, ValueError) as error:
        raise TwinError(f"{client_config} is not a Zenoh client configuration: {zenoh_message(error)}") from None


@dataclass
class BridgeResult:
    steps: int
    report: dict[str, Any]
    lines: list[str] = field(default_factory=list)  # the mapping's summary lines


def run_bridge(mapping: Mapping, client_config: str | Path, ros: RosSide, domain: int = 0,
               node_name: str = "twin_bridge", namespace: str = "/", twin_id: str = "0", wait: float = 60.0,
               ready: Callable[[Node], None] = lambda node: None) -> BridgeResult:
    """Bridges one run: brings up the ROS node, joins the twin as its policy, serves both until the episode ends.

    wait: seconds for the client configuration to appear and then for the twin's init. ready(node): called
    once the ROS node is up, before the twin is joined.
    """
    client_config = Path(client_config).expanduser()
    lock = threading.Lock()
    # The ROS side first: ROS nodes see the bridge in their graph (and subscribe) before the twin starts.
    ros_session = open_ros_session(ros.listen, ros.connect, ros.config_file)
    try:
        node = Node(ros_session, node_name, namespace, domain)
        try:
            publishers = {topic: node.publisher(topic, message_type) for topic, message_type in
                          mapping.publications.items()}
            for topic, message_type in mapping.subscriptions.items():
                node.subscription(topic, message_type, _taker(mapping, topic, lock))
            ready(node)
            _wait_for(client_config, wait)
            twin, twin_endpoints = open_twin_session(client_config)
            try:
                clash = sorted(set(twin_endpoints) & set(ros.connect))
                if clash and ros.config_file is None:
                    raise TwinError(f"the ROS side connects to the twin's own endpoint {clash[0]}; give the twin "
                                    f"another port (twin run ... --zenoh-port 7448) or the ROS side another "
                                    f"router (--ros-connect)")
                steps = _serve(mapping, twin, twin_id, publishers, lock, wait)
            finally:
                twin.close()
            with lock:
                report = {"steps": steps, **node.report(), **mapping.report()}
                return BridgeResult(steps, report, mapping.summary_lines())
        finally:
            node.close()
    finally:
        ros_session.close()


def _taker(mapping: Mapping, topic: str, lock: threading.Lock) -> Callable[[Message], None]:
    def take(message: Message) -> None:
        with lock:
            mapping.receive(topic, message)
    return take


def _serve(mapping: Mapping, twin: zenoh.Session, twin_id: str, publishers: dict[str, Publisher],
           lock: threading.Lock, wait: float) -> int:
    """Answers the twin as its policy until the episode ends; the steps bridged."""
    bridged: list[BridgeParticipant] = []

    def build(spec: ParticipantSpec) -> Participant:
        bridged.append(BridgeParticipant(mapping, spec, publishers, lock))
        return bridged[-1]

    failure = lambda: bridged[-1].failure if bridged else None  # noqa: E731
    # Stops at once when it could not serve (the master was told, and ends the run), not after the master's
    # grace.
    serve(twin, twin_id, PARTICIPANT, build, wait_for_init=wait, stop=lambda: failure() is not None)
    if failure():
        raise TwinError(failure())
    return bridged[-1].steps if bridged else 0
