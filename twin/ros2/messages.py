"""The standard ROS 2 message types the bridge speaks: their names, type hashes and CDR.

A message is a dict shaped like the ROS message (field names as in the .msg files, nested types as dicts,
arrays as lists), e.g. JointState: {"header": {"stamp": {"sec": 1, "nanosec": 0}, "frame_id": ""},
"name": [...], "position": [...], "velocity": [...], "effort": []}. Encoding fills absent fields with their
ROS defaults (0, "", []); decoding returns every field.

Type hashes are REP-2011's RIHS01 (version 1: SHA-256 of the type description), as `ros2 topic info -v`
prints them and rmw_zenoh puts them in keys. They do not change between Jazzy, Kilted and Rolling for these
types; Humble has none (rmw_zenoh on Humble writes TypeHashNotSupported and cannot talk to newer
distributions, so neither can the bridge). Each value here is checked by tests/ros2/test_conventions.py
against a second implementation (rosbags' hash_rihs01 over its own copies of the message definitions) and
against values captured from rmw_zenoh traffic (std_msgs/String's is the one rmw_zenoh's docs/design.md
shows).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from twin.ros2.cdr import Reader, Writer

Message = dict[str, Any]


@dataclass(frozen=True)
class MessageType:
    """name: the ROS name, e.g. sensor_msgs/msg/JointState. type_hash: its RIHS01 hash."""

    name: str
    type_hash: str
    _write: Callable[[Writer, Message], None]
    _read: Callable[[Reader], Message]

    @property
    def dds_name(self) -> str:
        """The name rmw_zenoh's type support gives it (the DDS name): sensor_msgs::msg::dds_::JointState_."""
        package, kind, leaf = self.name.split("/")
        return f"{package}::{kind}::dds_::{leaf}_"

    def encode(self, message: Message) -> bytes:
        writer = Writer()
        self._write(writer, message)
        return writer.bytes()

    def decode(self, payload: bytes) -> Message:
        """The message, or CdrError saying why the payload is not one."""
        reader = Reader(payload)
        message = self._read(reader)
        reader.end(self.name)
        return message


# ---------------------------------------------------------------- nested types


def _write_time(w: Writer, t: Message) -> None:
    w.int32(int(t.get("sec", 0))).uint32(int(t.get("nanosec", 0)))


def _read_time(r: Reader) -> Message:
    return {"sec": r.int32("stamp.sec"), "nanosec": r.uint32("stamp.nanosec")}


def _write_header(w: Writer, h: Message) -> None:
    _write_time(w, h.get("stamp", {}))
    w.string(str(h.get("frame_id", "")))


def _read_header(r: Reader) -> Message:
    return {"stamp": _read_time(r), "frame_id": r.string("header.frame_id")}


def _write_xyz(w: Writer, v: Message, names: str = "xyz") -> None:
    for axis in names:
        w.float64(float(v.get(axis, 0.0)))


def _read_xyz(r: Reader, what: str, names: str = "xyz") -> Message:
    return {axis: r.float64(f"{what}.{axis}") for axis in names}


def _write_twist(w: Writer, t: Message) -> None:
    _write_xyz(w, t.get("linear", {}))
    _write_xyz(w, t.get("angular", {}))


def _read_twist(r: Reader) -> Message:
    return {"linear": _read_xyz(r, "linear"), "angular": _read_xyz(r, "angular")}


def _write_covariance(w: Writer, values) -> None:
    w.float64s(values if values is not None else [0.0] * 36, count=36)


# ---------------------------------------------------------------- the types


def _write_joint_state(w: Writer, m: Message) -> None:
    _write_header(w, m.get("header", {}))
    w.strings([str(n) for n in m.get("name", [])])
    for field in ("position", "velocity", "effort"):
        w.float64s(m.get(field, []))


def _read_joint_state(r: Reader) -> Message:
    return {"header": _read_header(r), "name": r.strings("name"), "position": r.float64s("position"),
            "velocity": r.float64s("velocity"), "effort": r.float64s("effort")}


def _write_odometry(w: Writer, m: Message) -> None:
    _write_header(w, m.get("header", {}))
    w.string(str(m.get("child_frame_id", "")))
    pose = m.get("pose", {})
    _write_xyz(w, pose.get("pose", {}).get("position", {}))
    orientation = {"w": 1.0, **pose.get("pose", {}).get("orientation", {})}  # ROS's default is the identity
    _write_xyz(w, orientation, "xyzw")
    _write_covariance(w, pose.get("covariance"))
    twist = m.get("twist", {})
    _write_twist(w, twist.get("twist", {}))
    _write_covariance(w, twist.get("covariance"))


def _read_odometry(r: Reader) -> Message:
    header, child = _read_header(r), r.string("child_frame_id")
    position, orientation = _read_xyz(r, "pose.position"), _read_xyz(r, "pose.orientation", "xyzw")
    pose = {"pose": {"position": position, "orientation": orientation},
            "covariance": r.float64s("pose.covariance", count=36)}
    twist = {"twist": _read_twist(r), "covariance": r.float64s("twist.covariance", count=36)}
    return {"header": header, "child_frame_id": child, "pose": pose, "twist": twist}


def _write_multi_array(w: Writer, m: Message) -> None:
    layout = m.get("layout", {})
    dims = layout.get("dim", [])
    w.uint32(len(dims))
    for dim in dims:
        w.string(str(dim.get("label", ""))).uint32(int(dim.get("size", 0))).uint32(int(dim.get("stride", 0)))
    w.uint32(int(layout.get("data_offset", 0)))
    w.float32s(m.get("data", []))


def _read_multi_array(r: Reader) -> Message:
    dims = [{"label": r.string(f"layout.dim[{i}].label"), "size": r.uint32(f"layout.dim[{i}].size"),
             "stride": r.uint32(f"layout.dim[{i}].stride")} for i in range(r.uint32("the length of layout.dim"))]
    return {"layout": {"dim": dims, "data_offset": r.uint32("layout.data_offset")}, "data": r.float32s("data")}


JOINT_STATE = MessageType("sensor_msgs/msg/JointState",
                          "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e",
                          _write_joint_state, _read_joint_state)
ODOMETRY = MessageType("nav_msgs/msg/Odometry",
                       "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0",
                       _write_odometry, _read_odometry)
TWIST = MessageType("geometry_msgs/msg/Twist",
                    "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a",
                    _write_twist, _read_twist)
CLOCK = MessageType("rosgraph_msgs/msg/Clock",
                    "RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564",
                    lambda w, m: _write_time(w, m.get("clock", {})), lambda r: {"clock": _read_time(r)})
STRING = MessageType("std_msgs/msg/String",
                     "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
                     lambda w, m: w.string(str(m.get("data", ""))), lambda r: {"data": r.string("data")})
BOOL = MessageType("std_msgs/msg/Bool",
                   "RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9",
                   lambda w, m: w.boolean(bool(m.get("data", False))), lambda r: {"data": r.boolean("data")})
FLOAT32 = MessageType("std_msgs/msg/Float32",
                      "RIHS01_7170d3d8f841f7be3172ce5f4f59f3a4d7f63b0447e8b33327601ad64d83d6e2",
                      lambda w, m: w.float32(float(m.get("data", 0.0))), lambda r: {"data": r.float32("data")})
FLOAT32_MULTI_ARRAY = MessageType("std_msgs/msg/Float32MultiArray",
                                  "RIHS01_0599f6f85b4bfca379873a0b4375a0aca022156bd2d7021275d116ed1fa8bfe0",
                                  _write_multi_array, _read_multi_array)

TYPES = {t.name: t for t in (JOINT_STATE, ODOMETRY, TWIST, CLOCK, STRING, BOOL, FLOAT32, FLOAT32_MULTI_ARRAY)}


def stamp(nanoseconds: int) -> Message:
    """A builtin_interfaces/Time of a time in integer nanoseconds (the twin's t_n = n·h is exact in them)."""
    return {"sec": nanoseconds // 1_000_000_000, "nanosec": nanoseconds % 1_000_000_000}
