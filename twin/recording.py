"""A run's messages recorded to MCAP (`twin run ... --record FILE.mcap`), the format Foxglove and the `mcap`
CLI open, and read back for `twin replay`.

Channels, every message JSON (message encoding "json") with its JSON Schema attached (schema encoding
"jsonschema", twin.transport.schema):

    /twin/clock                   clock     after initialisation (tick 0) and after every tick
    /twin/<participant>/outputs   values    each participant's outputs at that tick: what the trajectory hash
                                            covers, so a recording replays to the run's hash
    /twin/summary                 summary   the run's summary, once, at the end

A message's log time is its simulated time, tick x step, in nanoseconds.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Iterator

from twin.errors import TwinError
from twin.master import Master, Observer
from twin.transport.schema import message_schema

SUMMARY_SCHEMA = {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "a twin run's summary",
                  "type": "object", "required": ["steps", "trajectory_sha256"]}


_ENCODER = json.JSONEncoder(separators=(",", ":"))  # NaN as the hash writes it: replayed the same


def _json(value: Any) -> bytes:
    return _ENCODER.encode(value).encode()


class McapRecorder(Observer):
    """Writes every tick's clock and outputs to `path`; finish(summary) ends the file with the summary."""

    def __init__(self, path: str | Path, metadata: dict[str, str]) -> None:
        from mcap.writer import CompressionType, Writer

        self.path = Path(path)
        self._file = self.path.open("wb")
        # Uncompressed: zstd took a third of the recorder's time a tick (`mcap compress` shrinks a file after)
        self._writer = Writer(self._file, compression=CompressionType.NONE)
        self._writer.start(profile="", library="twin")
        self._writer.add_metadata("twin", metadata)  # what the run was: its scenario and configuration
        schemas = {kind: self._writer.register_schema(f"twin.{kind}", "jsonschema", _json(schema)) for kind, schema
                   in (("clock", message_schema("clock")), ("values", message_schema("values")),
                       ("summary", SUMMARY_SCHEMA))}
        self._schemas, self._channels = schemas, {}
        self._channel("/twin/clock", "clock")
        self._step_ns = 0

    def _channel(self, topic: str, kind: str) -> int:
        if topic not in self._channels:
            self._channels[topic] = self._writer.register_channel(topic, "json", self._schemas[kind])
        return self._channels[topic]

    def _put(self, topic: str, kind: str, tick: int, message: dict) -> None:
        at = tick * self._step_ns
        self._writer.add_message(self._channel(topic, kind), log_time=at, publish_time=at, data=_json(message))

    def on_start(self, master: Master) -> None:
        self._step_ns = master.clock.step_ns
        self._record(master, 0)

    def on_tick(self, master: Master, tick: int) -> None:
        self._record(master, tick)

    def _record(self, master: Master, tick: int) -> None:
        self._put("/twin/clock", "clock", tick, {"v": 1, "type": "clock", "tick": tick, "time": master.time,
                                                 "step": master.clock.step})
        for name, values in master.outputs.items():
            self._put(f"/twin/{name}/outputs", "values", tick, {"v": 1, "type": "values", "participant": name,
                                                                "tick": tick, "time": master.time,
                                                                "values": values})

    def finish(self, summary: dict[str, Any] | None, tick: int) -> None:
        """Ends the file, with the summary if there is one (a run that failed early has none)."""
        if self._file.closed:
            return
        if summary is not None:
            self._put("/twin/summary", "summary", tick, summary)
        self._writer.finish()
        self._file.close()


def read_recording(path: str | Path) -> tuple[dict[str, str], list[dict], dict[int, dict[str, dict]], dict | None]:
    """(the run's metadata, clock messages, tick -> participant -> outputs, summary or None) of a recording."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    metadata, clock, outputs, summary = {}, [], {}, None
    try:
        with Path(path).open("rb") as file:
            reader = make_reader(file)
            metadata = next((m.metadata for m in reader.iter_metadata() if m.name == "twin"), {})
            for _, channel, message in reader.iter_messages(log_time_order=False):
                data = json.loads(message.data)
                if channel.topic == "/twin/clock":
                    clock.append(data)
                elif channel.topic == "/twin/summary":
                    summary = data
                elif channel.topic.endswith("/outputs"):
                    outputs.setdefault(data["tick"], {})[data["participant"]] = data["values"]
    except FileNotFoundError:
        raise TwinError(f"no recording at {path}") from None
    except (McapError, OSError, ValueError, KeyError, TypeError) as error:
        raise TwinError(f"{path} is not a twin recording: {error.__class__.__name__}: {error}") from None
    if not clock or "scenario" not in metadata:
        raise TwinError(f"{path} is not a twin recording: it has no /twin/clock messages or no twin metadata")
    return metadata, clock, outputs, summary


def ticks(clock: list[dict], outputs: dict[int, dict[str, dict]]) -> Iterator[tuple[int, float, dict]]:
    """(tick, time, every participant's outputs) of a recording, tick 0 first."""
    for message in sorted(clock, key=lambda m: m["tick"]):
        yield message["tick"], message["time"], outputs.get(message["tick"], {})
