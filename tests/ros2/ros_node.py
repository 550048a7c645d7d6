"""A ROS 2 node that speaks only rmw_zenoh's conventions, for the bridge's tests: nothing of twin's.

Written from rmw_zenoh's docs/design.md (2feea92b) and its liveliness_utils.cpp, attachment_helpers.cpp
(3411fdec, 534747dc), like any Zenoh program that wants to pass for a ROS 2 node: keys
<domain>/<topic>/<DDS type>/<RIHS01 hash>, CDR payloads, a 33-byte attachment on every put, @ros2_lv tokens
for the node, its publishers and its subscriptions. The CDR and the type hashes are rosbags' (its own
message definitions, its own serializer), not the bridge's; the GID is XXH3-128 of the token (xxhash).

The node drives the hallway robot as a teleoperator would: it says hello once it sees the robot, goes while
the way is clear, stops when the path is blocked and asks for assistance every 4 s of it.
"""

from __future__ import annotations

import json
import struct
import threading
import time
from collections import defaultdict

import xxhash
import zenoh
from rosbags.typesys import Stores, get_typestore

TYPES = get_typestore(Stores.ROS2_JAZZY)
DOMAIN = 0


def dds_name(ros_type: str) -> str:
    package, kind, name = ros_type.split("/")
    return f"{package}::{kind}::dds_::{name}_"


def key(topic: str, ros_type: str) -> str:
    return f"{DOMAIN}/{topic.strip('/')}/{dds_name(ros_type)}/{TYPES.hash_rihs01(ros_type)}"


class RosNode:
    """name: the node's name. connect: the router's endpoint, or the bridge's when there is no router."""

    SUBSCRIBED = {"/joint_states": "sensor_msgs/msg/JointState", "/odom": "nav_msgs/msg/Odometry",
                  "/clock": "rosgraph_msgs/msg/Clock", "/twin/blocked_path": "std_msgs/msg/Bool",
                  "/twin/keypoints": "std_msgs/msg/Float32MultiArray"}
    PUBLISHED = {"/cmd_vel": "geometry_msgs/msg/Twist", "/twin/sound": "std_msgs/msg/String"}

    def __init__(self, name: str, connect: str, listen: tuple[str, ...] = ()) -> None:
        # rmw_zenoh's default session, on loopback: a peer that connects to its router (here, or to the bridge
        # itself), listens for its peers and learns of them by the router's gossip; no multicast.
        config = zenoh.Config()
        config.insert_json5("mode", '"peer"')
        config.insert_json5("scouting/multicast/enabled", "false")
        config.insert_json5("scouting/gossip/enabled", "true")
        config.insert_json5("listen/endpoints", json.dumps(list(listen)))
        config.insert_json5("connect/endpoints", json.dumps([connect]))
        self.session = zenoh.open(config)
        self.zid = str(self.session.info.zid())
        self.name = name
        self.lock = threading.Lock()
        self.received: dict[str, list] = defaultdict(list)  # topic -> decoded messages
        self.attachments: dict[str, list[tuple[int, int, bytes]]] = defaultdict(list)
        self.bad_attachments = 0
        self.sent: dict[str, list[str]] = defaultdict(list)
        self.sent_at: dict[str, list[float]] = defaultdict(list)  # time.time() of each, in the same order
        self._blocked_for = 0
        self._said_hello = False
        entity_ids = iter(range(1, 100))
        self.tokens = [f"@ros2_lv/{DOMAIN}/{self.zid}/0/0/NN/%/%/{name}"]
        self._subscribers = []
        for topic, ros_type in self.SUBSCRIBED.items():
            self.tokens.append(self._token("MS", next(entity_ids), topic, ros_type))
            self._subscribers.append(self.session.declare_subscriber(
                key(topic, ros_type), lambda sample, t=topic, r=ros_type: self._on_sample(t, r, sample)))
        self._publishers, self._sequence, self._gids = {}, {}, {}
        for topic, ros_type in self.PUBLISHED.items():
            token = self._token("MP", next(entity_ids), topic, ros_type)
            self.tokens.append(token)
            self._publishers[topic] = self.session.declare_publisher(key(topic, ros_type))
            self._gids[topic] = xxhash.xxh3_128_intdigest(token.encode()).to_bytes(16, "little")
            self._sequence[topic] = 0
        self._declared = [self.session.liveliness().declare_token(t) for t in self.tokens]

    def _token(self, kind: str, entity_id: int, topic: str, ros_type: str) -> str:
        mangled = topic.replace("/", "%")
        return (f"@ros2_lv/{DOMAIN}/{self.zid}/0/{entity_id}/{kind}/%/%/{self.name}/{mangled}/{dds_name(ros_type)}/"
                f"{TYPES.hash_rihs01(ros_type)}/::,10:,:,:,,")

    def graph(self, timeout: float = 10.0) -> list[str]:
        """The @ros2_lv tokens of the domain that are not ours (rmw_zenoh's initial liveliness get)."""
        found = []
        for reply in self.session.liveliness().get(f"@ros2_lv/{DOMAIN}/**", timeout=timeout):
            if reply.ok is not None and f"/{self.zid}/" not in str(reply.ok.key_expr):
                found.append(str(reply.ok.key_expr))
        return found

    def wait_for_bridge(self, node_name: str, timeout: float = 30.0) -> list[str]:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            tokens = self.graph(timeout=2.0)
            if any(t.endswith(f"/NN/%/%/{node_name}") for t in tokens):
                return tokens
            time.sleep(0.2)
        raise AssertionError(f"no ROS node {node_name} in the graph within {timeout} s")

    def publish(self, topic: str, message, raw: bytes | None = None, key_expr: str | None = None) -> None:
        """Puts a message as an rmw_zenoh publisher does (raw: bytes instead of the message's CDR)."""
        self._sequence[topic] += 1
        attachment = struct.pack("<qqB", self._sequence[topic], time.time_ns(), 16) + self._gids[topic]
        payload = raw if raw is not None else bytes(TYPES.serialize_cdr(message, self.PUBLISHED[topic]))
        if key_expr is not None:
            self.session.put(key_expr, payload, attachment=attachment)
        else:
            self._publishers[topic].put(payload, attachment=attachment)
        self.sent[topic].append(getattr(message, "data", None) if message is not None else None)
        self.sent_at[topic].append(time.time())

    def twist(self, forward: float):
        vector = TYPES.types["geometry_msgs/msg/Vector3"]
        return TYPES.types["geometry_msgs/msg/Twist"](linear=vector(x=forward, y=0.0, z=0.0),
                                                      angular=vector(x=0.0, y=0.0, z=0.0))

    def say(self, sound: str) -> None:
        self.publish("/twin/sound", TYPES.types["std_msgs/msg/String"](data=sound))

    def _on_sample(self, topic: str, ros_type: str, sample: zenoh.Sample) -> None:
        attachment = sample.attachment.to_bytes() if sample.attachment is not None else b""
        message = TYPES.deserialize_cdr(sample.payload.to_bytes(), ros_type)
        with self.lock:
            if len(attachment) == 33 and attachment[16] == 16:
                self.attachments[topic].append((*struct.unpack_from("<qq", attachment), attachment[17:]))
            else:
                self.bad_attachments += 1
            self.received[topic].append(message)
        if topic == "/joint_states" and not self._said_hello:
            self._said_hello = True
            self.say("hello")
        if topic == "/twin/blocked_path":  # one decision per state the robot reports
            if message.data:
                self._blocked_for += 1
                if self._blocked_for % 40 == 10:  # every 4 s of blocking at 10 steps/s
                    self.say("request_assistance")
                self.publish("/cmd_vel", self.twist(0.0))
            else:
                self._blocked_for = 0
                self.publish("/cmd_vel", self.twist(0.6))

    def close(self) -> None:
        for token in self._declared:
            token.undeclare()
        for entity in (*self._subscribers, *self._publishers.values()):
            entity.undeclare()
        self.session.close()
