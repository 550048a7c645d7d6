"""Scripted hallway baseline: sounds from what the robot perceives, motions to get down the corridor.

It sees what the policy service gives any policy (BODY_25 keypoints, the
LiDAR's blocked path and distance ahead, odometry), nothing of the people's
true intentions:

    someone close by waves (a wrist above its shoulder)     -> hello, and stop while they wave
    the path stays blocked by a person for 0.5 s            -> stop; oh_surprised_block, then
                                                               request_assistance every 4 s
    the path clears after a request                         -> thankyou-bye
    the person we follow at a steady gap suddenly closes in -> oops
    a person walks ahead within 2.5 m                       -> follow; otherwise go

A sound chosen while the speaker is still busy waits until it is free.
"""

from __future__ import annotations

import numpy as np

from twin.people.skeleton import NAMES as PARTS
from twin.policy.core import Observation, Policy
from twin.scenarios.hallway import observation
from twin.scenarios.hallway.config import MOTIONS
from twin.scenarios.user_behaviour import SOUNDS

S = {name: i for i, name in enumerate(SOUNDS)}
M = {name: i for i, name in enumerate(MOTIONS)}
RIGHT_SHOULDER, RIGHT_WRIST, LEFT_SHOULDER, LEFT_WRIST = (PARTS.index(part) for part in (
    "right_shoulder", "right_wrist", "left_shoulder", "left_wrist"))
X, Y, DEPTH, SCORE = 0, 1, observation.DEPTH, observation.SCORE


class HallwayBaseline(Policy):
    """config: the run's HallwayConfig."""

    def __init__(self, config) -> None:
        self.dt = config.control_step
        self.reset(0)

    def reset(self, seed: int) -> None:
        self._blocked_steps = 0
        self._asked = False
        self._greeted_for = 0.0
        self._previous_gap: float | None = None
        self._steady_for = 0.0
        self._was_steady = False
        self._quiet_for = 0.0
        self._pending = S["no_sound"]

    @staticmethod
    def _waving(person: np.ndarray) -> bool:
        for wrist, shoulder in ((RIGHT_WRIST, RIGHT_SHOULDER), (LEFT_WRIST, LEFT_SHOULDER)):
            if person[wrist, SCORE] > 0 and person[shoulder, SCORE] > 0 and person[wrist, Y] < person[shoulder, Y] - 15:
                return True
        return False

    def act(self, obs: Observation):
        v = obs.vector
        people = observation.keypoints(v)
        detected = [p for p in people if np.count_nonzero(p[:, SCORE]) >= 4]
        depth = [float(np.median(p[p[:, SCORE] > 0, DEPTH])) for p in detected]
        blocked, ahead, speed = v[observation.BLOCKED] > 0.5, v[observation.AHEAD], v[observation.SPEED]
        sound, motion = S["no_sound"], M["go"]
        self._quiet_for += self.dt

        waving = any(self._waving(p) and d < 3.0 for p, d in zip(detected, depth))
        self._greeted_for = self._greeted_for + self.dt if waving else 0.0

        person_ahead = bool(depth) and depth[0] < 2.5
        gap = ahead if person_ahead else None
        closing = (self._previous_gap - gap) / self.dt if gap is not None and self._previous_gap is not None else 0.0
        self._previous_gap = gap
        self._steady_for = self._steady_for + self.dt if gap is not None and abs(closing) < 0.2 else 0.0

        if waving:  # a greeting, not a block
            motion = M["stop"]
            if self._greeted_for <= self.dt + 1e-9:
                sound = S["hello"]
            self._blocked_steps = 0
        elif blocked and person_ahead and speed < 0.15:
            self._blocked_steps += 1
            motion = M["stop"]
            if self._blocked_steps == round(0.5 / self.dt):
                sound = S["oh_surprised_block"]
            elif self._blocked_steps >= round(2.0 / self.dt) and \
                    (self._blocked_steps - round(2.0 / self.dt)) % round(4.0 / self.dt) == 0:
                sound, self._asked = S["request_assistance"], True
        else:
            if self._asked and not blocked:
                sound, self._asked = S["thankyou-bye"], False
            self._blocked_steps = 0
            if person_ahead:
                motion = M["follow"]
                if closing > 0.4 and speed > 0.2 and self._steady_for == 0.0 and self._was_steady \
                        and self._quiet_for > 3.0:
                    sound = S["oops"]
            elif blocked:
                motion = M["stop"]
        self._was_steady = self._steady_for >= 1.0 or (self._was_steady and self._steady_for == 0.0 and closing > 0.2)
        if sound != S["no_sound"]:
            self._pending, self._quiet_for = sound, 0.0
        sound = S["no_sound"]
        if self._pending != S["no_sound"] and v[observation.SPEAKING] < 0.5:
            sound, self._pending = self._pending, S["no_sound"]
        return {"sound": sound, "motion": motion}
