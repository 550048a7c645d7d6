"""A run's messages recorded to MCAP (`twin run ... --record FILE.mcap`), the format Foxglove and the `mcap`
CLI open, and read back for `twin replay`.

Channels, every message JSON (message encoding "json") with its JSON Schema attached (schema encoding
"jsonschema"):

    /twin/clock                   clock     after initialisation (tick 0) and after every tick
    /twin/<participant>/outputs   values    each participant's outputs at that tick: what the trajectory hash
                                            covers, so a recording replays to the run's hash
    /twin/summary                 summary   the run's summary, once, at the end

and the channels of the run's taps (Tap: what the outputs do not hold), e.g. the CAN frames of each bus
(twin.can.tap), what the policy saw and decided (twin.policy.tap), the scene a viewer draws (twin.viz.tap).
A message's log time is its simulated time, tick x step, in nanoseconds.

Cost: the outputs are written as the very text the trajectory hash covered (TrajectoryHash.texts), every
message is JSON text made once, and the file is uncompressed (zstd took a third of the recorder's time a
tick; `mcap compress` shrinks a file after).
"""

from __future__ import annotations

import json
import struct
import time as clock
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Iterator

import orjson

from twin.errors import TwinError
from twin.master import Master, Observer
from twin.observers import TrajectoryHash, outputs_text
from twin.transport.schema import message_schema

FORMAT = "2"  # the recording's layout (metadata "recording_format"): 2 added the taps' channels
SUMMARY_SCHEMA = {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "a twin run's summary",
                  "type": "object", "required": ["steps", "trajectory_sha256"]}


_ENCODER = json.JSONEncoder(separators=(",", ":"))  # NaN as the hash writes it: replayed the same


def _json(value: Any) -> bytes:
    return _ENCODER.encode(value).encode()


def json_text(value: Any) -> str:
    """Compact JSON text of a value, as Python's json writes it (and the trajectory hash)."""
    return _ENCODER.encode(value)


def fast_text(value: Any) -> str:
    """Compact JSON text of a value (numpy arrays too) by orjson, for the taps' many numbers: a twentieth of
    json's time. Numbers read back to the same floats (shortest round-trip text, if not always the same
    characters as Python's); a non-finite number, which JSON has not, is written null."""
    return orjson.dumps(value, option=orjson.OPT_SERIALIZE_NUMPY).decode()


class Tap:
    """A source of messages that the master's outputs do not hold, recorded on channels of its own.

    channels: topic -> (schema name, JSON Schema). take(master, tick): after initialisation (tick 0) and
    after every tick, the messages since the last call, as (topic, the tick the message belongs to, its JSON
    text). close(): at the end of the run.
    """

    channels: dict[str, tuple[str, dict]] = {}

    def take(self, master: Master, tick: int) -> Iterable[tuple[str, int, str]]:
        return ()

    def close(self) -> None:
        """Releases what the tap holds."""


_MESSAGE = struct.Struct("<BQHIQQ")  # an MCAP Message record's opcode, length, channel, sequence, log and publish time


class _Pieces:
    """mcap's RecordBuilder for a chunk, as a list of byte strings joined once when the chunk ends (the package's
    writes each record into a growing BytesIO, and patches each length in place)."""

    def __init__(self) -> None:
        self.pieces: list[bytes] = []
        self.count = 0
        self._start = 0

    def write(self, data) -> None:
        self.pieces.append(bytes(data))
        self.count += len(data)

    def start_record(self, opcode) -> None:
        self._start = len(self.pieces)
        self.write(struct.pack("<BQ", opcode, 0))

    def finish_record(self) -> None:
        first = self.pieces[self._start]
        length = sum(map(len, self.pieces[self._start + 1:]))
        self.pieces[self._start] = first[:1] + struct.pack("<Q", length)

    def write_prefixed_string(self, value: str) -> None:
        data = value.encode()
        self.write4(len(data))
        self.write(data)

    def write1(self, value: int) -> None:
        self.write(struct.pack("<B", value))

    def write2(self, value: int) -> None:
        self.write(struct.pack("<H", value))

    def write4(self, value: int) -> None:
        self.write(struct.pack("<I", value))

    def write8(self, value: int) -> None:
        self.write(struct.pack("<Q", value))

    def end(self) -> bytes:
        data = b"".join(self.pieces)
        self.pieces, self.count = [], 0
        return data


def _writer(file):
    """An uncompressed MCAP writer, the mcap package's, whose messages go into the chunk in one piece each and
    whose message indexes are written in one go: the same file as the package's own writer makes, at a
    fraction of its time a message. Where the package's internals are not the ones this knows (another
    version of it), the package's own writer."""
    from mcap.records import MessageIndex
    from mcap.writer import CompressionType, Writer

    class FastIndex(MessageIndex):
        def write(self, stream) -> None:
            flat = [number for record in self.records for number in record]
            stream.start_record(0x07)
            stream.write(struct.pack(f"<HI{len(flat)}Q", self.channel_id, 8 * len(flat), *flat))
            stream.finish_record()

    class FastWriter(Writer):
        def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0):
            stats, chunk = self._Writer__statistics, self._Writer__chunk_builder
            if stats.message_count == 0 or log_time < stats.message_start_time:
                stats.message_start_time = log_time
            if log_time > stats.message_end_time:
                stats.message_end_time = log_time
            stats.channel_message_counts[channel_id] += 1
            stats.message_count += 1
            if chunk.num_messages == 0 or log_time < chunk.message_start_time:
                chunk.message_start_time = log_time
            if log_time > chunk.message_end_time:
                chunk.message_end_time = log_time
            index = chunk.message_indices.get(channel_id)
            if index is None:
                index = chunk.message_indices[channel_id] = FastIndex(channel_id=channel_id, records=[])
            pieces = chunk.record_writer
            index.records.append((log_time, pieces.count))
            chunk.num_messages += 1
            pieces.pieces.append(_MESSAGE.pack(0x05, 22 + len(data), channel_id, sequence, log_time, publish_time))
            pieces.pieces.append(data)
            pieces.count += 31 + len(data)
            if pieces.count > self._Writer__chunk_size:
                self._Writer__finalize_chunk()

    writer = FastWriter(file, compression=CompressionType.NONE)
    try:
        chunk = writer._Writer__chunk_builder
        known = all(hasattr(chunk, name) for name in ("num_messages", "message_indices", "message_start_time",
                                                      "message_end_time", "record_writer")) \
            and hasattr(writer, "_Writer__statistics") and hasattr(writer, "_Writer__chunk_size") \
            and hasattr(writer, "_Writer__finalize_chunk")
    except AttributeError:
        known = False
    if not known:
        return Writer(file, compression=CompressionType.NONE)
    chunk.record_writer = _Pieces()
    return writer


class McapRecorder(Observer):
    """Writes every tick's clock, outputs and taps' messages to `path`; finish(summary) ends the file with the
    summary. hasher: the run's trajectory hash, observed before this recorder (its texts are written as they
    are); taps: more channels."""

    def __init__(self, path: str | Path, metadata: dict[str, str], taps: Iterable[Tap] = (),
                 hasher: TrajectoryHash | None = None) -> None:
        self.path = Path(path)
        self.taps, self.hasher = list(taps), hasher
        self._file = self.path.open("wb")
        self._writer = _writer(self._file)
        self._writer.start(profile="", library="twin")
        self._writer.add_metadata("twin", {**metadata, "recording_format": FORMAT})  # the scenario, its config
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        for kind, schema in (("clock", message_schema("clock")), ("values", message_schema("values")),
                             ("summary", SUMMARY_SCHEMA)):
            self._schema(f"twin.{kind}", schema)
        self._channel("/twin/clock", "twin.clock")
        self._channel("/twin/summary", "twin.summary")
        for tap in self.taps:
            for topic, (name, schema) in tap.channels.items():
                self._schema(name, schema)
                self._channel(topic, name)
        self._step_ns = 0
        self._step = 0.0
        self._started = self._ended = self._own = 0.0
        self._ticks = 0
        self._values: dict[str, tuple[int, str]] = {}  # participant -> its channel, the start of its messages
        self._add = self._writer.add_message

    def _schema(self, name: str, schema: dict) -> int:
        if name not in self._schemas:
            self._schemas[name] = self._writer.register_schema(name, "jsonschema", _json(schema))
        return self._schemas[name]

    def _channel(self, topic: str, schema: str) -> int:
        if topic not in self._channels:
            self._channels[topic] = self._writer.register_channel(topic, "json", self._schemas[schema])
        return self._channels[topic]

    def _put(self, topic: str, tick: int, text: str) -> None:
        at = tick * self._step_ns
        self._add(self._channels[topic], log_time=at, publish_time=at, data=text.encode())

    def on_start(self, master: Master) -> None:
        self._step_ns, self._step = master.clock.step_ns, master.clock.step
        self._record(master, 0)
        self._started, self._own, self._ticks = clock.thread_time(), 0.0, 0

    def on_tick(self, master: Master, tick: int) -> None:
        started = clock.thread_time()
        self._record(master, tick)
        self._ticks, self._ended = tick, clock.thread_time()
        self._own += self._ended - started

    def report(self) -> dict[str, Any]:
        """What recording cost: the recorder's CPU time a tick, and its share of the CPU time of the thread that
        stepped the run (from the first tick to the last: what the run would have saved without it, measured
        within the run, so other load on the machine does not move it as it moves two runs' speeds)."""
        if not self._ticks:
            return {}
        stepping = self._ended - self._started
        return {"recorder_cpu_us_per_step": 1e6 * self._own / self._ticks,
                "recorder_cpu_share": self._own / stepping if stepping > 0 else None}

    def _record(self, master: Master, tick: int) -> None:
        time, at, add, channels = master.time, tick * self._step_ns, self._add, self._channels
        add(channels["/twin/clock"], at, f'{{"v":1,"type":"clock","tick":{tick},"time":{time!r},'
                                         f'"step":{self._step!r}}}'.encode(), at)
        hasher = self.hasher
        texts = hasher.texts if hasher is not None and hasher.tick == tick else outputs_text(master.outputs)
        for name, text in texts.items():
            known = self._values.get(name)
            if known is None:
                known = self._values[name] = (self._channel(f"/twin/{name}/outputs", "twin.values"),
                                              f'{{"v":1,"type":"values","participant":{json_text(name)},"tick":')
            add(known[0], at, f'{known[1]}{tick},"time":{time!r},"values":{text}}}'.encode(), at)
        step_ns = self._step_ns
        for tap in self.taps:
            for topic, at_tick, message in tap.take(master, tick):
                channel = channels.get(topic)
                if channel is None:  # a tap whose channels became known as the run started (twin.policy.tap)
                    name, schema = tap.channels[topic]
                    self._schema(name, schema)
                    channel = self._channel(topic, name)
                add(channel, at_tick * step_ns, message.encode(), at_tick * step_ns)

    def finish(self, summary: dict[str, Any] | None, tick: int) -> None:
        """Ends the file, with the summary if there is one (a run that failed early has none)."""
        if self._file.closed:
            return
        for tap in self.taps:
            tap.close()
        if summary is not None:
            self._put("/twin/summary", tick, json_text(summary))
        self._writer.finish()
        self._file.close()


@dataclass
class Recording:
    """What read_recording finds in a file: the run's metadata, its clock messages, tick -> participant ->
    outputs, the summary (None: the run did not end), and every other channel's messages by topic."""

    metadata: dict[str, str]
    clock: list[dict]
    outputs: dict[int, dict[str, dict]]
    summary: dict | None
    topics: dict[str, list[dict]] = field(default_factory=dict)
    schemas: dict[str, dict] = field(default_factory=dict)  # topic -> its channel's JSON Schema


def read_recording(path: str | Path) -> Recording:
    """Every message of a recording; a TwinError in one line for a file that is not one."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    found = Recording({}, [], {}, None)
    try:
        with Path(path).open("rb") as file:
            reader = make_reader(file)
            found.metadata = next((m.metadata for m in reader.iter_metadata() if m.name == "twin"), {})
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                data = json.loads(message.data)
                topic = channel.topic
                if topic == "/twin/clock":
                    found.clock.append(data)
                elif topic == "/twin/summary":
                    found.summary = data
                elif topic.endswith("/outputs") and data.get("type") == "values":
                    found.outputs.setdefault(data["tick"], {})[data["participant"]] = data["values"]
                else:
                    found.topics.setdefault(topic, []).append(data)
                if topic not in found.schemas and schema is not None:
                    found.schemas[topic] = json.loads(schema.data)
    except FileNotFoundError:
        raise TwinError(f"no recording at {path}") from None
    except (McapError, OSError, ValueError, KeyError, TypeError, AttributeError) as error:
        raise TwinError(f"{path} is not a twin recording: {error.__class__.__name__}: {error}") from None
    if not found.clock or "scenario" not in found.metadata:
        raise TwinError(f"{path} is not a twin recording: it has no /twin/clock messages or no twin metadata")
    return found


def ticks(clock: list[dict], outputs: dict[int, dict[str, dict]]) -> Iterator[tuple[int, float, dict]]:
    """(tick, time, every participant's outputs) of a recording, tick 0 first."""
    for message in sorted(clock, key=lambda m: m["tick"]):
        yield message["tick"], message["time"], outputs.get(message["tick"], {})
