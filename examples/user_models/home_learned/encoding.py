"""How the learned home person sees a step and what it predicts: the one encoding that fit.py trains with and
learned_person.py (inside the FMU) runs with. numpy only.

A step's features are what the person said and showed one step before (its own previous outputs) and what
the robot did (the contract's eight inputs: room, near the user, holding, placed, collision, action kind,
argument and done). The network predicts, for the step:

    reals       21 signals (speech, face, semantics, the load change), standardised: a mean each, sampled
                with the residual spread seen in training
    flags        7 Booleans (each modality missing, feedback present/success/idle, a request pending): logits
    intent       3 logits; category 5 logits
    increments   7 logits: P(the counter goes up by one this step) for intent_changes and the six task counts

A real of a modality that is missing this step takes the value the recordings hold for it then (its
`missing_value`), never a sample.
"""

from __future__ import annotations

import numpy as np

P = "home."
REALS = ["pitch", "energy", "speaking_rate", "speech_emotion", "au1", "au2", "au4", "au6", "au12", "au15", "au25",
         *[f"embedding_{i}" for i in range(9)], "semantic_sentiment", "feedback_load_change"]
FLAGS = ["speech_missing", "face_missing", "semantic_missing", "feedback_present", "feedback_success",
         "feedback_idle", "request_active"]
COUNTERS = ["intent_changes", *[f"tasks_{kind}_{task}" for task in ("navigation", "question", "delivery")
                                for kind in ("requested", "completed")]]
INTENTS, CATEGORIES = 3, 5
# which flag makes which real take its missing value: speech, face, semantics, feedback
GATE = {**{r: "speech_missing" for r in REALS[:4]}, **{r: "face_missing" for r in REALS[4:11]},
        **{r: "semantic_missing" for r in REALS[11:21]}, "feedback_load_change": "feedback_present"}
GATE_OPEN = {"feedback_present": True}  # feedback_load_change is a value only when feedback is present

ROOMS, ACTIONS, ARGS = 5, 12, 8  # action_arg -1..6, one-hot after +1 (clipped)
INPUTS = ["robot_room", "robot_near_user", "robot_holding", "placed_object", "collision", "action_kind",
          "action_arg", "action_done"]

N_PREVIOUS = len(REALS) + len(FLAGS) + INTENTS + CATEGORIES + len(COUNTERS)
N_FEATURES = N_PREVIOUS + ROOMS + 4 + ACTIONS + 1 + ARGS
N_HEADS = len(REALS) + len(FLAGS) + INTENTS + CATEGORIES + len(COUNTERS)


def one_hot(index: int, size: int) -> np.ndarray:
    out = np.zeros(size)
    out[min(max(int(index), 0), size - 1)] = 1.0
    return out


def features(previous: dict, increments: dict, inputs: dict, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """The network's input: the previous step's outputs (contract names), which counters went up then, and
    this step's inputs (contract names)."""
    reals = (np.array([float(previous[P + r]) for r in REALS]) - mean) / std
    flags = np.array([float(bool(previous[P + f])) for f in FLAGS])
    went_up = np.array([float(increments.get(c, 0)) for c in COUNTERS])
    robot = [one_hot(inputs[P + "robot_room"], ROOMS),
             np.array([float(bool(inputs[P + "robot_near_user"])), float(int(inputs[P + "robot_holding"]) >= 0),
                       float(int(inputs[P + "placed_object"]) >= 0), float(bool(inputs[P + "collision"]))]),
             one_hot(inputs[P + "action_kind"], ACTIONS), np.array([float(bool(inputs[P + "action_done"]))]),
             one_hot(int(inputs[P + "action_arg"]) + 1, ARGS)]
    return np.concatenate([reals, flags, one_hot(previous[P + "intent"], INTENTS),
                           one_hot(previous[P + "category"], CATEGORIES), went_up, *robot])


def split_heads(out: np.ndarray) -> tuple[np.ndarray, ...]:
    """(reals, flag logits, intent logits, category logits, increment logits) of the network's output."""
    edges = np.cumsum([len(REALS), len(FLAGS), INTENTS, CATEGORIES])
    return tuple(np.split(out, edges, axis=-1))


def forward(weights: dict, x: np.ndarray) -> np.ndarray:
    """The MLP: tanh hidden layers, linear output (weights as fit.py saves them: w0, b0, w1, b1, ...)."""
    layers = sorted(int(k[1:]) for k in weights if k.startswith("w"))
    h = x
    for i in layers:
        h = h @ weights[f"w{i}"] + weights[f"b{i}"]
        if i != layers[-1]:
            h = np.tanh(h)
    return h
