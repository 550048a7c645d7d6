"""A ROS 2 node on rmw_zenoh's conventions drives a whole hallway episode through `twin ros2 bridge`.

The twin (`twin run hallway --policy external`) and the bridge run as the user starts them, each in its own
process; the ROS node is tests/ros2/ros_node.py, which knows nothing of twin: rmw_zenoh's keys, tokens and
attachment, and rosbags' CDR and type hashes.
"""

import json
import subprocess
import sys
import time

import pytest
import xxhash
import zenoh

from tests.helpers import REPO, run_twin
from tests.ros2.ros_node import TYPES, RosNode, dds_name
from twin.transport.session import free_port

STEPS = 900  # the whole episode: the robot reaches the goal


def _start(*args, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "twin_cli", *args], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)


def _clean_up(node, *processes) -> None:
    """Kills what is still running and closes the test node, whatever was started before a failure."""
    for process in processes:
        if process is not None:
            process.kill()
    if node is not None:
        node.close()


def _finish(*processes, timeout=120):
    outputs = []
    try:
        for process in processes:
            outputs.append(process.communicate(timeout=timeout))
    finally:
        for process in processes:
            process.kill()
    return outputs


def test_a_ros_node_drives_the_hallway_robot(tmp_path, port, user_fmu):
    config, summary, bridged = tmp_path / "client.json5", tmp_path / "summary.json", tmp_path / "bridge.json"
    ros_port = free_port()
    # The bridge first: it brings up its ROS node, then waits for the twin's client configuration.
    bridge = _start("ros2", "bridge", "hallway", "--client-config", str(config), "--ros-listen",
                    f"tcp/127.0.0.1:{ros_port}", "--summary-json", str(bridged), "--connect-timeout", "60")
    node = twin = None
    try:
        node = RosNode("driver", f"tcp/127.0.0.1:{ros_port}")
        graph = node.wait_for_bridge("twin_bridge")
        # What a ROS node may get wrong, before the episode: a Twist that is not CDR, another type on /cmd_vel,
        # a sound the robot does not have. Each is refused and counted; none moves the robot.
        node.publish("/cmd_vel", None, raw=b"\x00\x01\x00\x00\x01")
        time_zero = TYPES.types["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
        stamped = TYPES.types["geometry_msgs/msg/TwistStamped"](
            header=TYPES.types["std_msgs/msg/Header"](stamp=time_zero, frame_id=""), twist=node.twist(1.0))
        node.publish("/cmd_vel", None, raw=bytes(TYPES.serialize_cdr(stamped, "geometry_msgs/msg/TwistStamped")),
                     key_expr=f"0/cmd_vel/{dds_name('geometry_msgs/msg/TwistStamped')}/"
                              f"{TYPES.hash_rihs01('geometry_msgs/msg/TwistStamped')}")
        node.say("applause")
        twin = _start("run", "hallway", "--policy", "external", "--zenoh-port", str(port), "--client-config",
                      str(config), "--summary-json", str(summary), "--steps", str(STEPS))
        (twin_out, twin_err), (bridge_out, bridge_err) = _finish(twin, bridge)
    finally:
        _clean_up(node, bridge, twin)
    assert twin.returncode == 0, twin_err
    assert bridge.returncode == 0, bridge_err
    assert "Traceback" not in bridge_err

    # The twin: a whole episode, every step answered, the robot at the goal, the sounds the node asked for played.
    result = json.loads(summary.read_text())
    assert result["steps"] == STEPS and result["policy_timeouts"] == 0 and result["collisions"] == 0
    assert result["time_to_goal_s"] is not None, result
    said = set(node.sent["/twin/sound"]) - {"applause"}
    assert {"hello", "request_assistance"} <= said
    assert all(result["sound_precision"][sound] is not None for sound in said), result["sound_precision"]

    # The bridge: what it took and refused, and the node it saw in the ROS graph.
    report = json.loads(bridged.read_text())
    assert report["steps"] == STEPS
    # The node answers every state it gets, so its answers to the last few may come after the bridge has gone.
    valid_sounds = [s for s in node.sent["/twin/sound"] if s != "applause"]
    assert len(valid_sounds) - 1 <= report["received"]["/twin/sound"] <= len(valid_sounds)
    assert sum(report["sounds_sent"].values()) + report["sounds_superseded"] <= report["received"]["/twin/sound"]
    assert report["sounds_sent"]["hello"] == 1 and report["sounds_sent"]["request_assistance"] >= 1
    # The twin never waits for ROS, so on a loaded machine the node may lag: what it sent after the bridge
    # wrote its report (and stopped counting) is not the bridge's to receive. Of the rest, at most a few in
    # flight may be missing.
    stopped = bridged.stat().st_mtime
    twists = node.sent_at["/cmd_vel"][2:]  # after the two refused ones
    in_time = sum(1 for t in twists if t < stopped)
    assert in_time - 10 <= report["received"]["/cmd_vel"] <= len(twists), (in_time, len(twists))
    assert report["motions_received"]["go"] > 0 and report["motions_received"]["stop"] > 0
    assert sum(report["rejected"]["/cmd_vel"].values()) == 1
    assert list(report["rejected"]["/twin/sound"]) == ["no sound 'applause'; the sounds: no_sound, happy, hello, "
                                                       "oops, oh_surprised_block, request_assistance, thankyou-bye"]
    assert report["other_types"] == {"/cmd_vel": {"geometry_msgs::msg::dds_::TwistStamped_": 1}}
    assert report["ros_nodes"] == {"/driver": {"publishes": ["/cmd_vel", "/twin/sound"],
                                               "subscribes": sorted(RosNode.SUBSCRIBED)}}
    assert f"bridged {STEPS} steps" in bridge_out and "ROS nodes seen: /driver" in bridge_out

    # The node: every topic, in rmw_zenoh's attachment, stamped with the simulated time.
    publishers = {t.split("/")[9].replace("%", "/"): t for t in graph if "/MP/" in t}
    assert set(RosNode.SUBSCRIBED) <= set(publishers)
    assert node.bad_attachments == 0
    for topic in RosNode.SUBSCRIBED:
        got = node.attachments[topic]
        assert len(got) >= 0.9 * STEPS, (topic, len(got))
        sequence = [s for s, _, _ in got]
        assert sequence[0] == 1 and all(b > a for a, b in zip(sequence, sequence[1:])), topic
        expected_gid = xxhash.xxh3_128_intdigest(publishers[topic].encode()).to_bytes(16, "little")
        assert {g for _, _, g in got} == {expected_gid}, topic
        assert all(abs(stamp - time.time_ns()) < 600e9 for _, stamp, _ in got)
    states = node.received["/joint_states"]
    assert all(list(m.name) == ["wheel_left", "wheel_right"] and len(m.position) == len(m.velocity) == 2
               for m in states)
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in states]
    assert all(abs(round(t * 10) - t * 10) < 1e-6 for t in stamps) and stamps == sorted(stamps)
    clocks = [m.clock.sec + m.clock.nanosec * 1e-9 for m in node.received["/clock"]]
    assert clocks == sorted(clocks) and (STEPS - 10) * 0.1 <= clocks[-1] <= (STEPS - 1) * 0.1 + 1e-9
    odometry = node.received["/odom"][-1]
    assert odometry.header.frame_id == "odom" and odometry.child_frame_id == "base_link"
    assert odometry.pose.pose.position.x >= 27.0  # the goal, from the start at 1 m
    keypoints = node.received["/twin/keypoints"][-1]
    assert [(d.label, d.size) for d in keypoints.layout.dim] == [("person", 5), ("part", 25), ("field", 4)]
    assert len(keypoints.data) == 500


def test_a_bridge_for_another_scenario_is_refused_by_the_twin_and_stops(tmp_path, port, user_fmu):
    config = tmp_path / "client.json5"
    bridge = _start("ros2", "bridge", "hallway", "--client-config", str(config), "--ros-listen",
                    f"tcp/127.0.0.1:{free_port()}", "--connect-timeout", "60")
    twin = _start("run", "reaching", "--policy", "external", "--zenoh-port", str(port), "--client-config",
                  str(config), "--steps", "10")
    (_, twin_err), (_, bridge_err) = _finish(twin, bridge, timeout=60)
    said = "this bridge speaks the hallway scenario; the twin runs 'reaching'"
    assert twin.returncode == 1 and said in twin_err and "Traceback" not in twin_err
    assert bridge.returncode == 1 and said in bridge_err and "Traceback" not in bridge_err
    assert bridge_err.strip().splitlines()[-1].startswith("twin: error: ")


LOOPBACK = ["--ros-listen", "tcp/127.0.0.1:0"]  # and connect nowhere: nothing here may reach another's router


@pytest.mark.parametrize("args, code, said", [
    (["reaching", "--client-config", "c.json5"], 1,
     "the ROS 2 bridge has no mapping for the reaching scenario; it bridges hallway"),
    (["hallway", "--client-config", "missing.json5", "--connect-timeout", "0.5", *LOOPBACK], 1,
     "no Zenoh client configuration at missing.json5 after 0.5 s"),
    (["hallway", "--client-config", "{bad}", *LOOPBACK], 1, "is not a Zenoh client configuration"),
    (["hallway", "--client-config", "c.json5", "--ros-listen", "nowhere"], 1,
     "cannot open the ROS side's Zenoh session"),
    (["hallway", "--client-config", "c.json5", "--ros-config", "{bad}", *LOOPBACK], 1,
     "--ros-config is the ROS side's whole Zenoh configuration"),
    (["hallway", "--client-config", "c.json5", "--ros-config", "{bad}"], 1,
     "cannot open the ROS side's Zenoh session from"),
    (["hallway", "--client-config", "{clash}", "--ros-connect", "tcp/127.0.0.1:9"], 1,
     "the ROS side connects to the twin's own endpoint tcp/127.0.0.1:9; give the twin another port"),
    (["hallway", "--client-config", "{clash}", "--connect-timeout", "1", *LOOPBACK], 1,  # a twin long gone
     "no twin asked for participant 'policy' on twin/0/participant/policy/* within 1 s"),
    (["hallway", "--client-config", "c.json5", "--domain", "300"], 2, "a ROS domain id is 0-232, got 300"),
    (["hallway", "--client-config", "c.json5", "--namespace", "robot"], 2, "a ROS namespace is / or /name"),
])
def test_bad_input_is_one_line(tmp_path, args, code, said):
    files = {"{bad}": tmp_path / "bad.json5", "{clash}": tmp_path / "clash.json5"}
    files["{bad}"].write_text("{ this is not: json5 ][")
    files["{clash}"].write_text(json.dumps({"mode": "peer", "connect": {"endpoints": ["tcp/127.0.0.1:9"]}}))
    result = run_twin("ros2", "bridge", *[str(files.get(a, a)) for a in args], cwd=tmp_path, timeout=60)
    assert result.returncode == code, result.stderr
    assert said in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr


def test_through_a_router_as_rmw_zenoh_nodes_meet(tmp_path, port, user_fmu):
    """The bridge's default ROS side: it connects to the router (a Zenoh router like rmw_zenohd, on loopback)
    and listens for peers; a node that knows only the router finds it in the graph and gets its topics."""
    router_port = free_port()
    settings = zenoh.Config()
    settings.insert_json5("mode", '"router"')
    settings.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{router_port}"]))
    settings.insert_json5("scouting/multicast/enabled", "false")
    config, bridged = tmp_path / "client.json5", tmp_path / "bridge.json"
    with zenoh.open(settings):
        bridge = _start("ros2", "bridge", "hallway", "--client-config", str(config), "--ros-connect",
                        f"tcp/127.0.0.1:{router_port}", "--summary-json", str(bridged))
        node = twin = None
        try:
            node = RosNode("driver", f"tcp/127.0.0.1:{router_port}", listen=("tcp/127.0.0.1:0",))
            node.wait_for_bridge("twin_bridge")
            twin = _start("run", "hallway", "--policy", "external", "--zenoh-port", str(port), "--client-config",
                          str(config), "--steps", "60")
            (_, twin_err), (_, bridge_err) = _finish(twin, bridge)
        finally:
            _clean_up(node, bridge, twin)
    assert twin.returncode == 0, twin_err
    assert bridge.returncode == 0, bridge_err
    report = json.loads(bridged.read_text())
    assert len(node.received["/joint_states"]) >= 50 and report["received"]["/cmd_vel"] >= 40
    assert "/driver" in report["ros_nodes"]
