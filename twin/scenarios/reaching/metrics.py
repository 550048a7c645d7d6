"""What a reaching run reports: touches, reaction times and the centering position."""

from __future__ import annotations

from statistics import fmean

import numpy as np

from twin.master import Master
from twin.scenarios.core import Metrics


class ReachingMetrics(Metrics):
    """Collects the study's measures from the participants' outputs.

    The centering position is the hand's x (study units) when the
    inter-stimulus interval ends, one step before the next target appears,
    grouped by curriculum half; the optimal one is the targets' expected
    position, (9·(2p − 1), 9, 0) su with p = P(x = +9): 0.5 in the first
    half, p_right in the second.
    """

    def __init__(self, config) -> None:
        self.optimum = {1: optimal_centering(0.5), 2: optimal_centering(config.p_right)}
        self.centering_distance: dict[int, list[float]] = {1: [], 2: []}
        self.steps_to_touch: list[int] = []
        self.hand_x_at_isi_end: dict[int, list[float]] = {1: [], 2: []}
        self._onset_tick: int | None = None
        self._presented = self._touched = 0

    def step_reward(self, master: Master) -> float:
        return float(master.outputs["user"]["reaching.reward"])

    def on_start(self, master: Master) -> None:
        self._presented = master.outputs["user"]["reaching.targets_presented"]
        self._touched = master.outputs["user"]["reaching.targets_touched"]

    def on_tick(self, master: Master, tick: int) -> None:
        user, world = master.outputs["user"], master.outputs["world"]
        if user["reaching.targets_presented"] > self._presented:
            self._onset_tick = tick
        if user["reaching.targets_touched"] > self._touched and self._onset_tick is not None:
            self.steps_to_touch.append(tick - self._onset_tick)
        self._presented, self._touched = user["reaching.targets_presented"], user["reaching.targets_touched"]
        if user["reaching.isi_end"]:
            phase = user["reaching.curriculum_phase"]
            self.hand_x_at_isi_end[phase].append(world["hand_x"])
            hand = np.array([world["hand_x"], world["hand_y"], world["hand_z"]])
            self.centering_distance[phase].append(float(np.linalg.norm(hand - self.optimum[phase])))

    def summary(self, master: Master) -> dict:
        user = master.outputs["user"]

        def halves(values):
            return {"first_half": fmean(values[1]) if values[1] else None,
                    "second_half": fmean(values[2]) if values[2] else None}

        return {
            "episode_return": self.episode_return,
            "targets_presented": user["reaching.targets_presented"],
            "targets_touched": user["reaching.targets_touched"],
            "mean_steps_to_touch": fmean(self.steps_to_touch) if self.steps_to_touch else None,
            "hand_x_at_isi_end": halves(self.hand_x_at_isi_end),
            "centering_distance": halves(self.centering_distance),
        }


def optimal_centering(p_right: float) -> np.ndarray:
    """The expected target position (su) when P(x = +9) = p_right: the study's optimal waiting place."""
    return np.array([9.0 * (2.0 * p_right - 1.0), 9.0, 0.0])
