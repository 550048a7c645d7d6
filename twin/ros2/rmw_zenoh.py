"""rmw_zenoh's conventions, so that a ROS 2 node on `RMW_IMPLEMENTATION=rmw_zenoh_cpp` sees a node of ours.

Followed from ros2/rmw_zenoh, the zenoh 1.x generation (rmw_zenoh_cpp 0.2.x for Jazzy, 0.2.5 of 2025-06-18,
and the same code on rolling): docs/design.md at 2feea92b2e423b74ae2a4c0171c56ac851db45af ("Topic and
Service name mapping", "Graph Cache", "Publishers"), src/detail/liveliness_utils.cpp at
3411fdec149fe0c932f24d4d79ef908eb81d7482 (TopicInfo, Entity, qos_to_keyexpr, mangle_name),
attachment_helpers.cpp at 534747dca92adf15e1b1b975123037ca278db5ba, rmw_publisher_data.cpp at
3e19ec730c529035a648aec80c0ae0a056943b8c, rmw_subscription_data.cpp at
a72659a6a65404a4ed43b7f41a6fc514d737e602 and qos.cpp at 1322545421bb9f937c9e91bb0d1edceb2d52186f.
(The older rmw_zenoh of zenoh 0.11, before 0.2.0, keyed its attachment by name: not this.)

- Data: a topic is the key `<domain>/<fully qualified name without its outer slashes>/<DDS type
  name>/<RIHS01 type hash>`, e.g. 0/joint_states/sensor_msgs::msg::dds_::JointState_/RIHS01_a13e...; the
  payload is the message's CDR (twin.ros2.cdr), put without an encoding of its own.
- Attachment: every put carries 33 bytes, the int64 sequence number (from 1, per publisher), the int64
  source time in ns since the epoch, both little endian, then the publisher's GID as zenoh-ext serializes a
  std::array<uint8_t, 16> (its length 16 as one LEB128 byte, then the 16 bytes). rmw_zenoh subscriptions
  drop a sample without one.
- GID: the 16 bytes of XXH3-128 of the entity's liveliness key (its low 64 bits first, each little endian).
- Graph: liveliness tokens in the hermetic namespace @ros2_lv (`*` and `**` never match it):
    @ros2_lv/<domain>/<zid>/<node id>/<node id>/NN/<enclave>/<namespace>/<node name>
    @ros2_lv/<domain>/<zid>/<node id>/<entity id>/MP|MS/<enclave>/<namespace>/<node name>/<topic>/<DDS type
    name>/<type hash>/<qos>
  with every "/" inside a part "mangled" to "%" (the default enclave and namespace "/" become "%"), zid the
  Zenoh session id as Zenoh prints it, ids from one counter per session, and the QoS compact: fields equal to
  rmw_zenoh's default (reliable, volatile, keep last 42, infinite deadline, lifespan and lease, automatic
  liveliness) left empty, e.g. "::,10:,:,:,," for rclcpp's default depth 10.
"""

from __future__ import annotations

import itertools
import json
import logging
import struct
import threading
from dataclasses import dataclass, field
from typing import Any, Callable

import xxhash
import zenoh

from twin.errors import TwinError
from twin.ros2.cdr import CdrError
from twin.ros2.messages import Message, MessageType

log = logging.getLogger(__name__)

ADMIN_SPACE = "@ros2_lv"
NODE, PUBLISHER, SUBSCRIPTION, SERVICE, CLIENT = "NN", "MP", "MS", "SS", "SC"
GID_SIZE = 16
ATTACHMENT = struct.Struct("<qqB")  # sequence number, source timestamp, then the GID's length byte
# rmw_zenoh's default session connects to its router here (DEFAULT_RMW_ZENOH_SESSION_CONFIG.json5).
ROUTER_ENDPOINT = "tcp/127.0.0.1:7447"

# rmw/types.h enumerations, as rmw_zenoh writes them into a token's QoS.
RELIABLE, BEST_EFFORT = 1, 2
TRANSIENT_LOCAL, VOLATILE = 1, 2
KEEP_LAST, KEEP_ALL = 1, 2


@dataclass(frozen=True)
class QoS:
    """The QoS settings a token spells out; deadline, lifespan and liveliness are always rmw_zenoh's defaults."""

    reliability: int = RELIABLE
    durability: int = VOLATILE
    history: int = KEEP_LAST
    depth: int = 10

    DEFAULT_DEPTH = 42  # rmw_zenoh's, for a depth of 0

    def keyexpr(self) -> str:
        """qos_to_keyexpr: reliability:durability:history,depth:deadline:lifespan:liveliness, defaults empty."""
        part = lambda value, default: "" if value == default else str(value)  # noqa: E731
        return (f"{part(self.reliability, RELIABLE)}:{part(self.durability, VOLATILE)}:"
                f"{part(self.history, KEEP_LAST)},{part(self.depth or self.DEFAULT_DEPTH, self.DEFAULT_DEPTH)}"
                ":,:,:,,")


def mangle(name: str) -> str:
    return name.replace("/", "%")


def demangle(name: str) -> str:
    return name.replace("%", "/")


def fully_qualified(namespace: str, topic: str) -> str:
    """ROS name resolution without remapping: an absolute name stays, a relative one goes under the namespace."""
    if topic.startswith("/"):
        return topic
    return f"{namespace.rstrip('/')}/{topic}"


def topic_key(domain: int, topic: str, message_type: MessageType) -> str:
    """TopicInfo's key: the fully qualified topic name loses one leading and one trailing slash."""
    name = topic[1:] if topic.startswith("/") else topic
    name = name[:-1] if name.endswith("/") else name
    return f"{domain}/{name}/{message_type.dds_name}/{message_type.type_hash}"


def node_token(domain: int, zid: str, node_id: int, namespace: str, node: str, enclave: str = "/") -> str:
    return (f"{ADMIN_SPACE}/{domain}/{zid}/{node_id}/{node_id}/{NODE}/{mangle(enclave)}/{mangle(namespace)}/"
            f"{mangle(node)}")


def endpoint_token(kind: str, domain: int, zid: str, node_id: int, entity_id: int, namespace: str, node: str,
                   topic: str, message_type: MessageType, qos: QoS, enclave: str = "/") -> str:
    return (f"{ADMIN_SPACE}/{domain}/{zid}/{node_id}/{entity_id}/{kind}/{mangle(enclave)}/{mangle(namespace)}/"
            f"{mangle(node)}/{mangle(topic)}/{mangle(message_type.dds_name)}/{mangle(message_type.type_hash)}/"
            f"{qos.keyexpr()}")


def gid(token: str) -> bytes:
    """An entity's GID: XXH3-128 (seed 0) of its liveliness key, the low 64 bits first, little endian."""
    return xxhash.xxh3_128_intdigest(token.encode()).to_bytes(GID_SIZE, "little")


def attachment(sequence_number: int, source_timestamp_ns: int, source_gid: bytes) -> bytes:
    if len(source_gid) != GID_SIZE:
        raise ValueError(f"a GID has {GID_SIZE} bytes, got {len(source_gid)}")
    return ATTACHMENT.pack(sequence_number, source_timestamp_ns, GID_SIZE) + bytes(source_gid)


def parse_attachment(data: bytes) -> tuple[int, int, bytes]:
    """(sequence number, source timestamp ns, GID) of an rmw_zenoh attachment; ValueError if it is not one."""
    data = bytes(data)
    if len(data) != ATTACHMENT.size + GID_SIZE:
        raise ValueError(f"an rmw_zenoh attachment has {ATTACHMENT.size + GID_SIZE} bytes, got {len(data)}")
    sequence, stamp, size = ATTACHMENT.unpack_from(data)
    if size != GID_SIZE:
        raise ValueError(f"the attachment's GID length is {size}, not {GID_SIZE}")
    return sequence, stamp, data[ATTACHMENT.size:]


@dataclass(frozen=True)
class Entity:
    """A node, publisher, subscription, service or client, as its liveliness token describes it."""

    domain: int
    zid: str
    node_id: str
    entity_id: str
    kind: str
    enclave: str
    namespace: str
    node: str
    topic: str | None = None
    type_name: str | None = None
    type_hash: str | None = None
    qos: str | None = None

    @property
    def node_path(self) -> str:
        return fully_qualified(self.namespace, self.node)


def parse_token(key: str) -> Entity:
    """An entity from its token (Entity::make(keyexpr)); ValueError naming what is wrong with it."""
    parts = key.split("/")
    if len(parts) < 9 or parts[0] != ADMIN_SPACE:
        raise ValueError(f"not an rmw_zenoh liveliness token: {key}")
    if any(not part for part in parts):
        raise ValueError(f"a liveliness token with an empty part: {key}")
    kind = parts[5]
    if kind not in (NODE, PUBLISHER, SUBSCRIPTION, SERVICE, CLIENT):
        raise ValueError(f"a liveliness token of unknown entity kind {kind!r}: {key}")
    if not parts[1].isdigit():
        raise ValueError(f"a liveliness token whose domain is not a number: {key}")
    node = dict(domain=int(parts[1]), zid=parts[2], node_id=parts[3], entity_id=parts[4], kind=kind,
                enclave=demangle(parts[6]), namespace=demangle(parts[7]), node=demangle(parts[8]))
    if kind == NODE:
        return Entity(**node)
    if len(parts) != 13:
        raise ValueError(f"a {kind} token has 13 parts, this one {len(parts)}: {key}")
    return Entity(**node, topic=demangle(parts[9]), type_name=demangle(parts[10]), type_hash=demangle(parts[11]),
                  qos=parts[12])


# ---------------------------------------------------------------- sessions and nodes


def open_ros_session(listen: list[str] = (), connect: list[str] = (), config_file: str | None = None
                     ) -> zenoh.Session:
    """The Zenoh session of the ROS side, as rmw_zenoh's default session is made (a peer that connects to the
    router on loopback, listens on loopback for its peers, gossip scouting on so that the router tells rmw_zenoh
    peers where to reach it) but with multicast scouting off, and listening and connecting only where told.
    config_file: a Zenoh configuration of the user's (rmw_zenoh's session configuration will do), taken as is."""
    try:
        if config_file is not None:
            return zenoh.open(zenoh.Config.from_file(str(config_file)))
        config = zenoh.Config()
        config.insert_json5("mode", '"peer"')
        config.insert_json5("scouting/multicast/enabled", "false")
        config.insert_json5("scouting/gossip/enabled", "true")
        config.insert_json5("listen/endpoints", json.dumps(list(listen)))
        config.insert_json5("connect/endpoints", json.dumps(list(connect)))
        return zenoh.open(config)
    except (zenoh.ZError, OSError) as error:
        text = zenoh_message(error)
        if "Address already in use" in text:
            raise TwinError(f"the ROS side cannot listen on {', '.join(listen)}: already in use") from None
        source = f" from {config_file}" if config_file is not None else ""
        raise TwinError(f"cannot open the ROS side's Zenoh session{source}: {text}") from None


def zenoh_message(error: Exception) -> str:
    """What a Zenoh error says, without the Rust source locations and wrappers around it."""
    text = str(error)
    if 'msg: "' in text:
        text = text.split('msg: "', 1)[1]
    text = text.split(" at /")[0].split(" at ")[0].rstrip('".')
    lines = [line.strip(" =|") for line in text.splitlines() if line.strip(" =|")]
    # A parser's error spans lines (where, the line, a caret, what it expected): where and what suffice.
    return f"{lines[0]}: {lines[-1]}" if len(lines) > 1 else text


@dataclass
class Counts:
    """What one topic of the node has seen: messages taken, and those refused, by reason."""

    messages: int = 0
    rejected: int = 0
    reasons: dict[str, int] = field(default_factory=dict)

    def reject(self, reason: str) -> bool:
        """Counts a refused message; True the first time this reason comes (to say so once)."""
        self.rejected += 1
        self.reasons[reason] = self.reasons.get(reason, 0) + 1
        return self.reasons[reason] == 1


class Publisher:
    def __init__(self, node: "Node", topic: str, message_type: MessageType, qos: QoS) -> None:
        self.topic, self.type = fully_qualified(node.namespace, topic), message_type
        self.key = topic_key(node.domain, self.topic, message_type)
        self.token = endpoint_token(PUBLISHER, node.domain, node.zid, node.id, next(node.ids), node.namespace,
                                    node.name, self.topic, message_type, qos)
        self.gid = gid(self.token)
        self.counts = Counts()
        self._sequence = itertools.count(1)
        # As rmw_zenoh for a reliable, keep-last publisher: reliable, and dropped rather than blocking when the
        # network is congested.
        self._publisher = node.session.declare_publisher(
            self.key, congestion_control=zenoh.CongestionControl.DROP,
            reliability=zenoh.Reliability.RELIABLE if qos.reliability == RELIABLE else zenoh.Reliability.BEST_EFFORT)
        self._token = node.session.liveliness().declare_token(self.token)

    def publish(self, message: Message, source_timestamp_ns: int) -> None:
        payload = self.type.encode(message)
        self._publisher.put(payload, attachment=attachment(next(self._sequence), source_timestamp_ns, self.gid))
        self.counts.messages += 1

    def close(self) -> None:
        self._token.undeclare()
        self._publisher.undeclare()


class Subscription:
    """Takes the topic's messages of its type and hands them to `callback(message)`.

    It listens on the topic with any type and hash, so that a message of another type (a TwistStamped on
    /cmd_vel, a Humble node's TypeHashNotSupported) is counted and named, not silently missed. A callback that
    raises ValueError refuses the message (counted, with its reason).
    """

    def __init__(self, node: "Node", topic: str, message_type: MessageType, qos: QoS,
                 callback: Callable[[Message], None]) -> None:
        self.topic, self.type, self.callback = fully_qualified(node.namespace, topic), message_type, callback
        self.key = topic_key(node.domain, self.topic, message_type)
        self.token = endpoint_token(SUBSCRIPTION, node.domain, node.zid, node.id, next(node.ids), node.namespace,
                                    node.name, self.topic, message_type, qos)
        self.counts = Counts()
        self.other_types: dict[str, int] = {}
        self._lock = threading.Lock()
        self._subscriber = node.session.declare_subscriber(self.key.rsplit("/", 2)[0] + "/*/*", self._on_sample)
        self._token = node.session.liveliness().declare_token(self.token)

    def _on_sample(self, sample: zenoh.Sample) -> None:
        # Zenoh's callback thread: whatever the sample holds, nothing may escape from here.
        key = str(sample.key_expr)
        with self._lock:
            if key != self.key:
                type_name, type_hash = key.rsplit("/", 2)[1:]
                seen = type_name if type_name != self.type.dds_name else f"{type_name} with hash {type_hash}"
                self.other_types[seen] = self.other_types.get(seen, 0) + 1
                if self.other_types[seen] == 1:
                    log.warning("%s: ignoring messages of type %s; the bridge takes %s (%s)", self.topic, seen,
                                self.type.name, self.type.type_hash)
                return
            try:
                message = self.type.decode(sample.payload.to_bytes())
                self.callback(message)
                self.counts.messages += 1
            except (CdrError, ValueError) as error:
                if self.counts.reject(str(error)):
                    log.warning("%s: refused a message: %s (more like it are counted)", self.topic, error)
            except Exception as error:  # a bug of ours must not kill Zenoh's thread either: counted and told
                if self.counts.reject(f"{type(error).__name__}: {error}"):
                    log.error("%s: could not take a message: %s: %s", self.topic, type(error).__name__, error)

    def close(self) -> None:
        self._token.undeclare()
        self._subscriber.undeclare()


class Graph:
    """The ROS graph of the domain as its liveliness tokens tell it (rmw_zenoh's graph cache, in small): every
    entity of other sessions seen since the start, and the tokens that could not be read."""

    def __init__(self, session: zenoh.Session, domain: int, own_zid: str) -> None:
        self.own_zid = own_zid
        self.seen: dict[str, Entity] = {}
        self.alive: set[str] = set()
        self.unreadable = 0
        self._lock = threading.Lock()
        self._subscriber = session.liveliness().declare_subscriber(f"{ADMIN_SPACE}/{domain}/**", self._on_token,
                                                                   history=True)

    def _on_token(self, sample: zenoh.Sample) -> None:
        key = str(sample.key_expr)
        with self._lock:
            if sample.kind == zenoh.SampleKind.DELETE:
                self.alive.discard(key)
                return
            try:
                entity = parse_token(key)
            except ValueError as error:
                self.unreadable += 1
                if self.unreadable == 1:
                    log.warning("ROS graph: %s", error)
                return
            if entity.zid != self.own_zid:
                self.seen[key] = entity
                self.alive.add(key)

    def nodes(self) -> dict[str, dict[str, list[str]]]:
        """Every other node seen: its path -> {"publishes": [topics], "subscribes": [topics]}."""
        with self._lock:
            entities = list(self.seen.values())
        nodes: dict[str, dict[str, list[str]]] = {}
        for e in entities:
            entry = nodes.setdefault(e.node_path, {"publishes": [], "subscribes": []})
            if e.kind in (PUBLISHER, SUBSCRIPTION):
                entry["publishes" if e.kind == PUBLISHER else "subscribes"].append(e.topic)
        return {name: {k: sorted(set(v)) for k, v in entry.items()} for name, entry in sorted(nodes.items())}

    def close(self) -> None:
        self._subscriber.undeclare()


class Node:
    """A ROS 2 node on a Zenoh session, by rmw_zenoh's conventions: its token, publishers and subscriptions.

    domain: ROS_DOMAIN_ID. namespace: the node's, "/" by default; relative topic names go under it.
    """

    def __init__(self, session: zenoh.Session, name: str, namespace: str = "/", domain: int = 0) -> None:
        self.session, self.name, self.namespace, self.domain = session, name, namespace, domain
        self.zid = str(session.info.zid())
        self.ids = itertools.count()  # one counter for the node and its entities, as rmw_zenoh's context has
        self.id = next(self.ids)
        self.token = node_token(domain, self.zid, self.id, namespace, name)
        self._token = session.liveliness().declare_token(self.token)
        self.publishers: dict[str, Publisher] = {}
        self.subscriptions: dict[str, Subscription] = {}
        self.graph = Graph(session, domain, self.zid)

    def publisher(self, topic: str, message_type: MessageType, qos: QoS = QoS()) -> Publisher:
        publisher = Publisher(self, topic, message_type, qos)
        self.publishers[publisher.topic] = publisher
        return publisher

    def subscription(self, topic: str, message_type: MessageType, callback: Callable[[Message], None],
                     qos: QoS = QoS()) -> Subscription:
        subscription = Subscription(self, topic, message_type, qos, callback)
        self.subscriptions[subscription.topic] = subscription
        return subscription

    def report(self) -> dict[str, Any]:
        return {
            "published": {t: p.counts.messages for t, p in self.publishers.items()},
            "received": {t: s.counts.messages for t, s in self.subscriptions.items()},
            "rejected": {t: dict(s.counts.reasons) for t, s in self.subscriptions.items() if s.counts.rejected},
            "other_types": {t: dict(s.other_types) for t, s in self.subscriptions.items() if s.other_types},
            "ros_nodes": self.graph.nodes(),
            "unreadable_tokens": self.graph.unreadable,
        }

    def close(self) -> None:
        for entity in (*self.subscriptions.values(), *self.publishers.values()):
            entity.close()
        self.graph.close()
        self._token.undeclare()
