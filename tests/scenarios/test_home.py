"""The home-assistant scenario end to end, and eq. (2)."""

import pytest

from tests.helpers import run_summary
from twin import config as configuration
from twin.scenarios.home.actions import K, serves
from twin.scenarios.home.config import HomeConfig
from twin.scenarios.home.flat import HomeMap
from twin.scenarios.home.reward import EmotionReading, face_positivity, fuse, reward
from twin.scenarios.user_behaviour import OBJECT_ROOMS, OBJECTS, TASKS


@pytest.fixture(scope="module")
def scripted(tmp_path_factory, user_fmu):
    return [run_summary(tmp_path_factory.mktemp(f"home{seed}"), "home", "--seed", str(seed)) for seed in (2, 5)]


def overall(summary):
    return sum(summary["tasks_completed"].values()) / max(1, sum(summary["tasks_requested"].values()))


def test_scripted_policy_completes_most_tasks(scripted):
    for summary in scripted:
        assert sum(summary["tasks_requested"].values()) >= 5
        assert overall(summary) >= 0.5
    assert {t for s in scripted for t in TASKS if s["tasks_completed"][t]} == set(TASKS)  # every kind of task


def test_summary_fields(scripted):
    s = scripted[0]
    assert set(s["completion_rate"]) == set(TASKS)
    for summary in scripted:  # the scripted robot follows the intent changes of both runs, within the episode
        assert summary["intent_changes_followed"] >= 1
        assert 0.0 < summary["intent_change_latency_s"] < summary["sim_time_s"]
        every = [x for values in summary["intent_change_latencies_s"].values() for x in values]
        assert set(summary["intent_change_latencies_s"]) == set(TASKS)
        assert len(every) == summary["intent_changes_followed"]
        assert summary["intent_change_latency_s"] == pytest.approx(sum(every) / len(every))
        assert summary["policy_score"] is None  # the scripted robot gives no probabilities
    assert abs(s["feedback_fraction"] - 0.4) < 0.05  # moderate: 60 % of the feedback is lost
    for field in ("steps", "real_time_factor", "episode_return", "can_frames_sent", "policy_timeouts",
                  "trajectory_sha256"):
        assert field in s


def test_a_response_is_the_first_step_towards_the_new_request():
    user_room = HomeMap().room_of(*HomeMap().user)
    navigation, question, delivery = range(3)
    assert serves(navigation, 3, K["navigate"], 3, user_room) and not serves(navigation, 3, K["navigate"], 2, user_room)
    assert serves(question, 2, K["answer"], 2, user_room) and serves(question, 2, K["navigate"], user_room, user_room)
    assert not serves(question, 2, K["answer"], 1, user_room) and not serves(question, 2, K["chat"], -1, user_room)
    assert serves(delivery, 1, K["navigate"], OBJECT_ROOMS[1], user_room)
    assert serves(delivery, 1, K["pick"], 1, user_room)
    assert not serves(delivery, 1, K["pick"], 2, user_room) and not serves(delivery, 1, K["place"], -1, user_room)
    # a user model that does not say the request's target (the contract's optional home.request_target)
    assert serves(navigation, None, K["navigate"], 2, user_room) and serves(delivery, None, K["pick"], 3, user_room)
    assert serves(question, None, K["answer"], 0, user_room) and not serves(question, None, K["navigate"], 0, 4)


class _Master:
    """What HomeMetrics.on_tick reads of a master: the time and the user's and policy's outputs."""

    def __init__(self):
        self.time = 0.0
        self.outputs = {"user": {"home.intent_changes": 0, "home.request_active": True, "home.intent": 0,
                                 "home.request_target": 3, "home.feedback_present": False},
                        "policy": {"action_started": False, "action_kind": K["none"], "action_arg": -1}}

    def tick(self, time, user=(), **policy):
        self.time = time
        self.outputs["user"].update(user)
        self.outputs["policy"].update({"action_started": False, **policy})


def test_the_latency_runs_from_the_change_to_the_first_step_towards_the_new_request():
    from twin.scenarios.home.metrics import HomeMetrics

    metrics, master = HomeMetrics(HomeConfig()), _Master()
    metrics.on_start(master)
    script = [(1.0, {"home.intent_changes": 1}, {}),  # navigation to room 3 asked
              (1.5, {}, {"action_started": True, "action_kind": K["navigate"], "action_arg": 2}),  # elsewhere
              (3.2, {}, {"action_started": True, "action_kind": K["navigate"], "action_arg": 3}),  # there: 2.2 s
              (4.0, {"home.intent_changes": 2, "home.intent": 2, "home.request_target": 0}, {}),  # deliver object 0
              (5.0, {"home.intent_changes": 3, "home.intent": 0, "home.request_target": 2}, {}),  # overtaken
              (6.5, {}, {"action_started": True, "action_kind": K["navigate"], "action_arg": 2}),  # 1.5 s
              (7.0, {"home.intent_changes": 4, "home.request_target": 2}, {}),  # the drive under way serves it
              (8.0, {"home.intent_changes": 5, "home.request_active": False}, {})]  # no request: no latency
    for time, user, policy in script:
        master.tick(time, user, **policy)
        metrics.on_tick(master, int(time * 10))
    assert metrics.latencies["navigation"] == pytest.approx([2.2, 1.5])
    assert metrics.latencies["delivery"] == [] and metrics.already_served == 1


def test_random_policy_completes_less(tmp_path, scripted, user_fmu):
    summary = run_summary(tmp_path, "home", "--seed", "2", "--policy", "random")
    assert overall(summary) < overall(scripted[0])


@pytest.mark.parametrize("level, kept", [("light", 0.75), ("heavy", 0.15)])
def test_sparsity_flag(tmp_path, user_fmu, level, kept):
    summary = run_summary(tmp_path, "home", "--sparsity", level, "--steps", "600")
    assert summary["sparsity"] == level and abs(summary["feedback_fraction"] - kept) < 0.08


def test_fusion_renormalises_over_the_modalities_present():
    assert fuse(0.8, 0.2, 0.5) == pytest.approx(0.5 * 0.8 + 0.3 * 0.2 + 0.2 * 0.5)
    assert fuse(0.8, None, 0.5) == pytest.approx((0.5 * 0.8 + 0.2 * 0.5) / 0.7)
    assert fuse(None, None, 0.3) == pytest.approx(0.3)
    assert fuse(None, None, None) is None


def test_face_positivity_rises_with_a_smile():
    neutral = face_positivity([0, 0, 0, 0, 0, 0, 0])
    assert neutral == pytest.approx(0.5)
    assert face_positivity([0, 0, 0, 3, 4, 0, 0]) > 0.9 > neutral > face_positivity([0, 0, 3, 0, 0, 3, 0])


def observed(speech=None, face=None, semantic=None, **feedback):
    u = {"home.speech_missing": speech is None, "home.speech_emotion": speech or 0.0,
         "home.face_missing": face is None, "home.semantic_missing": semantic is None,
         "home.semantic_sentiment": semantic or 0.0,
         "home.feedback_present": feedback.get("present", True),
         "home.feedback_success": feedback.get("success", False),
         "home.feedback_load_change": feedback.get("load", 0.0), "home.feedback_idle": feedback.get("idle", False)}
    aus = face or [0.0] * 7
    u.update({f"home.{a}": v for a, v in zip(("au1", "au2", "au4", "au6", "au12", "au15", "au25"), aus)})
    return u


def test_emotion_is_smoothed_over_the_window():
    reading = EmotionReading(window=4)
    values = [reading.update(observed(speech=s)) for s in (1.0, 0.0, 1.0, 0.0, 0.0)]
    assert values == pytest.approx([1.0, 0.5, 2 / 3, 0.5, 0.25])
    assert reading.update(observed()) == pytest.approx(0.25)  # nothing observed: the reading holds


def test_reward_is_eq_2_on_the_steps_feedback_arrives():
    c = HomeConfig()
    u = observed(speech=0.9, success=True, load=0.2, idle=True)
    assert reward(c, u, 0.8) == pytest.approx(10.0 * 1 + 0.1 * (0.8 - 0.5) - 0.5 * 0.2 - 0.1 * 1)
    printed = configuration.replace(c, reward_success=1.0, reward_emotion=0.3, emotion_baseline=0.0)
    assert reward(printed, u, 0.8) == pytest.approx(1.0 * 1 + 0.3 * 0.8 - 0.5 * 0.2 - 0.1 * 1)  # as printed
    assert reward(c, observed(speech=0.9, present=False, success=True), 0.8) == 0.0


def test_the_flat_puts_each_object_in_the_room_the_user_model_expects():
    home = HomeMap()
    assert len(home.approach) == len(OBJECTS)
    assert [home.room_of(*spot[:2]) for spot in home.approach] == list(OBJECT_ROOMS)
