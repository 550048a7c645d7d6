"""`twin replay FILE.mcap`: a recorded run's summary rebuilt from the recording alone, and its trajectory
hash checked.

The scenario's own observers (its metrics and the trajectory hash) are fed the recorded outputs tick by
tick, as the master fed them in the run: the figures they make (steps, simulated time, the scenario's
measures, trajectory_sha256) are rebuilt; the rest of the summary (wall time, CAN counters, misses: what
the participants reported, not what they output) is the recorded one.

html(): the Meshcat replay from the recording's scene and poses (twin.viz.tap), the file `twin run --html`
writes. rescore(): another policy's decisions on the recorded observations, and how often they agree with
the recorded decisions, where the scenario allows it (Scenario.rescoring).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from twin import scenarios
from twin.clock import Clock
from twin.errors import TwinError
from twin.observers import TrajectoryHash
from twin.policy.core import Observation
from twin.policy.tap import DECISION, OBSERVATION
from twin.recording import FORMAT, Recording, read_recording, ticks


class _Replayed:
    """What observers read of a master (outputs, tick, time, clock), from a recording."""

    def __init__(self, clock: Clock) -> None:
        self.clock, self.tick, self.outputs = clock, 0, {}

    @property
    def time(self) -> float:
        return self.clock.time(self.tick)


def load(path: str | Path) -> tuple[Recording, type, Any]:
    """The recording, its scenario class and configuration; a TwinError in one line for a recording this twin
    cannot replay (another recording format, a scenario it does not have, a configuration it does not take)."""
    recording = read_recording(path)
    metadata = recording.metadata
    made = metadata.get("recording_format", "1")
    if made not in ("1", FORMAT):
        raise TwinError(f"{path} is a recording of format {made}; this twin reads formats 1 and {FORMAT}")
    cls = scenarios.get(metadata["scenario"])
    try:
        config = cls.config_from_json(json.loads(metadata["config"]))
    except (TypeError, ValueError, TwinError) as error:
        raise TwinError(f"{path} was recorded with a {cls.name} configuration this twin's {cls.name} scenario does "
                        f"not take (another version of it?): {error}") from None
    return recording, cls, config


def replay(path: str | Path) -> dict[str, Any]:
    """The recorded run's summary, its outputs-made figures rebuilt; "replay" says what was checked."""
    recording, cls, config = load(path)
    clock_messages, outputs, recorded = recording.clock, recording.outputs, recording.summary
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


def html(path: str | Path, out: str | Path) -> int:
    """Writes the Meshcat replay of a recording to `out`; returns its frames."""
    from twin.viz.replay import HtmlReplay
    from twin.viz.tap import POSES, SCENE, RecordedWorld

    recording = read_recording(path)
    scenes, poses = recording.topics.get(SCENE), recording.topics.get(POSES)
    if not scenes or not poses:
        raise TwinError(f"{path} has no scene to draw (/twin/world/scene and /twin/world/poses): it was recorded "
                        f"by an older twin")
    world = RecordedWorld(scenes[0])
    frames = sorted(poses, key=lambda m: m["tick"])
    first = min(recording.clock, key=lambda m: m["tick"])
    master = _Replayed(Clock.from_seconds(first["step"]))
    viewer = HtmlReplay(world, Path(out))
    world.pose(frames[0])
    viewer.on_start(master)
    for frame in frames[1:]:
        world.pose(frame)
        master.tick = frame["tick"]
        viewer.on_tick(master, frame["tick"])
    viewer.on_stop(master)
    return len(frames)


TOLERANCE = 1e-9  # relative: two numbers agree when they differ by no more than this part of the larger (or 1)


def _dimensions(outputs: dict[str, Any]) -> dict[str, Any]:
    """A decision as the external policy sends it, one value per dimension: torque[0], sound, ..."""
    flat = {}
    for key, value in outputs.items():
        if isinstance(value, list):
            flat.update({f"{key}[{i}]": v for i, v in enumerate(value)})
        else:
            flat[key] = value
    return flat


def _agree(a, b) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(a, b, rel_tol=TOLERANCE, abs_tol=TOLERANCE)
    return a == b


def rescore(path: str | Path, policy: str) -> dict[str, Any]:
    """Another policy's decisions on the recorded observations, compared with the recorded decisions.

    The policy is given every recorded observation in tick order (Policy.observe) and asked for a decision
    (Policy.act) at each tick the recorded policy decided, as the policy participant would have asked it;
    its decisions are never applied, so what follows them is not simulated: this is agreement with what
    the recorded policy did, dimension by dimension (exact for indices, within TOLERANCE for numbers; and
    for numbers the mean absolute difference), not a score of the other policy's own run.
    """
    from twin.policy.factory import PolicyRequest, make_policy, policy_kind

    recording, cls, config = load(path)
    if cls.rescoring is not None:
        raise TwinError(f"re-scoring another policy does not apply to the {cls.name} scenario: {cls.rescoring}")
    kind, _ = policy_kind(policy)
    if kind in ("external", "service"):
        raise TwinError(f"--policy {policy}: re-scoring runs offline, on a policy in this process (scripted, "
                        f"random, a trained agent's folder)")
    observations = sorted(recording.topics.get(OBSERVATION, []), key=lambda m: m["tick"])
    if not observations:
        raise TwinError(f"{path} has no policy observations to re-score on (recorded by an older twin, or with "
                        f"the policy in another process)")
    decided = {m["tick"]: m["decision"] for m in recording.topics.get(DECISION, [])}
    controller = cls.controller(config)
    chosen = make_policy(policy, PolicyRequest(cls.name, config, controller, {}, None))
    first = min(recording.clock, key=lambda m: m["tick"])
    agreed, differences, total = {}, {}, 0
    try:
        chosen.reset(config.seed)
        chosen.start(Clock.from_seconds(first["step"]))
        for message in observations:
            seen = message["observation"]
            observation = Observation(message["tick"], np.asarray(seen["observation"], dtype=np.float64),
                                      np.asarray(seen["joint_position"], dtype=np.float64),
                                      np.asarray(seen["joint_velocity"], dtype=np.float64))
            chosen.observe(observation)
            if observation.tick not in decided:
                continue
            mine = _dimensions(controller.external_outputs(chosen.act(observation)))
            theirs = _dimensions(decided[observation.tick])
            total += 1
            for dimension, value in theirs.items():
                other = mine.get(dimension)
                agreed[dimension] = agreed.get(dimension, 0) + _agree(value, other)
                if isinstance(value, float) and isinstance(other, (int, float)):
                    differences[dimension] = differences.get(dimension, 0.0) + abs(value - other)
            all_agree = all(_agree(v, mine.get(d)) for d, v in theirs.items())
            agreed["*"] = agreed.get("*", 0) + all_agree
    finally:
        chosen.close()
    if not total:
        raise TwinError(f"{path} has no recorded decisions to compare with")
    return {"policy": policy, "recorded_policy": recording.metadata.get("policy"), "decisions": total,
            "agreement": agreed.pop("*") / total,
            "per_dimension": {d: {"agreement": n / total, **({"mean_abs_difference": differences[d] / total}
                                                               if d in differences else {})}
                              for d, n in agreed.items()}}
