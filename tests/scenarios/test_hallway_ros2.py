"""The hallway's ROS 2 mapping (twin.scenarios.hallway.ros2): Twists to motions, sounds played once, what is
refused, and the state messages of a step."""

import math

import pytest

from twin.errors import TwinError
from twin.ros2 import messages
from twin.scenarios.hallway import observation
from twin.scenarios.hallway.ros2 import HallwayRos2, motion_of
from twin.scenarios.hallway.scenario import HallwayScenario
from twin.scenarios.user_behaviour import SOUNDS

DESCRIPTION = {"scenario": "hallway", "sounds": list(SOUNDS), "motions": ["go", "slow", "stop", "keep_right",
                                                                          "follow"]}


def twist(x=0.0, y=0.0, turn=0.0):
    return {"linear": {"x": x, "y": y, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": turn}}


@pytest.mark.parametrize("message, motion", [
    (twist(), "stop"), (twist(0.05), "stop"), (twist(-0.5), "stop"), (twist(0.05, turn=-1.0), "stop"),
    (twist(0.1), "slow"), (twist(0.42), "slow"), (twist(0.425), "go"), (twist(1.0), "go"),
    (twist(0.6, y=-0.1), "keep_right"), (twist(0.3, turn=-0.3), "keep_right"), (twist(0.6, turn=0.3), "go"),
])
def test_a_twist_selects_a_motion(message, motion):
    assert motion_of(message) == motion


def test_until_a_command_comes_the_robot_stops_silently():
    mapping = HallwayRos2()
    mapping.start(DESCRIPTION)
    assert mapping.decision() == {"sound": SOUNDS.index("no_sound"), "motion": 2}


def test_a_motion_holds_and_a_sound_plays_once():
    mapping = HallwayRos2()
    mapping.receive("twin/sound", {"data": "hello"})  # before the init: the twin's names are known already
    mapping.start(DESCRIPTION)
    mapping.receive("cmd_vel", twist(0.6))
    assert mapping.decision() == {"sound": SOUNDS.index("hello"), "motion": 0}
    assert mapping.decision() == {"sound": 0, "motion": 0}
    mapping.receive("twin/motion", {"data": "follow"})
    mapping.receive("twin/sound", {"data": "oops"})
    mapping.receive("twin/sound", {"data": "happy"})  # within one step: the later wins
    assert mapping.decision() == {"sound": SOUNDS.index("happy"), "motion": 4}
    assert mapping.report() == {"motions_received": {"go": 1, "follow": 1}, "sounds_sent": {"hello": 1, "happy": 1},
                                "sounds_superseded": 1, "last_motion": "follow"}
    assert mapping.summary_lines() == ["motions taken: go 1, follow 1 (the last: follow); sounds sent: hello 1, "
                                       "happy 1, 1 superseded by a later one"]


@pytest.mark.parametrize("topic, message, said", [
    ("twin/sound", {"data": "applause"}, "no sound 'applause'"),
    ("twin/motion", {"data": "fly"}, "no motion 'fly'"),
    ("cmd_vel", twist(math.nan), "non-finite"),
])
def test_what_the_robot_cannot_do_is_refused(topic, message, said):
    mapping = HallwayRos2()
    mapping.start(DESCRIPTION)
    with pytest.raises(ValueError, match=said):
        mapping.receive(topic, message)
    assert mapping.decision() == {"sound": 0, "motion": 2}


def test_another_scenario_or_other_names_are_refused_at_init():
    with pytest.raises(TwinError, match="this bridge speaks the hallway scenario; the twin runs 'home'"):
        HallwayRos2().start({**DESCRIPTION, "scenario": "home"})
    with pytest.raises(TwinError, match="lack follow"):
        HallwayRos2().start({**DESCRIPTION, "motions": ["go", "slow", "stop", "keep_right"]})


def test_a_step_becomes_the_standard_messages():
    mapping = HallwayScenario.ros2_mapping()
    mapping.start(DESCRIPTION)
    vector = [0.0] * observation.SIZE
    vector[observation.ODOMETRY] = [3.0, -0.5, math.pi / 2, 0.6, 0.1]
    vector[observation.BLOCKED], vector[observation.AHEAD], vector[observation.SPEAKING] = 1.0, 1.25, 0.0
    vector[0:4] = [320.0, 240.0, 2.5, 0.9]
    state = mapping.state(12, 1_200_000_000, {"observation": vector, "joint_position": [1.0, 2.0],
                                               "joint_velocity": [6.0, 6.5]})
    assert list(state) == list(HallwayRos2.publications)
    for topic, message in state.items():  # every message encodes as its topic's type and reads back
        kind = HallwayRos2.publications[topic]
        assert kind.decode(kind.encode(message))
    joints = messages.JOINT_STATE.decode(messages.JOINT_STATE.encode(state["joint_states"]))
    assert joints["name"] == ["wheel_left", "wheel_right"] and joints["velocity"] == [6.0, 6.5]
    assert joints["header"]["stamp"] == {"sec": 1, "nanosec": 200_000_000}
    odom = state["odom"]
    assert odom["pose"]["pose"]["position"] == {"x": 3.0, "y": -0.5, "z": 0.0}
    assert odom["pose"]["pose"]["orientation"]["z"] == pytest.approx(math.sqrt(0.5))
    assert odom["twist"]["twist"] == {"linear": {"x": 0.6}, "angular": {"z": 0.1}}
    assert state["twin/blocked_path"] == {"data": True} and state["twin/obstacle_ahead"] == {"data": 1.25}
    assert state["twin/keypoints"]["data"][:4] == [320.0, 240.0, 2.5, 0.9]
    assert state["/clock"] == {"clock": {"sec": 1, "nanosec": 200_000_000}}
