"""`twin run --record` writes MCAP with the protocol's JSON Schemas on its channels; `twin replay` rebuilds
the summary from the recording alone, to the run's trajectory hash, and refuses a recording that was
changed."""

import json

import jsonschema
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

from tests.helpers import run_twin


def _record(tmp_path, scenario, steps):
    recording, summary = tmp_path / f"{scenario}.mcap", tmp_path / f"{scenario}.json"
    run_twin("run", scenario, "--steps", str(steps), "--record", str(recording), "--summary-json", str(summary),
             check=True, timeout=300)
    return recording, json.loads(summary.read_text())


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


def test_every_message_is_valid_under_the_schema_on_its_channel(tmp_path):
    recording, _ = _record(tmp_path, "reaching", 50)
    topics = set()
    with recording.open("rb") as file:
        for schema, channel, message in make_reader(file).iter_messages():
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            jsonschema.validate(json.loads(message.data), json.loads(schema.data))
            topics.add(channel.topic)
    assert topics == {"/twin/clock", "/twin/user/outputs", "/twin/policy/outputs", "/twin/world/outputs",
                      "/twin/summary"}


def test_a_changed_recording_is_refused(tmp_path):
    recording, _ = _record(tmp_path, "reaching", 50)
    changed = tmp_path / "changed.mcap"
    with recording.open("rb") as source, changed.open("wb") as target:
        reader, writer = make_reader(source), Writer(target)
        writer.start()
        for record in reader.iter_metadata():
            writer.add_metadata(record.name, record.metadata)
        schemas, channels = {}, {}
        for schema, channel, message in reader.iter_messages():
            if schema.id not in schemas:
                schemas[schema.id] = writer.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = writer.register_channel(channel.topic, channel.message_encoding,
                                                               schemas[schema.id])
            data = json.loads(message.data)
            if channel.topic == "/twin/world/outputs" and data["tick"] == 20:
                key = next(k for k, v in data["values"].items() if isinstance(v, float))
                data["values"][key] += 1e-9  # one value, a little
            writer.add_message(channels[channel.id], message.log_time, json.dumps(data).encode(),
                               message.publish_time)
        writer.finish()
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
