"""`twin run --record` writes MCAP with JSON Schemas on its channels (the outputs, CAN frames with their
DBC signals, the policy's observations and decisions, its service queries, the scene); `twin replay`
rebuilds the summary from the recording alone, to the run's trajectory hash, refuses a recording that was
changed, writes the Meshcat replay and re-scores another policy on the recorded observations."""

import json
import subprocess
import sys

import cantools
import jsonschema
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

import robots
from tests.helpers import REPO, run_twin
from twin.transport.session import endpoint, free_port

TOPICS = {"/twin/clock", "/twin/user/outputs", "/twin/policy/outputs", "/twin/world/outputs", "/twin/summary",
          "/twin/can/reaching", "/twin/world/scene", "/twin/world/poses", "/twin/policy/observation",
          "/twin/policy/decision"}


def _record(tmp_path, scenario, steps, *extra):
    recording, summary = tmp_path / f"{scenario}.mcap", tmp_path / f"{scenario}.json"
    run_twin("run", scenario, "--steps", str(steps), "--record", str(recording), "--summary-json", str(summary),
             *extra, check=True, timeout=300)
    return recording, json.loads(summary.read_text())


@pytest.fixture(scope="module")
def reaching(tmp_path_factory):
    """A recorded reaching run of 60 steps (scripted), and its summary."""
    return _record(tmp_path_factory.mktemp("reaching"), "reaching", 60)


def _messages(recording):
    with recording.open("rb") as file:
        yield from make_reader(file).iter_messages()


@pytest.mark.parametrize("scenario, steps", [("reaching", 300), ("hallway", 200), ("home", 200)])
def test_a_recording_replays_to_the_runs_summary_and_hash(tmp_path, scenario, steps):
    recording, summary = _record(tmp_path, scenario, steps)
    replayed = tmp_path / "replayed.json"
    result = run_twin("replay", str(recording), "--summary-json", str(replayed), check=True)
    assert f"{steps} steps replayed to trajectory {summary['trajectory_sha256']}, the run's; every rebuilt figure " \
           f"is the recorded one" in result.stdout
    rebuilt = json.loads(replayed.read_text())
    assert rebuilt["trajectory_sha256"] == summary["trajectory_sha256"] and rebuilt["steps"] == steps
    assert rebuilt["episode_return"] == summary["episode_return"]
    assert rebuilt["replay"] == {"hash_checked": True, "hash_matches": True, "differing": []}


def test_every_message_is_valid_under_the_schema_on_its_channel(reaching):
    recording, summary = reaching
    topics, counts = set(), {}
    for schema, channel, message in _messages(recording):
        assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
        jsonschema.validate(json.loads(message.data), json.loads(schema.data))
        topics.add(channel.topic)
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
    assert topics == TOPICS
    assert counts["/twin/policy/observation"] == counts["/twin/policy/decision"] == summary["policy_decisions"] == 60
    assert counts["/twin/clock"] == counts["/twin/can/reaching"] == 61 and counts["/twin/world/scene"] == 1
    assert 0 < summary["recording"]["recorder_cpu_share"] < 1  # what recording cost, within the run


def test_a_runs_trajectory_is_the_same_with_and_without_a_recording(tmp_path, reaching):
    _, summary = reaching
    out = tmp_path / "unrecorded.json"
    run_twin("run", "reaching", "--steps", "60", "--summary-json", str(out), check=True)
    assert json.loads(out.read_text())["trajectory_sha256"] == summary["trajectory_sha256"]


@pytest.mark.parametrize("scenario, flags", [("reaching", ["--policy-process"]),
                                            ("hallway", ["--policy-process", "--fmu-process"])])
def test_a_policy_in_its_own_process_is_recorded_as_in_the_masters(tmp_path, scenario, flags):
    """What the policy saw and decided is recorded in its host process and brought in its replies: every
    message the same, byte for byte, as when it runs in the master's process, and the same trajectory."""
    (tmp_path / "here").mkdir(), (tmp_path / "apart").mkdir()
    here, here_summary = _record(tmp_path / "here", scenario, 80)
    apart, apart_summary = _record(tmp_path / "apart", scenario, 80, *flags)
    assert apart_summary["trajectory_sha256"] == here_summary["trajectory_sha256"]

    def messages(recording):
        kept = {}
        for _, channel, message in _messages(recording):
            kept.setdefault(channel.topic, []).append((message.log_time, message.data))
        return kept

    recorded_here, recorded_apart = messages(here), messages(apart)
    for topic in ("/twin/policy/observation", "/twin/policy/decision", "/twin/policy/outputs"):
        assert recorded_apart[topic] == recorded_here[topic], topic
    assert len(recorded_apart["/twin/policy/observation"]) == 80


def test_every_can_frame_is_recorded_with_the_signals_the_dbc_gives(reaching):
    recording, summary = reaching
    db = cantools.database.load_file(str(robots.path("arm.dbc")))
    frames = 0
    for _, channel, message in _messages(recording):
        if channel.topic != "/twin/can/reaching":
            continue
        data = json.loads(message.data)
        for frame in data["frames"]:
            spec = db.get_message_by_frame_id(frame["id"])
            assert frame["message"] == spec.name and not frame["extended"]
            assert frame["signals"] == spec.decode(bytes.fromhex(frame["data"]), decode_choices=False)
            frames += 1
        # after the first tick: the policy's four torque commands and the arm's four encoder reports
        if data["tick"] > 0:
            assert sorted(f["message"].split("_")[0] for f in data["frames"]) == ["JointState"] * 4 + \
                ["TorqueCommand"] * 4
    assert frames == summary["can_frames_sent"]


def test_the_meshcat_replay_of_a_recording_is_the_runs_own(tmp_path, monkeypatch):
    """`twin replay --html` writes, from the recording alone, the file `twin run --html` wrote (Meshcat's
    object ids aside: they are random, so both are numbered here)."""
    import itertools

    import meshcat.geometry

    from twin.scenarios import replay
    from twin.scenarios.run import RunOptions, run_scenario

    def numbered():
        counter = itertools.count()
        monkeypatch.setattr(meshcat.geometry.uuid, "uuid1", lambda: f"object-{next(counter)}")

    live, replayed, recording = tmp_path / "live.html", tmp_path / "replayed.html", tmp_path / "run.mcap"
    numbered()
    run_scenario(RunOptions(scenario="hallway", steps=30, html=str(live), record=str(recording)), quiet=True)
    numbered()
    assert replay.html(recording, replayed) == 31
    assert replayed.read_bytes() == live.read_bytes()


def test_replay_html_writes_a_self_contained_file(tmp_path, reaching):
    recording, _ = reaching
    page = tmp_path / "replay.html"
    result = run_twin("replay", str(recording), "--html", str(page), check=True)
    assert "the run's" in result.stdout and f"wrote the Meshcat replay (31 frames) to {page}" in result.stdout
    text = page.read_text()
    assert text.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in text and "set_animation" not in text[:100]
    assert "src=\"http" not in text and "<script src" not in text  # nothing to fetch: the viewer is inline


def test_the_recorded_policy_agrees_with_itself_and_a_random_one_does_not(tmp_path, reaching):
    recording, _ = reaching
    scored = tmp_path / "scored.json"
    result = run_twin("replay", str(recording), "--policy", "scripted", "--summary-json", str(scored), check=True)
    assert "--policy scripted agrees with the recorded policy (scripted) on 1.000 of its 60 decisions" in result.stdout
    same = json.loads(scored.read_text())
    assert same["agreement"] == 1.0 and set(same["per_dimension"]) == {f"torque[{i}]" for i in range(4)}
    assert all(d == {"agreement": 1.0, "mean_abs_difference": 0.0} for d in same["per_dimension"].values())
    run_twin("replay", str(recording), "--policy", "random", "--summary-json", str(scored), check=True)
    other = json.loads(scored.read_text())
    assert other["agreement"] < 0.5 and all(d["mean_abs_difference"] > 0 for d in other["per_dimension"].values())


def test_a_hallway_recording_is_rescored_by_sound_and_motion(tmp_path):
    recording, _ = _record(tmp_path, "hallway", 80)
    from twin.scenarios.replay import rescore

    assert rescore(recording, "scripted")["agreement"] == 1.0
    random = rescore(recording, "random")
    assert set(random["per_dimension"]) == {"sound", "motion"} and random["agreement"] < 1.0


def test_a_served_policys_queries_and_replies_are_recorded_and_its_agent_rescores_them(tmp_path):
    agent = REPO / "tests" / "fixtures" / "agents" / "reaching-ppo"
    listen = endpoint(free_port())
    service = subprocess.Popen([sys.executable, "-m", "twin_cli", "policy", "serve", str(agent), "--name", "recorded",
                                "--listen", listen, "--config", str(tmp_path / "service.json5")], cwd=REPO,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert "serving" in service.stdout.readline(), service.stderr.read()
        recording, summary = _record(tmp_path, "reaching", 20, "--policy", "service:recorded", "--service-endpoint",
                                     listen, "--service-config", str(tmp_path / "service.json5"))
    finally:
        service.terminate()
        service.communicate(timeout=30)
    assert summary["policy_service_misses"] == 0
    found = {}
    for schema, channel, message in _messages(recording):
        if channel.topic.startswith("/twin/policy/service/"):
            data = json.loads(message.data)
            jsonschema.validate(data, json.loads(schema.data))
            found.setdefault(channel.topic, []).append(data)
    queries, replies = found["/twin/policy/service/query"], found["/twin/policy/service/reply"]
    assert len(queries) == len(replies) == 20 and [q["tick"] for q in queries] == [r["tick"] for r in replies]
    result = run_twin("replay", str(recording), "--policy", str(agent), check=True)
    assert "on 1.000 of its 20 decisions" in result.stdout


def _rewrite(recording, changed, metadata=None, change=None):
    """A copy of a recording, its metadata and messages changed."""
    with recording.open("rb") as source, changed.open("wb") as target:
        reader, writer = make_reader(source), Writer(target)
        writer.start()
        for record in reader.iter_metadata():
            writer.add_metadata(record.name, {**record.metadata, **(metadata or {})})
        schemas, channels = {}, {}
        for schema, channel, message in reader.iter_messages():
            if schema.id not in schemas:
                schemas[schema.id] = writer.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = writer.register_channel(channel.topic, channel.message_encoding,
                                                               schemas[schema.id])
            data = json.loads(message.data)
            if change:
                change(channel.topic, data)
            writer.add_message(channels[channel.id], message.log_time, json.dumps(data).encode(),
                               message.publish_time)
        writer.finish()
    return changed


def test_a_changed_recording_is_refused(tmp_path, reaching):
    def nudge(topic, data):
        if topic == "/twin/world/outputs" and data["tick"] == 20:
            key = next(k for k, v in data["values"].items() if isinstance(v, float))
            data["values"][key] += 1e-9  # one value, a little

    changed = _rewrite(reaching[0], tmp_path / "changed.mcap", change=nudge)
    result = run_twin("replay", str(changed))
    assert result.returncode == 1 and "the recording replays to trajectory" in result.stderr
    assert "it was changed or cut short" in result.stderr and "Traceback" not in result.stderr


def test_what_is_not_a_recording_is_one_line(tmp_path):
    other = tmp_path / "other.mcap"
    other.write_text("not mcap")
    result = run_twin("replay", str(other))
    assert result.returncode == 1 and "is not a twin recording" in result.stderr and "Traceback" not in result.stderr
    result = run_twin("replay", str(tmp_path / "missing.mcap"))
    assert result.returncode == 1 and "no recording at" in result.stderr


def test_a_recording_of_another_version_is_one_line(tmp_path, reaching):
    recording, _ = reaching
    config = json.loads(next(m.metadata for m in make_reader(recording.open("rb")).iter_metadata())["config"])
    older = _rewrite(recording, tmp_path / "older.mcap", {"config": json.dumps({**config, "retired_setting": 1})})
    result = run_twin("replay", str(older))
    assert result.returncode == 1 and "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert "was recorded with a reaching configuration this twin's reaching scenario does not take" in result.stderr
    later = _rewrite(recording, tmp_path / "later.mcap", {"recording_format": "99"})
    result = run_twin("replay", str(later), "--policy", "scripted")
    assert result.returncode == 1 and "is a recording of format 99" in result.stderr


def test_rescoring_where_the_scenario_or_the_policy_does_not_allow_it_is_one_line(tmp_path, reaching):
    recording, _ = _record(tmp_path, "home", 20)
    result = run_twin("replay", str(recording), "--policy", "random")
    assert result.returncode == 1 and "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert "re-scoring another policy does not apply to the home scenario" in result.stderr
    result = run_twin("replay", str(reaching[0]), "--policy", "service:elsewhere")
    assert result.returncode == 1 and "re-scoring runs offline" in result.stderr
