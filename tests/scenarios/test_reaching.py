"""The reaching scenario end to end: the scripted policy touches targets; the summary and replay are complete."""

import json

import pytest

from tests.helpers import run_summary, run_twin

SUMMARY_FIELDS = {
    "steps", "sim_time_s", "wall_time_s", "real_time_factor", "episode_return", "targets_presented", "targets_touched",
    "mean_steps_to_touch", "hand_x_at_isi_end", "can_frames_sent", "can_frames_rejected", "can_bus_load",
    "policy_timeouts", "trajectory_sha256",
}


@pytest.fixture(scope="module")
def episode(tmp_path_factory, user_fmu):
    out = tmp_path_factory.mktemp("episode")
    result = run_twin("run", "reaching", "--seed", "3", "--html", str(out / "replay.html"),
                      "--summary-json", str(out / "summary.json"), check=True)
    return result, json.loads((out / "summary.json").read_text()), out / "replay.html"


def test_scripted_policy_touches_most_targets_in_an_episode(episode):
    _, summary, _ = episode
    assert summary["steps"] == 4000 and summary["sim_time_s"] == pytest.approx(80.0)
    assert summary["targets_presented"] >= 40
    assert summary["targets_touched"] >= 0.8 * summary["targets_presented"]
    assert 1 <= summary["mean_steps_to_touch"] <= 200
    assert summary["episode_return"] > 0.8 * summary["targets_touched"] - 1.0


def test_summary_has_every_field(episode):
    result, summary, _ = episode
    assert SUMMARY_FIELDS <= set(summary)
    assert set(summary["hand_x_at_isi_end"]) == {"first_half", "second_half"}
    assert len(summary["trajectory_sha256"]) == 64 and summary["trajectory_sha256"] in result.stdout
    assert "targets touched" in result.stdout


def test_can_figures_are_those_of_the_frames_sent(episode):
    _, summary, _ = episode
    # 4 torque and 4 encoder frames a tick, encoder frames once more at t=0.
    assert summary["can_frames_sent"] == 8 * 4000 + 4
    assert summary["can_frames_rejected"] == 0
    bits_per_frame = summary["can_bus_load"] * 1e6 * summary["sim_time_s"] / summary["can_frames_sent"]
    assert 47 + 8 * 4 <= bits_per_frame <= 160
    assert summary["policy_timeouts"] == 0


def test_scripted_policy_rests_at_the_centre(episode):
    _, summary, _ = episode
    for half in ("first_half", "second_half"):
        assert abs(summary["hand_x_at_isi_end"][half]) < 1.0  # study units; targets are at +-9


def test_html_replay_is_self_contained(episode):
    _, _, replay = episode
    html = replay.read_text()
    assert html.startswith("<!DOCTYPE html>")
    assert "new MeshCat.Viewer" in html
    assert html.count('fetch("data:application/octet-binary;base64,') > 10  # scene and animation, inlined
    assert "<script src=" not in html and "<link " not in html
    assert replay.stat().st_size > 500_000  # the viewer itself is inlined


def test_random_policy_touches_few_targets(user_fmu, tmp_path):
    summary = run_summary(tmp_path, "reaching", "--policy", "random", "--steps", "1000")
    assert summary["targets_touched"] <= 0.5 * summary["targets_presented"]
    assert summary["episode_return"] < 2.0
