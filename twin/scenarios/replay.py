"""`twin replay FILE.mcap`: a recorded run's summary rebuilt from the recording alone, and its trajectory
hash checked.

The scenario's own observers (its metrics and the trajectory hash) are fed the recorded outputs tick by
tick, as the master fed them in the run: the figures they make (steps, simulated time, the scenario's
measures, trajectory_sha256) are rebuilt; the rest of the summary (wall time, CAN counters, misses: what
the participants reported, not what they output) is the recorded one.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from twin import scenarios
from twin.clock import Clock
from twin.errors import TwinError
from twin.observers import TrajectoryHash
from twin.recording import read_recording, ticks


class _Replayed:
    """What observers read of a master (outputs, tick, time, clock), from a recording."""

    def __init__(self, clock: Clock) -> None:
        self.clock, self.tick, self.outputs = clock, 0, {}

    @property
    def time(self) -> float:
        return self.clock.time(self.tick)


def replay(path: str | Path) -> dict[str, Any]:
    """The recorded run's summary, its outputs-made figures rebuilt; "replay" says what was checked."""
    metadata, clock_messages, outputs, recorded = read_recording(path)
    cls = scenarios.get(metadata["scenario"])
    config = cls.config_from_json(json.loads(metadata["config"]))
    first = min(clock_messages, key=lambda m: m["tick"])
    master = _Replayed(Clock.from_seconds(first["step"]))
    hasher, metrics = TrajectoryHash(cls.hash_names), cls.metrics_class(config)
    for tick, _, values in ticks(clock_messages, outputs):
        if tick == 0:
            master.outputs = dict(values)
            for observer in (hasher, metrics):
                observer.on_start(master)
            continue
        for name in cls.order:  # stepped one after the other, as the master steps them (Gauss-Seidel)
            if name in values:
                master.outputs[name] = values[name]
                for observer in (hasher, metrics):
                    observer.on_participant_step(master, name)
        master.tick = tick
        for observer in (hasher, metrics):
            observer.on_tick(master, tick)
    rebuilt = {"steps": master.tick, "sim_time_s": master.time, **metrics.summary(master),
               "trajectory_sha256": hasher.hexdigest}
    summary = {**(recorded or {}), **rebuilt}
    if recorded is None:
        summary["replay"] = {"hash_checked": False, "note": "the recording has no summary: the run did not end"}
    else:
        differing = sorted(k for k in rebuilt if json.dumps(rebuilt[k]) != json.dumps(recorded.get(k)))
        summary["replay"] = {"hash_checked": True, "hash_matches": "trajectory_sha256" not in differing,
                             "differing": differing}
    return summary


def check(path: str | Path) -> dict[str, Any]:
    """replay(), raising TwinError when the rebuilt trajectory is not the recorded run's."""
    summary = replay(path)
    if summary["replay"].get("hash_checked") and not summary["replay"]["hash_matches"]:
        raise TwinError(f"{path}: the recording replays to trajectory {summary['trajectory_sha256'][:12]}…, not the "
                        f"run's; it was changed or cut short")
    return summary
