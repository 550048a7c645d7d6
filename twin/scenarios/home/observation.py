"""What the home robot's policy observes, as one vector (all the person's signals, none of their truth).

    [0:5]    speech: missing, pitch / 200 Hz, energy / 60 dB, speaking rate / 4, speech-emotion confidence
    [5:13]   face: missing, AU1 AU2 AU4 AU6 AU12 AU15 AU25 intensities / 5
    [13:24]  semantic input: missing, embedding (9: intent axes 0-2, target slots 3-7, social axis 8), sentiment
    [24:28]  feedback: present, task success, load change, idle
    [28]     emotional positivity f_emo (the robot's fused, smoothed reading)
    [29:34]  robot's room (one-hot)
    [34:39]  held object (one-hot: none, cup, book, remote, medicine)
    [39]     near the person
    [40:52]  kind of the robot's current action (one-hot over the FMU's ActionKind)
"""

from __future__ import annotations

import numpy as np

from twin.scenarios.home.world import ROOMS

AUS = ("au1", "au2", "au4", "au6", "au12", "au15", "au25")
SEMANTIC = slice(14, 23)
FEEDBACK = slice(24, 28)
EMOTION = 28
ROOM = slice(29, 34)
HOLDING = slice(34, 39)
NEAR_USER = 39
ACTION = slice(40, 52)
SIZE = 52
# Inputs of the policy participant taken from the FMU (prefixed home.) and from the robot.
FMU_INPUTS = ("speech_missing", "pitch", "energy", "speaking_rate", "speech_emotion", "face_missing", *AUS,
              "semantic_missing", *(f"embedding_{i}" for i in range(9)), "semantic_sentiment", "feedback_present",
              "feedback_success", "feedback_load_change", "feedback_idle")
ROBOT_INPUTS = ("pose_x", "pose_y", "pose_yaw", "room", "near_user", "holding", "collision")


def observe(inputs, emotion: float, action_kind: int) -> np.ndarray:
    u = lambda name: float(inputs[f"home.{name}"])  # noqa: E731
    v = np.zeros(SIZE)
    v[0:5] = [u("speech_missing"), u("pitch") / 200, u("energy") / 60, u("speaking_rate") / 4, u("speech_emotion")]
    v[5] = u("face_missing")
    v[6:13] = [u(a) / 5 for a in AUS]
    v[13] = u("semantic_missing")
    v[SEMANTIC] = [u(f"embedding_{i}") for i in range(9)]
    v[23] = u("semantic_sentiment")
    v[FEEDBACK] = [u("feedback_present"), u("feedback_success"), u("feedback_load_change"), u("feedback_idle")]
    v[EMOTION] = emotion
    room, holding = int(inputs["room"]), int(inputs["holding"])
    if 0 <= room < len(ROOMS):
        v[ROOM.start + room] = 1.0
    v[HOLDING.start + holding + 1] = 1.0
    v[NEAR_USER] = float(inputs["near_user"])
    v[ACTION.start + action_kind] = 1.0
    return v
