"""What a hallway run reports: the events, the sounds against the demonstrator's, collisions, time to goal;
and each step's reward."""

from __future__ import annotations

from twin.master import Master
from twin.scenarios.core import Metrics
from twin.scenarios.hallway.demonstrator import Demonstrator
from twin.scenarios.user_behaviour import EVENTS, SOUNDS


def match(played: list[int], labels: list[int], window: int) -> int:
    """Pairs of a played sound and a label at most `window` ticks apart, each used once (greedy, in time order)."""
    pairs, j, used = 0, 0, set()
    for tick in played:
        while j < len(labels) and labels[j] < tick - window:
            j += 1
        k = j
        while k < len(labels) and labels[k] <= tick + window:
            if k not in used:
                used.add(k)
                pairs += 1
                break
            k += 1
    return pairs


def reward(previous: dict, user: dict, world: dict, goal_x: float) -> float:
    """The hallway's task reward for a step: +1 for each event handled, -1 for running into a person,
    -0.2 for bumping into anything else, +2 on reaching the goal, -0.01 a step until then."""
    handled = sum(user[f"hallway.events_handled_{e}"] - previous["user"][f"hallway.events_handled_{e}"] for e in EVENTS)
    r = handled - (0.01 if previous["world"]["pose_x"] < goal_x else 0.0)
    if world["person_contact"]:
        r -= 1.0
    elif world["collision"] and not previous["world"]["collision"]:
        r -= 0.2
    if world["pose_x"] >= goal_x > previous["world"]["pose_x"]:
        r += 2.0
    return r


class HallwayMetrics(Metrics):
    def __init__(self, config) -> None:
        self.config = config
        self.demonstrator = Demonstrator.of(config)
        self.played: dict[int, list[int]] = {i: [] for i in range(len(SOUNDS))}
        self.labels: dict[int, list[int]] = {i: [] for i in range(len(SOUNDS))}
        self.collisions = 0
        self.goal_tick: int | None = None
        self._previous_world: dict | None = None
        self._scored: dict | None = None  # the outputs the last reward was scored on

    def _snapshot(self, master: Master) -> dict:
        return {"user": dict(master.outputs["user"]), "world": dict(master.outputs["world"])}

    def on_start(self, master: Master) -> None:
        self._previous_world = dict(master.outputs["world"])

    def step_reward(self, master: Master) -> float:
        # The user's first step has no transition of the world's before it to score.
        now, previous = self._snapshot(master), self._scored
        self._scored = now
        return 0.0 if previous is None else reward(previous, now["user"], now["world"], self.config.goal_x)

    def on_tick(self, master: Master, tick: int) -> None:
        user, world = master.outputs["user"], master.outputs["world"]
        self.labels[self.demonstrator.label(user, world)].append(tick)
        self.played[world["sound_started"]].append(tick)
        if world["collision"] and not self._previous_world["collision"]:
            self.collisions += 1
        if self.goal_tick is None and world["pose_x"] >= self.config.goal_x:
            self.goal_tick = tick
        self._previous_world = dict(world)

    def summary(self, master: Master) -> dict:
        user = master.outputs["user"]
        window = round(self.config.sound_window_s / self.config.control_step)
        precision, recall = {}, {}
        for i, sound in enumerate(SOUNDS):
            played, labels = self.played[i], self.labels[i]
            matched = len(set(played) & set(labels)) if i == 0 else match(played, labels, window)
            precision[sound] = matched / len(played) if played else None
            recall[sound] = matched / len(labels) if labels else None
        return {
            "episode_return": self.episode_return,
            "pedestrians": user["hallway.pedestrian_count"],
            "events_presented": {e: user[f"hallway.events_presented_{e}"] for e in EVENTS},
            "events_handled": {e: user[f"hallway.events_handled_{e}"] for e in EVENTS},
            "sound_precision": precision,
            "sound_recall": recall,
            "collisions": self.collisions,
            "time_to_goal_s": None if self.goal_tick is None else master.clock.time(self.goal_tick),
        }
