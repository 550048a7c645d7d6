"""rmw_zenoh's keys, tokens, QoS strings, attachment and GIDs, the type hashes and the CDR, against known values
from rmw_zenoh and ROS sources and against independent implementations (rosbags, zenoh-ext, xxhash)."""

import math
import struct

import pytest
import zenoh
import zenoh.ext
from hypothesis import given, settings
from hypothesis import strategies as st
from rosbags.typesys import Stores, get_typestore

from twin.ros2 import messages
from twin.ros2.cdr import CdrError
from twin.ros2.rmw_zenoh import (
    BEST_EFFORT,
    KEEP_ALL,
    PUBLISHER,
    SUBSCRIPTION,
    TRANSIENT_LOCAL,
    QoS,
    attachment,
    endpoint_token,
    fully_qualified,
    gid,
    node_token,
    parse_attachment,
    parse_token,
    topic_key,
)

ROSBAGS = get_typestore(Stores.ROS2_JAZZY)

# rmw_zenoh's docs/design.md (2feea92b), "Topic and Service name mapping" and "Graph Cache": demo_nodes_cpp's
# talker and listener on domain 2.
STRING_HASH = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
CHATTER = f"0/chatter/std_msgs::msg::dds_::String_/{STRING_HASH}"
LISTENER = "@ros2_lv/2/aac3178e146ba6f1fc6e6a4085e77f21/0/0/NN/%/%/listener"
LISTENER_SUB = ("@ros2_lv/2/aac3178e146ba6f1fc6e6a4085e77f21/0/10/MS/%/%/listener/%chatter/"
                f"std_msgs::msg::dds_::String_/{STRING_HASH}/::,10:,:,:,,")
TALKER_PUB = ("@ros2_lv/2/8b20917502ee955ac4476e0266340d5c/0/10/MP/%/%/talker/%chatter/"
              f"std_msgs::msg::dds_::String_/{STRING_HASH}/::,7:,:,:,,")

# RIHS01 hashes seen on the wire from rmw_zenoh nodes (std_msgs/String: design.md; the others in public captures
# and code that talks to rmw_zenoh, each found in several).
KNOWN_HASHES = {
    "std_msgs/msg/String": "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
    "geometry_msgs/msg/Twist": "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a",
    "sensor_msgs/msg/JointState": "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e",
    "nav_msgs/msg/Odometry": "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0",
    "rosgraph_msgs/msg/Clock": "RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564",
    "std_msgs/msg/Bool": "RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9",
    "std_msgs/msg/Float32": "RIHS01_7170d3d8f841f7be3172ce5f4f59f3a4d7f63b0447e8b33327601ad64d83d6e2",
    "std_msgs/msg/Float32MultiArray": "RIHS01_0599f6f85b4bfca379873a0b4375a0aca022156bd2d7021275d116ed1fa8bfe0",
}


def test_topic_keys_are_rmw_zenohs():
    assert topic_key(0, "/chatter", messages.STRING) == CHATTER
    assert topic_key(0, "/robot1/chatter", messages.STRING) == CHATTER.replace("0/chatter", "0/robot1/chatter")
    assert messages.JOINT_STATE.dds_name == "sensor_msgs::msg::dds_::JointState_"
    assert fully_qualified("/", "joint_states") == "/joint_states"
    assert fully_qualified("/robot1", "twin/sound") == "/robot1/twin/sound"
    assert fully_qualified("/robot1", "/clock") == "/clock"


def test_liveliness_tokens_are_rmw_zenohs():
    assert node_token(2, "aac3178e146ba6f1fc6e6a4085e77f21", 0, "/", "listener") == LISTENER
    assert endpoint_token(SUBSCRIPTION, 2, "aac3178e146ba6f1fc6e6a4085e77f21", 0, 10, "/", "listener", "/chatter",
                          messages.STRING, QoS(depth=10)) == LISTENER_SUB
    assert endpoint_token(PUBLISHER, 2, "8b20917502ee955ac4476e0266340d5c", 0, 10, "/", "talker", "/chatter",
                          messages.STRING, QoS(depth=7)) == TALKER_PUB
    talker = parse_token(TALKER_PUB)
    assert (talker.domain, talker.kind, talker.node_path, talker.topic, talker.type_name, talker.qos) == (
        2, "MP", "/talker", "/chatter", "std_msgs::msg::dds_::String_", "::,7:,:,:,,")
    assert parse_token(LISTENER).node_path == "/listener"
    ns = node_token(0, "ab", 0, "/robot1/arm", "driver")
    assert ns == "@ros2_lv/0/ab/0/0/NN/%/%robot1%arm/driver" and parse_token(ns).node_path == "/robot1/arm/driver"


@pytest.mark.parametrize("bad", ["@ros2_lv/0/ab/0/0/NN/%/%", "@other/0/ab/0/0/NN/%/%/n", "@ros2_lv/x/ab/0/0/NN/%/%/n",
                                 "@ros2_lv/0/ab/0/0/XX/%/%/n", "@ros2_lv/0/ab/0/1/MP/%/%/n/%t/T_/H",
                                 "@ros2_lv/0//0/0/NN/%/%/n"])
def test_a_token_that_is_not_rmw_zenohs_is_refused_by_name(bad):
    with pytest.raises(ValueError):
        parse_token(bad)


def test_qos_strings_leave_rmw_zenohs_defaults_empty():
    # qos_to_keyexpr (liveliness_utils.cpp): reliability:durability:history,depth:deadline:lifespan:liveliness
    assert QoS().keyexpr() == "::,10:,:,:,,"
    assert QoS(depth=0).keyexpr() == QoS(depth=42).keyexpr() == "::,:,:,:,,"
    assert QoS(reliability=BEST_EFFORT, depth=5).keyexpr() == "2::,5:,:,:,,"  # rclcpp's SensorDataQoS
    assert QoS(durability=TRANSIENT_LOCAL, history=KEEP_ALL, depth=1).keyexpr() == ":1:2,1:,:,:,,"


@pytest.mark.parametrize("name", sorted(messages.TYPES))
def test_type_hashes_agree_with_rosbags_and_the_wire(name):
    assert messages.TYPES[name].type_hash == KNOWN_HASHES[name] == ROSBAGS.hash_rihs01(name)


def test_the_attachment_is_what_zenoh_ext_serializes_for_rmw_zenoh():
    # AttachmentData::serialize_to_zbytes: int64, int64, std::array<uint8_t, 16> through zenoh-ext's Serializer.
    source_gid = bytes(range(0xE0, 0xF0))
    ours = attachment(42, 1_700_000_000_123_456_789, source_gid)
    theirs = zenoh.ext.z_serialize((zenoh.ext.Int64(42), zenoh.ext.Int64(1_700_000_000_123_456_789), source_gid))
    assert ours == theirs.to_bytes() and len(ours) == 33
    assert ours[:17] == struct.pack("<qqB", 42, 1_700_000_000_123_456_789, 16)  # design.md's layout
    assert parse_attachment(ours) == (42, 1_700_000_000_123_456_789, source_gid)
    for bad in (ours[:-1], ours[:16] + b"\x08" + ours[17:], b""):
        with pytest.raises(ValueError):
            parse_attachment(bad)


def test_the_gid_is_xxh3_128_of_the_token_low_half_first():
    import xxhash

    canonical = xxhash.xxh3_128_digest(TALKER_PUB.encode())  # big endian: the high 64 bits first
    assert gid(TALKER_PUB) == canonical[8:][::-1] + canonical[:8][::-1]
    assert len(gid(TALKER_PUB)) == 16 and gid(TALKER_PUB) != gid(LISTENER_SUB)


def test_cdr_of_a_string_is_the_bytes_ros_sends():
    # Encapsulation CDR_LE, then uint32 length 6 (with the NUL), the bytes and the NUL; no padding after.
    assert messages.STRING.encode({"data": "hello"}) == bytes.fromhex("00010000 06000000 68656c6c6f00")
    assert messages.BOOL.encode({"data": True}) == bytes.fromhex("00010000 01")


def _plain(value):
    """A rosbags message as the bridge's dicts (numpy arrays as lists, nested messages as dicts)."""
    if hasattr(value, "__dataclass_fields__"):
        return {f: _plain(getattr(value, f)) for f in value.__dataclass_fields__ if f != "__msgtype__"}
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
FLOAT32 = st.floats(allow_nan=False, allow_infinity=False, width=32)
TEXT = st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=12)
STAMP = st.fixed_dictionaries({"sec": st.integers(0, 2**31 - 1), "nanosec": st.integers(0, 999_999_999)})
HEADER = st.fixed_dictionaries({"stamp": STAMP, "frame_id": TEXT})
XYZ = st.fixed_dictionaries({"x": FINITE, "y": FINITE, "z": FINITE})
SAMPLES = {
    "sensor_msgs/msg/JointState": st.integers(0, 4).flatmap(lambda n: st.fixed_dictionaries({
        "header": HEADER, "name": st.lists(TEXT, min_size=n, max_size=n),
        "position": st.lists(FINITE, min_size=n, max_size=n), "velocity": st.lists(FINITE, max_size=n),
        "effort": st.lists(FINITE, max_size=2)})),
    "geometry_msgs/msg/Twist": st.fixed_dictionaries({"linear": XYZ, "angular": XYZ}),
    "nav_msgs/msg/Odometry": st.fixed_dictionaries({
        "header": HEADER, "child_frame_id": TEXT,
        "pose": st.fixed_dictionaries({"pose": st.fixed_dictionaries({
            "position": XYZ, "orientation": st.fixed_dictionaries({"x": FINITE, "y": FINITE, "z": FINITE,
                                                                    "w": FINITE})}),
            "covariance": st.lists(FINITE, min_size=36, max_size=36)}),
        "twist": st.fixed_dictionaries({"twist": st.fixed_dictionaries({"linear": XYZ, "angular": XYZ}),
                                        "covariance": st.lists(FINITE, min_size=36, max_size=36)})}),
    "rosgraph_msgs/msg/Clock": st.fixed_dictionaries({"clock": STAMP}),
    "std_msgs/msg/String": st.fixed_dictionaries({"data": TEXT}),
    "std_msgs/msg/Bool": st.fixed_dictionaries({"data": st.booleans()}),
    "std_msgs/msg/Float32": st.fixed_dictionaries({"data": FLOAT32}),
    "std_msgs/msg/Float32MultiArray": st.fixed_dictionaries({
        "layout": st.fixed_dictionaries({"dim": st.lists(st.fixed_dictionaries({
            "label": TEXT, "size": st.integers(0, 2**32 - 1), "stride": st.integers(0, 2**32 - 1)}), max_size=3),
            "data_offset": st.integers(0, 2**32 - 1)}),
        "data": st.lists(FLOAT32, max_size=20)}),
}


@pytest.mark.parametrize("name", sorted(messages.TYPES))
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_cdr_is_byte_for_byte_rosbags_and_reads_back(name, data):
    message = data.draw(SAMPLES[name])
    ours = messages.TYPES[name].encode(message)
    theirs = ROSBAGS.deserialize_cdr(ours, name)  # rosbags reads the bridge's bytes as the message...
    assert _plain(theirs) == message
    assert bytes(ROSBAGS.serialize_cdr(theirs, name)) == ours  # ...and writes the very same bytes
    assert messages.TYPES[name].decode(ours) == message


@pytest.mark.parametrize("name", sorted(messages.TYPES))
@settings(max_examples=60, deadline=None)
@given(payload=st.binary(max_size=80))
def test_malformed_cdr_is_a_cdr_error_never_another_exception(name, payload):
    try:
        messages.TYPES[name].decode(payload)
    except CdrError:
        pass


def test_malformed_cdr_says_what_is_wrong():
    twist = messages.TWIST.encode({"linear": {"x": 1.0}})
    cases = {twist[:20]: "ends inside", b"\x00\x00\x00\x00" + twist[4:]: "not CDR little endian",
             twist + bytes(16): "left over", b"\x00\x01": "4-byte encapsulation header",
             bytes.fromhex("00010000 05000000 68656c6c6f"): "does not end in NUL",
             bytes.fromhex("00010000 ffffff7f"): "more than the"}
    for payload, said in cases.items():
        with pytest.raises(CdrError, match=said):
            (messages.STRING if len(payload) < 20 else messages.TWIST).decode(payload)
    assert math.isclose(messages.TWIST.decode(twist)["linear"]["x"], 1.0)
