"""A demonstrations dataset next to the hallway study's data: its sound labels (Table 2), how many
people the camera detects (Table 3's person_id) and how often the path is blocked (Table 3's
blocked_path).

The study's rows are keypoint rows (one per frame, person and body part: 132,938 skeletons x 25 parts
= 3,323,450); its frequencies are shares of rows, and a frame with k people detected holds k skeletons'
rows. Ours are shares of control steps; `detected` gives the study's person_id shares per frame with
at least one person (the frames its person 0 rows come from).
"""

from __future__ import annotations

import numpy as np

from policies.irl.dataset import Demonstrations
from twin.scenarios.hallway import observation
from twin.scenarios.user_behaviour import SOUNDS

# Table 2: rows per sound
STUDY_SOUNDS = {"happy": 23275, "hello": 85450, "no_sound": 3053750, "oops": 12000, "oh_surprised_block": 101900,
                "request_assistance": 16125, "thankyou-bye": 30950}
# Table 3: rows with person_id 0..4 (each a whole skeleton of 25 rows), and blocked_path
STUDY_PERSON_ROWS = (2736825, 381775, 161800, 40325, 2725)
STUDY_BLOCKED_ROWS, STUDY_CLEAR_ROWS = 1217900, 2105550


def study() -> dict:
    """The study's shares: sounds over all rows; persons k+1 detected, per frame with a first person; blocked."""
    total = sum(STUDY_SOUNDS.values())
    return {"sounds": {s: STUDY_SOUNDS[s] / total for s in SOUNDS},
            "at_least_people": [rows / STUDY_PERSON_ROWS[0] for rows in STUDY_PERSON_ROWS],
            "blocked_path": STUDY_BLOCKED_ROWS / (STUDY_BLOCKED_ROWS + STUDY_CLEAR_ROWS)}


def ours(demos: Demonstrations, keypoints: np.ndarray | None = None, blocked: np.ndarray | None = None) -> dict:
    """The same shares in a dataset. demos: its labels (all features or not); keypoints: (steps, 5, 25, 4)
    and blocked: (steps,), if demos lacks those columns (an ablation), else taken from demos.X."""
    names = list(demos.features)
    offset, columns = 0, {}
    for key, width in (("keypoints", 500), ("blocked_path", 1), ("speaking", 1), ("odometry", 5)):
        if key in names:
            columns[key] = slice(offset, offset + width)
            offset += width
    if keypoints is None:
        keypoints = demos.X[:, columns["keypoints"]].reshape(-1, observation.PEOPLE, observation.PARTS,
                                                             observation.FIELDS)
    if blocked is None:
        blocked = demos.X[:, columns["blocked_path"]][:, 0]
    detected = (keypoints[..., observation.SCORE] > 0).any(axis=2).sum(axis=1)  # people detected per step
    with_one = max(1, int((detected >= 1).sum()))
    counts = np.bincount(demos.y, minlength=len(SOUNDS))
    return {"sounds": {s: float(counts[i] / counts.sum()) for i, s in enumerate(SOUNDS)},
            "at_least_people": [float((detected >= k).sum() / with_one) for k in range(1, observation.PEOPLE + 1)],
            "blocked_path": float(np.mean(blocked > 0.5)), "steps": int(len(demos.y)), "episodes": demos.episodes}


def lines(measured: dict) -> list[str]:
    """The dataset's shares next to the study's, one line per table."""
    reference = study()
    sounds = ", ".join(f"{s} {100 * measured['sounds'][s]:.1f} % ({100 * reference['sounds'][s]:.1f})" for s in SOUNDS)
    people = ", ".join(f">={k + 1} {100 * m:.1f} % ({100 * r:.1f})"
                       for k, (m, r) in enumerate(zip(measured["at_least_people"], reference["at_least_people"])))
    return [f"{measured['episodes']} episodes, {measured['steps']} steps; the study's share in brackets",
            f"  sound labels (held while playing): {sounds}",
            f"  people detected, of steps with one: {people}",
            f"  blocked_path: {100 * measured['blocked_path']:.1f} % of steps ({100 * reference['blocked_path']:.1f})"]
