"""What the home robot's policy observes, as one vector (all the person's signals, none of their truth).

    [0]      SPEECH_MISSING
    [1:5]    SPEECH     pitch / 200 Hz, energy / 60 dB, speaking rate / 4, speech-emotion confidence (SPEECH_EMOTION)
    [5]      FACE_MISSING
    [6:13]   FACE       AU1 AU2 AU4 AU6 AU12 AU15 AU25 intensities / 5
    [13]     SEMANTIC_MISSING
    [14:23]  SEMANTIC   embedding: intent axes 0-2 (EMBEDDING_INTENTS), target slots 3-7 (EMBEDDING_TARGETS),
                        social axis 8 (EMBEDDING_SOCIAL)
    [23]     SENTIMENT  the semantic input's sentiment
    [24:28]  FEEDBACK   present, task success, load change, idle
    [28]     EMOTION    emotional positivity f_emo (the robot's fused, smoothed reading)
    [29:34]  ROOM       robot's room (one-hot)
    [34:39]  HOLDING    held object (one-hot: none, cup, book, remote, medicine)
    [39]     NEAR_USER  near the person
    [40:52]  ACTION     kind of the robot's current action (one-hot over the FMU's ActionKind)
"""

from __future__ import annotations

import numpy as np

from twin.scenarios.user_behaviour import AUS, ROOMS

SPEECH_MISSING, SPEECH, SPEECH_EMOTION = 0, slice(1, 5), 4
FACE_MISSING, FACE = 5, slice(6, 13)
SEMANTIC_MISSING, SEMANTIC, SENTIMENT = 13, slice(14, 23), 23
EMBEDDING_INTENTS, EMBEDDING_TARGETS, EMBEDDING_SOCIAL = slice(0, 3), slice(3, 8), 8  # within SEMANTIC
FEEDBACK = slice(24, 28)
FEEDBACK_PRESENT, FEEDBACK_SUCCESS, FEEDBACK_LOAD, FEEDBACK_IDLE = 0, 1, 2, 3  # within FEEDBACK
EMOTION = 28
ROOM = slice(29, 34)
HOLDING = slice(34, 39)
NEAR_USER = 39
ACTION = slice(40, 52)
SIZE = 52
# Inputs of the policy participant taken from the FMU (prefixed home.) and from the world.
FMU_INPUTS = ("speech_missing", "pitch", "energy", "speaking_rate", "speech_emotion", "face_missing", *AUS,
              "semantic_missing", *(f"embedding_{i}" for i in range(9)), "semantic_sentiment", "feedback_present",
              "feedback_success", "feedback_load_change", "feedback_idle")
WORLD_INPUTS = ("pose_x", "pose_y", "pose_yaw", "room", "near_user", "holding", "collision")


def observe(inputs, emotion: float, action_kind: int) -> np.ndarray:
    u = lambda name: float(inputs[f"home.{name}"])  # noqa: E731
    v = np.zeros(SIZE)
    v[SPEECH_MISSING] = u("speech_missing")
    v[SPEECH] = [u("pitch") / 200, u("energy") / 60, u("speaking_rate") / 4, u("speech_emotion")]
    v[FACE_MISSING] = u("face_missing")
    v[FACE] = [u(a) / 5 for a in AUS]
    v[SEMANTIC_MISSING] = u("semantic_missing")
    v[SEMANTIC] = [u(f"embedding_{i}") for i in range(9)]
    v[SENTIMENT] = u("semantic_sentiment")
    v[FEEDBACK] = [u("feedback_present"), u("feedback_success"), u("feedback_load_change"), u("feedback_idle")]
    v[EMOTION] = emotion
    room, holding = int(inputs["room"]), int(inputs["holding"])
    if 0 <= room < len(ROOMS):
        v[ROOM.start + room] = 1.0
    v[HOLDING.start + holding + 1] = 1.0
    v[NEAR_USER] = float(inputs["near_user"])
    v[ACTION.start + action_kind] = 1.0
    return v


def room(vector: np.ndarray) -> int:
    """The robot's room."""
    return int(np.argmax(vector[ROOM]))


def holding(vector: np.ndarray) -> int:
    """The held object, -1 for none."""
    return int(np.argmax(vector[HOLDING])) - 1
