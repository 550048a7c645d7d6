"""The home-assistant study's reward, eq. (2), and its emotional positivity score.

    r_t = lambda_1 1_succ(t) + lambda_2 (f_emo(t) - b) - lambda_3 dLoad(t) - lambda_4 1_idle(t)

b is the emotion baseline (HomeConfig.emotion_baseline): with b = 0, eq. (2)
as printed, where a neutral person's f_emo of 0.5 on every feedback step adds
about 180 to an episode whatever the robot does; with b = 0.5, the study's
"removing the individual neutral baseline", only a change of the person's
mood counts.

f_emo is the robot's reading of the person's emotion: the speech-emotion
classifier's confidence, a face positivity from the action units
(sigmoid((AU6 + AU12 - AU4 - AU15) / 2)) and the semantic sentiment, fused
speech : face : semantic = 0.5 : 0.3 : 0.2 over the modalities present
(weights renormalised), then smoothed by a moving average over the last
`window` frames that had any modality. The feedback terms count only on
the steps whose feedback reached the robot.
"""

from __future__ import annotations

import collections
import math
from typing import Sequence

from twin.scenarios.user_behaviour import AUS


def face_positivity(aus: Sequence[float]) -> float:
    """aus: AU1, AU2, AU4, AU6, AU12, AU15, AU25 intensities (0-5)."""
    au4, au6, au12, au15 = aus[2], aus[3], aus[4], aus[5]
    return 1.0 / (1.0 + math.exp(-(au6 + au12 - au4 - au15) / 2.0))


def fuse(speech: float | None, face: float | None, semantic: float | None,
         weights: Sequence[float] = (0.5, 0.3, 0.2)) -> float | None:
    """Weighted mean of the scores present (None: modality missing); None when all are missing."""
    present = [(w, s) for w, s in zip(weights, (speech, face, semantic)) if s is not None]
    total = sum(w for w, _ in present)
    return sum(w * s for w, s in present) / total if total > 0 else None


class EmotionReading:
    """f_emo(t): the fused score smoothed over the last `window` frames that had one."""

    def __init__(self, window: int = 4, weights: Sequence[float] = (0.5, 0.3, 0.2)) -> None:
        self.frames: collections.deque[float] = collections.deque(maxlen=window)
        self.weights = tuple(weights)

    def update(self, user) -> float:
        """Reads the FMU's modalities of this step; returns the smoothed score (0.5 before any reading)."""
        speech = None if user["home.speech_missing"] else user["home.speech_emotion"]
        face = None if user["home.face_missing"] else face_positivity([user[f"home.{a}"] for a in AUS])
        semantic = None if user["home.semantic_missing"] else user["home.semantic_sentiment"]
        fused = fuse(speech, face, semantic, self.weights)
        if fused is not None:
            self.frames.append(fused)
        return sum(self.frames) / len(self.frames) if self.frames else 0.5


TERMS = ("success", "emotion", "load", "idle")


def terms(config, user, emotion: float) -> tuple[float, float, float, float]:
    """Eq. (2)'s four signals for one step, unweighted: 1_succ, f_emo - b, dLoad, 1_idle; zero on the steps
    the feedback did not reach the robot."""
    if not user["home.feedback_present"]:
        return 0.0, 0.0, 0.0, 0.0
    return (float(user["home.feedback_success"]), emotion - config.emotion_baseline,
            float(user["home.feedback_load_change"]), float(user["home.feedback_idle"]))


def weights(config) -> tuple[float, float, float, float]:
    """The signs and lambdas eq. (2) weights TERMS by."""
    return config.reward_success, config.reward_emotion, -config.reward_load, -config.reward_idle


def reward(config, user, emotion: float) -> float:
    """Eq. (2) for one step, from the FMU's sparse feedback and the robot's emotion reading."""
    if not user["home.feedback_present"]:
        return 0.0
    success, mood, load, idle = terms(config, user, emotion)
    return (config.reward_success * success + config.reward_emotion * mood
            - config.reward_load * load - config.reward_idle * idle)
