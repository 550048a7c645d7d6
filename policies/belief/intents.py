"""What the intent belief tracks in each scenario: the hidden variable, its truth in the FMU, the evidence.

Each Intents says
    names      the discrete intents (the belief's K states)
    truth      the true intent in a tick's user-behaviour FMU outputs (for training labels and evaluation only)
    features   the evidence the likelihood network gets from the policy's observation vector, or None when
               the tick brings none (the belief then only predicts); it may keep state across ticks (reset()
               between runs); missing modalities give zeros and their flags, and a non-finite value counts as
               missing, so nothing downstream sees a NaN
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from twin.errors import TwinError
from twin.participant import Values


class Intents(ABC):
    names: tuple[str, ...]
    size: int  # length of the feature vector

    def reset(self) -> None:
        """Forget the previous ticks."""

    @abstractmethod
    def truth(self, user: Values) -> int:
        """The true intent in the FMU's outputs."""

    @abstractmethod
    def features(self, vector: np.ndarray) -> np.ndarray | None:
        """The likelihood network's input for one tick's observation vector; None: no evidence."""


def _modality(values: np.ndarray, missing: float) -> tuple[np.ndarray, float]:
    """A modality's values and flag, zeroed and flagged when missing or not finite."""
    values = np.asarray(values, dtype=np.float64)
    if missing > 0.5 or not np.all(np.isfinite(values)):
        return np.zeros_like(values), 1.0
    return values, 0.0


class HomeIntents(Intents):
    """The person's intent (navigation instruction, information request, action request) or, with
    target='category', their behaviour category; evidence: the speech, face and semantic channels."""

    INTENTS = ("navigation_instruction", "information_request", "action_request")
    CATEGORIES = ("request_help", "idle", "urgent", "chatting", "busy")
    size = 24

    def __init__(self, target: str = "intent") -> None:
        if target not in ("intent", "category"):
            raise TwinError(f"the home belief tracks 'intent' or 'category', not '{target}'")
        self.target = target
        self.names = self.INTENTS if target == "intent" else self.CATEGORIES

    def truth(self, user: Values) -> int:
        return int(user[f"home.{self.target}"])

    def features(self, vector: np.ndarray) -> np.ndarray:
        from twin.scenarios.home import observation as o

        speech, s_missing = _modality(vector[1:5], vector[0])
        face, f_missing = _modality(vector[6:13], vector[5])
        semantic, m_missing = _modality(vector[14:24], vector[13])
        if s_missing and f_missing and m_missing:
            return None
        return np.concatenate([[s_missing], speech, [f_missing], face, [m_missing], semantic])


class HallwayIntents(Intents):
    """What the event's actor is up to: none, block, guide, greet; evidence: keypoints, LiDAR, motion."""

    names = ("none", "block", "guide", "greet")

    def __init__(self, camera_width: float = 640.0, lidar_range: float = 8.0) -> None:
        from twin.scenarios.hallway import observation as o

        self._o, self._width, self._range = o, camera_width, lidar_range
        self.size = o.PEOPLE * o.PARTS * o.FIELDS + 5

    def truth(self, user: Values) -> int:
        return int(user["hallway.event"])

    def features(self, vector: np.ndarray) -> np.ndarray:
        o = self._o
        v = np.nan_to_num(np.asarray(vector, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)
        keypoints = o.keypoints(v).copy()
        keypoints[..., 0:2] /= self._width
        keypoints[..., 2] /= self._range
        odometry = v[o.ODOMETRY]
        return np.concatenate([keypoints.ravel(), [v[o.BLOCKED], v[o.AHEAD] / self._range, odometry[3], odometry[4],
                                                   v[o.SPEAKING]]])


class ReachingIntents(Intents):
    """The person's target preference (left, balanced, right): where targets will appear.

    Truth: balanced in the curriculum's first half; in the second half right when p_right > 0.5, left
    when below. Evidence: the side of each new target, seen once, on the tick it appears.
    """

    names = ("left", "balanced", "right")
    size = 2

    def __init__(self, p_right: float = 0.5) -> None:
        self.p_right = p_right
        self.reset()

    def reset(self) -> None:
        self._present = False

    def truth(self, user: Values) -> int:
        if int(user["reaching.curriculum_phase"]) < 2 or abs(self.p_right - 0.5) < 1e-9:
            return 1
        return 2 if self.p_right > 0.5 else 0

    def features(self, vector: np.ndarray) -> np.ndarray:
        present = bool(np.isfinite(vector[32]) and vector[32] > 0.5)
        onset, self._present = present and not self._present, present
        if not onset or not np.isfinite(vector[29]):
            return None
        return np.array([1.0, 0.0]) if vector[29] > 0 else np.array([0.0, 1.0])


def intents_for(scenario: str, config=None, target: str = "intent") -> Intents:
    """The Intents of a scenario; config: its configuration (defaults if None)."""
    if scenario == "home":
        return HomeIntents(target)
    if target != "intent":
        raise TwinError(f"the {scenario} belief tracks 'intent' only")
    if scenario == "hallway":
        return HallwayIntents(config.camera_width, config.lidar_range) if config else HallwayIntents()
    if scenario == "reaching":
        return ReachingIntents(config.p_right if config else 0.5)
    raise TwinError(f"no intent belief for scenario '{scenario}'")
