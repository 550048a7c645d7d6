"""What a reaching run reports: touches, reaction times and the centering position."""

from __future__ import annotations

from statistics import fmean

from twin.master import Master
from twin.scenarios.core import Metrics


class ReachingMetrics(Metrics):
    """Collects the study's measures from the participants' outputs.

    The centering position is the hand's x (study units) when the
    inter-stimulus interval ends, one step before the next target appears,
    grouped by curriculum half.
    """

    def __init__(self, user: str = "user", robot: str = "robot") -> None:
        self.user, self.robot = user, robot
        self.episode_return = 0.0
        self.steps_to_touch: list[int] = []
        self.hand_x_at_isi_end: dict[int, list[float]] = {1: [], 2: []}
        self._onset_tick: int | None = None
        self._presented = self._touched = 0

    def on_start(self, master: Master) -> None:
        self._presented = master.outputs[self.user]["reaching.targets_presented"]
        self._touched = master.outputs[self.user]["reaching.targets_touched"]

    def on_tick(self, master: Master, tick: int) -> None:
        user, robot = master.outputs[self.user], master.outputs[self.robot]
        self.episode_return += user["reaching.reward"]
        if user["reaching.targets_presented"] > self._presented:
            self._onset_tick = tick
        if user["reaching.targets_touched"] > self._touched and self._onset_tick is not None:
            self.steps_to_touch.append(tick - self._onset_tick)
        self._presented, self._touched = user["reaching.targets_presented"], user["reaching.targets_touched"]
        if user["reaching.isi_end"]:
            self.hand_x_at_isi_end[user["reaching.curriculum_phase"]].append(robot["hand_x"])

    def summary(self, master: Master) -> dict:
        user = master.outputs[self.user]
        halves = {"first_half": self.hand_x_at_isi_end[1], "second_half": self.hand_x_at_isi_end[2]}
        return {
            "episode_return": self.episode_return,
            "targets_presented": user["reaching.targets_presented"],
            "targets_touched": user["reaching.targets_touched"],
            "mean_steps_to_touch": fmean(self.steps_to_touch) if self.steps_to_touch else None,
            "hand_x_at_isi_end": {k: (fmean(v) if v else None) for k, v in halves.items()},
        }
