"""A `twin record hallway` dataset as the hallway study's state-action pairs: features X and sound labels y.

The study's features (section 3.1, and the issue's list): the BODY_25 keypoints of up to 5 people
(`pixel_x`, `pixel_y`, `point_z`, `score`; `person_id` and `body_part_id` are the positions in the
block), `blocked_path`, whether the robot is `speaking`, and the wheel odometry. One row per control
step. The label is the sound (section 3.1's 7 categories).

The study's label is per camera frame and lasts while the researcher's sound plays (its Table 2: 8 % of
frames carry a sound); the demonstrator decides a sound at one step. `held_labels` gives the study's
kind of label: the decided sound from its step until it has played (`SOUND_DURATION_S`), or until the
next decision. `decision` labels (the one step) are the other choice.

Everything here reads the Minari files with h5py (no environment is built), and every problem with the
file is a TwinError naming it.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from twin.errors import TwinError
from twin.people.skeleton import NAMES
from twin.scenarios.hallway import observation
from twin.scenarios.hallway.config import HallwayConfig
from twin.scenarios.hallway.world import SOUND_DURATION_S
from twin.scenarios.user_behaviour import SOUNDS

DATASET_NAME = "twin/hallway-demonstrator"  # policies/record.py's DATASET_ID without its version
DATASET_VERSION = 0  # the layout this module reads (docs/datasets.md)

# The study's features, each as (observation key, shape in Hallway-v0's observation space).
FEATURES = {
    "keypoints": (observation.PEOPLE, observation.PARTS, observation.FIELDS),
    "blocked_path": (1,),
    "speaking": (1,),
    "odometry": (5,),
}
FIELD_NAMES = ("pixel_x", "pixel_y", "point_z", "score")
ODOMETRY_NAMES = ("x", "y", "yaw", "speed", "turn_rate")
LABELS = ("held", "decision")
HISTORY_CAP_S = 10.0  # the history features saturate here: longer ago is as good as never
# The features of an episode's past, not the study's: what each measures, in s (History).
HISTORY = {
    "since_blocked": "since the path ahead became blocked",
    "since_speaking": "since the speaker started",
    "since_stopped": "since the nearest person, walking away ahead of the robot, stopped",
    "unanswered_stop": "since the nearest person ahead stopped, while no sound has begun since (from 0.2 s "
                       "before the stop was seen)",
}
DEFAULT_HISTORY = ("since_blocked", "since_speaking")  # `--history` alone, and a reward.json's true
# A person "walks away" above WALKING m/s and has "stopped" below STANDING (a guide walks at 0.8 m/s, and
# the robot following it keeps their distance, so its own speed is most of what the camera sees).
WALKING, STANDING = 0.3, 0.15
# Consecutive detections closer than this in depth and image (per s) are the same person (the observation
# orders people nearest first, so its first person changes when another comes nearer).
SAME_PERSON_DEPTH, SAME_PERSON_PIXELS = 3.0, 800.0
STOP_FEATURES = {"since_stopped", "unanswered_stop"}  # the ones that read the keypoints and odometry
# A stop shows in the depth two steps after it begins (0.2 s at the hallway's 0.1 s step): a sound begun
# that long before the stop was seen began with the stop, and answers it.
STOP_SEEN_LAG_S = 0.2


def hold_steps(control_step: float = HallwayConfig().control_step) -> int:
    """Control steps a sound plays for (the speaker's SOUND_DURATION_S at `control_step` s a step)."""
    return max(1, round(SOUND_DURATION_S / control_step))


def held_labels(decisions: np.ndarray, steps: int) -> np.ndarray:
    """The study's frame labels from one episode's sound decisions.

    decisions: the sound index the demonstrator chose at each step (0 no_sound); steps: how many steps a
    sound is held. A decided sound labels its step and the `steps - 1` after it; a later decision
    replaces it.
    """
    held = np.zeros_like(decisions)
    current, left = 0, 0
    for t, sound in enumerate(decisions):
        if sound:
            current, left = int(sound), steps
        held[t] = current if left > 0 else 0
        left -= 1
    return held


def history_of(value) -> tuple[str, ...]:
    """The history features a dataset, reward or plan asks for: false or an empty list (none), true
    (DEFAULT_HISTORY, `--history`) or a list of HISTORY's names; returned in HISTORY's order. A TwinError
    names anything else."""
    if value is False or value is None:
        return ()
    if value is True:
        return DEFAULT_HISTORY
    if isinstance(value, str) or not isinstance(value, Iterable):
        raise TwinError(f"the history must be true, false or a list of history features, got {value!r}")
    names = list(value)
    unknown = [repr(n) if not isinstance(n, str) else n for n in names if not isinstance(n, str) or n not in HISTORY]
    if unknown:
        raise TwinError(f"unknown history feature(s) {', '.join(unknown)}; they are "
                        f"{', '.join(HISTORY)} (or true: {', '.join(DEFAULT_HISTORY)})")
    return tuple(n for n in HISTORY if n in names)


def nearest_person(keypoints: np.ndarray) -> tuple[float, float] | None:
    """The first (nearest) detected person of a keypoint block (PEOPLE x PARTS x FIELDS): the mean depth (m)
    and pixel x of their detected parts, or None if nobody is detected."""
    person = np.asarray(keypoints, dtype=np.float64).reshape(observation.PEOPLE, observation.PARTS,
                                                             observation.FIELDS)[0]
    seen = person[:, observation.SCORE] > 0
    if not seen.any():
        return None
    return float(person[seen, observation.DEPTH].mean()), float(person[seen, 0].mean())


class History:
    """The history features online, one observation at a time, as the robot knows them from its own past:
    `observe` each observation of an episode in order, after `reset`. names: which of HISTORY it gives
    (default DEFAULT_HISTORY). A closed-loop learner on a reward with history (policies.irl.reward) keeps one an
    episode, so that it sees the columns the reward was fitted on.

    since_stopped reads the nearest person's ground speed along the robot's view: the change of their depth
    between two observations over the step, plus the robot's own forward speed over the step (odometry). A
    person walking away (above WALKING) who drops below STANDING has stopped; someone walking towards the
    robot who stops (a blocker, a greeter) has not, in this sense. unanswered_stop is since_stopped until a
    sound begins after the stop (from STOP_SEEN_LAG_S before it was seen on), and "never" (the cap) after:
    what a robot that watches its own speaker knows of whether it has said anything to the stop yet."""

    def __init__(self, control_step: float = HallwayConfig().control_step,
                 names: tuple[str, ...] = DEFAULT_HISTORY) -> None:
        self.control_step = np.float32(control_step)  # the rows' unit, as the dataset's float32 columns
        self.dt = float(control_step)  # the speeds' (in float64)
        self.cap = round(HISTORY_CAP_S / control_step)
        self.lag = round(STOP_SEEN_LAG_S / control_step)
        self.names = history_of(names)
        self.reads_people = bool(STOP_FEATURES & set(self.names))
        self.reset()

    def reset(self) -> None:
        self._t = 0
        self._last: dict[str, int | None] = dict.fromkeys(HISTORY)  # the step each feature last began, or None
        self._previous = {"since_blocked": False, "since_speaking": False}
        self._person: tuple[float, float] | None = None
        self._speed = 0.0
        self._walking_away = False

    def observe(self, blocked: float, speaking: float, keypoints: np.ndarray | None = None,
                speed: float = 0.0) -> np.ndarray:
        """The history row of this observation (blocked_path, speaking; the keypoint block and the odometry's
        forward speed, which the stop features need), in s, in `names`' order."""
        for name, value in (("since_blocked", blocked > 0.5), ("since_speaking", speaking > 0.5)):
            if value and not self._previous[name]:
                self._last[name] = self._t
            self._previous[name] = value
        if keypoints is not None:
            self._watch(nearest_person(keypoints), float(speed))
        elif self.reads_people:
            raise TwinError("the stop history features read the keypoints and the odometry's speed: give them")
        stop, sound = self._last["since_stopped"], self._last["since_speaking"]
        self._last["unanswered_stop"] = stop if stop is not None and (sound is None or sound < stop - self.lag) \
            else None
        steps = [self.cap if self._last[n] is None else min(self.cap, self._t - self._last[n]) for n in self.names]
        self._t += 1
        return np.asarray(steps, dtype=np.float32) * self.control_step

    def observe_vector(self, vector: np.ndarray) -> np.ndarray:
        """`observe` of one hallway observation vector (twin.scenarios.hallway.observation)."""
        v = np.asarray(vector, dtype=np.float32)
        if not self.reads_people:  # no person to find in the keypoints at every step
            return self.observe(v[observation.BLOCKED], v[observation.SPEAKING])
        return self.observe(v[observation.BLOCKED], v[observation.SPEAKING], v[observation.KEYPOINTS],
                            v[observation.SPEED])

    def _watch(self, person: tuple[float, float] | None, speed: float) -> None:
        before, self._person = self._person, person
        own = (self._speed + speed) / 2  # the robot's mean speed over the step
        self._speed = speed
        dt = self.dt
        if person is None or before is None or abs(person[0] - before[0]) > SAME_PERSON_DEPTH * dt \
                or abs(person[1] - before[1]) > SAME_PERSON_PIXELS * dt:
            self._walking_away = False  # nobody, or someone else: no speed to read
            return
        ground = (person[0] - before[0]) / dt + own
        if ground > WALKING:
            self._walking_away = True
        elif ground < STANDING and self._walking_away:
            self._walking_away = False
            self._last["since_stopped"] = self._t


def history(observations: dict[str, np.ndarray], control_step: float,
            names: tuple[str, ...] = DEFAULT_HISTORY) -> np.ndarray:
    """The history features of one recorded episode (its observations: blocked_path and speaking, (steps,);
    keypoints, (steps, PEOPLE, PARTS, FIELDS), and odometry, (steps, 5), if a stop feature is asked for),
    in s, capped at HISTORY_CAP_S. (steps, len(names))."""
    past = History(control_step, names)
    blocked, speaking = (np.asarray(observations[k]).reshape(-1) for k in ("blocked_path", "speaking"))
    if not past.reads_people:
        rows = [past.observe(b, s) for b, s in zip(blocked, speaking)]
    else:
        speed = np.asarray(observations["odometry"])[:, ODOMETRY_NAMES.index("speed")]
        keypoints = observations["keypoints"]
        rows = [past.observe(b, s, k, v) for b, s, k, v in zip(blocked, speaking, keypoints, speed)]
    return np.array(rows, dtype=np.float32).reshape(len(blocked), len(past.names))


def feature_names(features: tuple[str, ...], with_history=()) -> list[str]:
    """A name per column of the feature matrix, e.g. 'person0.nose.score', in the matrix's order."""
    names = []
    for key in features:
        if key == "keypoints":
            names += [f"person{p}.{part}.{field}" for p in range(observation.PEOPLE) for part in NAMES
                      for field in FIELD_NAMES]
        elif key == "odometry":
            names += [f"odometry.{n}" for n in ODOMETRY_NAMES]
        else:
            names.append(key)
    return names + [f"history.{name}" for name in history_of(with_history)]


@dataclass
class Demonstrations:
    """X: (steps, features) float32; y: (steps,) sound index; episode: (steps,) the episode of each row,
    numbered on across the datasets; event: (steps,) ground-truth event (0 none, 1 block, 2 guide, 3 greet),
    for reporting only; paths: the datasets, in order."""

    X: np.ndarray
    y: np.ndarray
    episode: np.ndarray
    event: np.ndarray
    features: tuple[str, ...]
    label: str
    paths: tuple[Path, ...]
    with_history: tuple[str, ...] = ()  # the HISTORY columns after the features

    @property
    def episodes(self) -> int:
        return int(len(np.unique(self.episode)))

    @property
    def name(self) -> str:
        """The datasets' folders, for messages and reports."""
        return " + ".join(str(p) for p in self.paths)


def _dataset_id(metadata: dict, path: Path) -> tuple[str, int]:
    dataset_id = str(metadata.get("dataset_id", ""))
    match = re.fullmatch(r"(.+)-v(\d+)", dataset_id)
    if not match:
        raise TwinError(f"{path}: dataset id {dataset_id!r} is not a Minari id (namespace/name-vN)")
    return match.group(1), int(match.group(2))


def check_metadata(path: Path) -> dict:
    """The dataset's metadata, after checking it is version DATASET_VERSION of the hallway demonstrations,
    not empty, and observed with the env's feature set. path: the dataset's folder (what `twin record` printed)."""
    path = Path(path)
    meta_file, data_file = path / "data" / "metadata.json", path / "data" / "main_data.hdf5"
    if not path.is_dir():
        raise TwinError(f"no dataset folder {path}")
    if not meta_file.is_file() or not data_file.is_file():
        raise TwinError(f"{path} is not a Minari dataset (no data/metadata.json and data/main_data.hdf5); give the "
                        f"folder `twin record hallway` printed")
    try:
        metadata = json.loads(meta_file.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise TwinError(f"{meta_file}: not JSON ({error})") from None
    name, version = _dataset_id(metadata, path)
    if name != DATASET_NAME:
        raise TwinError(f"{path} is the dataset {metadata['dataset_id']}, not the hallway demonstrations "
                        f"({DATASET_NAME}-v{DATASET_VERSION})")
    if version != DATASET_VERSION:
        raise TwinError(f"{path} is version {version} of the hallway demonstrations; this twin reads version "
                        f"{DATASET_VERSION} (record it again with `twin record hallway`)")
    if not metadata.get("total_steps") or not metadata.get("total_episodes"):
        raise TwinError(f"{path} is empty ({metadata.get('total_episodes', 0)} episodes, "
                        f"{metadata.get('total_steps', 0)} steps)")
    _check_space(metadata.get("observation_space"), path)
    return metadata


def _check_space(serialised, path: Path) -> None:
    """The recorded observation space holds every study feature at twin/Hallway-v0's shape."""
    try:
        space = json.loads(serialised) if isinstance(serialised, str) else serialised
        subspaces = space["subspaces"]
    except (TypeError, KeyError, json.JSONDecodeError):
        raise TwinError(f"{path}: its observation space is not twin/Hallway-v0's Dict of features") from None
    for key, shape in FEATURES.items():
        if key not in subspaces:
            raise TwinError(f"{path}: its observations lack '{key}', a feature of twin/Hallway-v0 the study uses")
        recorded = tuple(subspaces[key].get("shape", ()))
        if recorded != shape:
            raise TwinError(f"{path}: its '{key}' has shape {recorded}, twin/Hallway-v0's has {shape}; the feature "
                            f"set does not match the env")


def load(paths: Path | Sequence[Path], features: tuple[str, ...] = tuple(FEATURES), label: str = "held",
         control_step: float = HallwayConfig().control_step, with_history=()) -> Demonstrations:
    """The dataset at `paths` (one folder, or several aggregated, as DAgger does) as a feature matrix and labels.

    The label of a step is the demonstrator's sound (the info `sound_label`; where a dataset has none, the
    sound played, which the demonstrator chose). features: which of FEATURES make the columns (the study's
    all four by default; leave one out for an ablation); label: 'held' (the study's per-frame label) or
    'decision' (the demonstrator's one step); control_step: the recording's seconds per step (for how long
    a sound is held); with_history: history features after them (history_of: true for DEFAULT_HISTORY, or names of
    HISTORY; an extension of the study's features).
    """
    with_history = history_of(with_history)
    unknown = [f for f in features if f not in FEATURES]
    if unknown or not features:
        raise TwinError(f"unknown feature(s) {', '.join(unknown) or '(none given)'}; the study's: "
                        f"{', '.join(FEATURES)}")
    if label not in LABELS:
        raise TwinError(f"label must be one of {', '.join(LABELS)}, got {label!r}")
    paths = [Path(paths)] if isinstance(paths, (str, Path)) else [Path(p) for p in paths]
    if not paths:
        raise TwinError("no dataset given")
    blocks, labels, episodes, events = [], [], [], []
    for path in paths:
        check_metadata(path)
        for columns, decisions, event in _episodes(path, features, control_step, with_history):
            blocks.append(columns)
            labels.append(held_labels(decisions, hold_steps(control_step)) if label == "held" else decisions)
            episodes.append(np.full(len(decisions), len(episodes)))
            events.append(event)
    if not blocks:
        raise TwinError(f"{' + '.join(map(str, paths))}: empty (the episodes have no steps)")
    return Demonstrations(X=np.concatenate(blocks), y=np.concatenate(labels), episode=np.concatenate(episodes),
                          event=np.concatenate(events), features=tuple(f for f in FEATURES if f in features),
                          label=label, paths=tuple(paths), with_history=with_history)


def _episodes(path: Path, features: tuple[str, ...], control_step: float, with_history: tuple[str, ...]):
    """Each non-empty episode of the dataset at `path`: (feature columns, the demonstrator's decisions, events)."""
    with h5py.File(path / "data" / "main_data.hdf5", "r") as data:
        names = sorted((k for k in data if k.startswith("episode_")), key=lambda k: int(k.split("_")[1]))
        if not names:
            raise TwinError(f"{path} is empty (no episodes in its data)")
        for name in names:
            group = data[name]
            try:
                steps = len(group["actions"])
                infos = group["infos"]
                decisions = np.asarray(infos["sound_label"][:steps] if "sound_label" in infos
                                       else group["actions"][:, 0], dtype=np.int64)
                observed = {}  # the features' observations before each decision (the history reads them all)
                for key, shape in FEATURES.items():
                    if key not in features and not with_history:
                        continue
                    values = np.asarray(group["observations"][key])
                    if values.shape[1:] != shape:
                        raise TwinError(f"{path}: {name}'s '{key}' has shape {values.shape[1:]}, twin/Hallway-v0's "
                                        f"has {shape}; the feature set does not match the env")
                    # The observation before each decision is its state (observations hold one more, the last).
                    observed[key] = values[:steps]
                columns = [observed[key].reshape(steps, -1) for key in FEATURES if key in features]
                if with_history:
                    columns.append(history(observed, control_step, with_history))
                event = np.asarray(infos["event"][:steps], dtype=np.int64)
            except KeyError as error:
                raise TwinError(f"{path}: {name} lacks {error.args[0]!r}; not a twin record hallway episode") from None
            if steps == 0:
                continue
            if decisions.min() < 0 or decisions.max() >= len(SOUNDS):
                raise TwinError(f"{path}: {name} has sound labels outside 0-{len(SOUNDS) - 1}")
            yield np.concatenate(columns, axis=1).astype(np.float32), decisions, event
