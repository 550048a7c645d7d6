"""The same seed gives the same trajectory, bit for bit, wherever the participants run."""

import pytest

from tests.helpers import run_summary

PLACEMENTS = {
    "in-process": [],
    "fmu-process": ["--fmu-process"],
    "policy-process": ["--policy-process"],
    "both": ["--fmu-process", "--policy-process"],
}


# Runs long enough for the people's events (hallway) and several intent changes (home).
RUNS = {
    "reaching-scripted": ["reaching", "--policy", "scripted"],
    "reaching-random": ["reaching", "--policy", "random"],
    "hallway": ["hallway", "--pedestrians", "3"],
    "home": ["home", "--sparsity", "heavy"],
}


def trajectory(tmp_path, port, *args, scenario="reaching"):
    return run_summary(tmp_path, scenario, "--steps", "300", "--zenoh-port", str(port), *args)


@pytest.mark.parametrize("run", RUNS)
def test_hash_is_placement_independent(tmp_path, user_fmu, run):
    from twin.transport.session import free_port

    scenario, *args = RUNS[run]
    summaries = {name: trajectory(tmp_path, free_port(), "--seed", "11", *args, *flags, scenario=scenario)
                 for name, flags in PLACEMENTS.items()}
    hashes = {name: s["trajectory_sha256"] for name, s in summaries.items()}
    assert len(set(hashes.values())) == 1, hashes
    assert all(s["policy_timeouts"] == 0 and s["can_frames_rejected"] == 0 for s in summaries.values())


def test_another_seed_gives_another_trajectory(tmp_path, user_fmu, port):
    a = trajectory(tmp_path, port, "--seed", "1", "--policy", "random")
    b = trajectory(tmp_path, port, "--seed", "2", "--policy", "random")
    assert a["trajectory_sha256"] != b["trajectory_sha256"]
