"""The hallway scenario end to end, and its demonstrator and metrics."""

import pytest

from tests.helpers import run_summary
from twin.scenarios.hallway.demonstrator import (
    ASIDE,
    BLOCKING,
    GREETING,
    GUIDING,
    STEPPING_ASIDE,
    STOPPED,
    Demonstrator,
)
from twin.scenarios.hallway.metrics import match

EVENTS = ("block", "guide", "greet")


@pytest.fixture(scope="module")
def scripted(tmp_path_factory, user_fmu):
    return [run_summary(tmp_path_factory.mktemp(f"hallway{seed}"), "hallway", "--seed", str(seed)) for seed in (1, 2)]


def test_scripted_policy_gets_down_the_corridor_and_handles_the_events(scripted):
    for summary in scripted:
        assert summary["time_to_goal_s"] is not None and summary["time_to_goal_s"] < 90
        assert summary["collisions"] == 0
        assert summary["events_presented"] == {e: 1 for e in EVENTS}
        assert sum(summary["events_handled"].values()) >= 2


def test_summary_reports_sounds_against_the_demonstrator(scripted):
    summary = scripted[0]
    for field in ("events_presented", "events_handled", "sound_precision", "sound_recall", "collisions",
                  "time_to_goal_s", "steps", "real_time_factor", "episode_return", "can_frames_sent",
                  "policy_timeouts", "trajectory_sha256"):
        assert field in summary
    assert set(summary["sound_recall"]) == {"no_sound", "happy", "hello", "oops", "oh_surprised_block",
                                            "request_assistance", "thankyou-bye"}
    assert summary["sound_recall"]["no_sound"] > 0.9  # mostly silent, like the study's researcher
    # wheel commands and encoder frames: 2 + 2 a tick
    assert summary["can_frames_sent"] == 4 * summary["steps"] + 2 and summary["can_frames_rejected"] == 0


def test_random_policy_does_worse(tmp_path, scripted, user_fmu):
    summary = run_summary(tmp_path, "hallway", "--seed", "1", "--policy", "random")
    assert summary["episode_return"] < scripted[0]["episode_return"]
    assert summary["time_to_goal_s"] is None or summary["time_to_goal_s"] > scripted[0]["time_to_goal_s"]
    # it plays a sound nearly every step: precisely wrong
    for sound in ("hello", "request_assistance", "oops"):
        assert summary["sound_precision"][sound] < 0.2


def test_pedestrians_flag_sets_the_count(tmp_path, user_fmu):
    assert run_summary(tmp_path, "hallway", "--pedestrians", "4", "--steps", "50")["pedestrians"] == 4


def test_match_pairs_sounds_within_the_window():
    assert match([10, 50], [12, 80], window=3) == 1
    assert match([10, 11], [10], window=5) == 1  # one label, matched once
    assert match([], [5], window=5) == 0


def user(state, x=5.0, stop=False, greets=0):
    return {"hallway.person0.state": state, "hallway.person0.x": x, "hallway.person0.y": 0.0,
            "hallway.sudden_stop": stop, "hallway.events_handled_greet": greets}


def own_run(answers):
    """The demonstrator in its own run, as a function of the FMU's outputs: the robot at x = 4, and each sound
    it chose beginning at once (`sound_started` the next step: its speaker is free whenever it speaks)."""
    demonstrator, last = Demonstrator(0.1, answers), [0]

    def label(outputs):
        last[0] = demonstrator.label(outputs, {"pose_x": 4.0, "pose_y": 0.0, "sound_started": last[0]})
        return last[0]
    return label


@pytest.mark.parametrize("answers", ["onset", "state"])
def test_demonstrator_labels_the_events_like_the_studys_researcher(answers):
    label = own_run(answers)
    assert label(user(GREETING)) == 2  # hello
    labels = [label(user(9, greets=1)) for _ in range(25)]
    assert labels.count(6) == 1 and labels.index(6) == 19  # thankyou-bye 2 s later
    label = own_run(answers)
    assert label(user(BLOCKING, x=8.0)) == 0  # not met yet
    assert label(user(BLOCKING, x=5.5)) == 4  # oh_surprised_block on meeting
    labels = [label(user(BLOCKING, x=5.5)) for _ in range(60)]
    assert [i for i, s in enumerate(labels) if s == 5] == [14, 54]  # request_assistance at 1.5 s, then every 4 s
    label(user(STEPPING_ASIDE, x=5.5))
    assert label(user(ASIDE, x=5.5)) == 6
    label = own_run(answers)
    assert label(user(GUIDING, stop=True)) == 3  # oops
    assert [label(user(STOPPED)) for _ in range(30)] == [0] * 30  # heard: nothing more due


def test_the_state_demonstrator_answers_what_the_person_has_not_heard():
    """States a learner leads to: its hello or oops began a step too early and was lost, its one request left
    the person in the way. "onset" labels them no_sound; "state" the sound still due."""
    robot = {"pose_x": 4.0, "pose_y": 0.0, "sound_started": 0}  # nothing the person heard
    for answers, greeting, stop, block in (("onset", [2, 0, 0, 0], [3] + [0] * 35, [14, 54]),
                                           ("state", [2, 2, 2, 2], [3] * 29 + [0] * 7, [*range(14, 20), 59])):
        d = Demonstrator(0.1, answers)
        assert [d.label(user(GREETING), robot) for _ in range(4)] == greeting
        d = Demonstrator(0.1, answers)
        assert [d.label(user(STOPPED, stop=i == 0), robot) for i in range(36)] == stop  # within the 3 s window
        d = Demonstrator(0.1, answers)
        d.label(user(BLOCKING, x=5.5), robot)
        heard = [{**robot, "sound_started": 5 if i == 20 else 0} for i in range(60)]  # one request, at 2.0 s
        labels = [d.label(user(BLOCKING, x=5.5), world) for world in heard]
        assert [i for i, s in enumerate(labels) if s == 5] == block  # "state": 4 s after the one heard
    d = Demonstrator(0.1, "state")
    d.label(user(GUIDING, stop=True), robot)
    excused = [d.label(user(STOPPED), {**robot, "sound_started": 3 if i == 4 else 0}) for i in range(10)]
    assert excused == [3] * 4 + [0] * 6  # an oops heard at the fifth step of the stop: no more
    with pytest.raises(ValueError, match="answers must be one of onset, state"):
        Demonstrator(0.1, "always")
