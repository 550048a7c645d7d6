"""What a home run reports: task completion per type, intent-change latency, feedback fraction, return; and
each step's reward, eq. (2)."""

from __future__ import annotations

from statistics import fmean

from twin.master import Master
from twin.scenarios.core import Metrics
from twin.scenarios.home.actions import serves
from twin.scenarios.home.flat import HomeMap
from twin.scenarios.home.reward import TERMS, EmotionReading, terms, weights
from twin.scenarios.user_behaviour import TASKS


class HomeMetrics(Metrics):
    """Intent-change latency: from a change of intent that brings a new request until the robot first
    starts an action towards the new request (actions.serves); a change overtaken by the next one counts
    not, nor one the action under way serves already (counted apart). Kept per task type, every latency,
    for the distribution."""

    def __init__(self, config) -> None:
        self.config = config
        self.emotion = EmotionReading(config.emotion_window, config.emotion_weights)
        self.feedback_steps = self.steps = 0
        self.latencies: dict[str, list[float]] = {t: [] for t in TASKS}  # TASKS in the FMU's intent order
        self.terms = [0.0] * len(TERMS)  # eq. (2)'s signals summed over the episode, unweighted
        self._changes = 0
        self._changed_at: float | None = None
        self._user_room = HomeMap().room_of(*HomeMap().user)
        self.already_served = 0  # changes to a request the running action happened to serve: no latency

    def on_start(self, master: Master) -> None:
        self._changes = master.outputs["user"]["home.intent_changes"]

    def step_reward(self, master: Master) -> float:
        signals = terms(self.config, master.outputs["user"], self.emotion.update(master.outputs["user"]))
        self.terms = [total + s for total, s in zip(self.terms, signals)]
        return sum(w * s for w, s in zip(weights(self.config), signals))

    def on_tick(self, master: Master, tick: int) -> None:
        user, policy = master.outputs["user"], master.outputs["policy"]
        self.steps += 1
        self.feedback_steps += bool(user["home.feedback_present"])
        if user["home.intent_changes"] > self._changes:
            self._changes = user["home.intent_changes"]
            self._changed_at = master.time if user["home.request_active"] else None
            if self._changed_at is not None and self._serving(user, policy):  # the robot was on its way already
                self._changed_at = None
                self.already_served += 1
        if self._changed_at is not None and policy["action_started"] and self._serving(user, policy):
            self.latencies[TASKS[user["home.intent"]]].append(master.time - self._changed_at)
            self._changed_at = None

    def _serving(self, user, policy) -> bool:
        """Whether the robot's action (the one starting, or under way) serves the person's request."""
        return serves(user["home.intent"], user.get("home.request_target"), policy["action_kind"],
                      policy["action_arg"], self._user_room)

    def summary(self, master: Master) -> dict:
        user = master.outputs["user"]
        requested = {t: user[f"home.tasks_requested_{t}"] for t in TASKS}
        completed = {t: user[f"home.tasks_completed_{t}"] for t in TASKS}
        every = [latency for values in self.latencies.values() for latency in values]
        return {
            "episode_return": self.episode_return,
            # what each of eq. (2)'s terms added to the return (lambda times the summed signal)
            "return_terms": {name: w * total for name, w, total in zip(TERMS, weights(self.config), self.terms)},
            "sparsity": self.config.sparsity,
            "tasks_requested": requested,
            "tasks_completed": completed,
            "completion_rate": {t: (completed[t] / requested[t] if requested[t] else None) for t in TASKS},
            "intent_change_latency_s": fmean(every) if every else None,
            "intent_changes_followed": len(every),
            "intent_changes_already_served": self.already_served,
            "intent_change_latencies_s": {t: list(values) for t, values in self.latencies.items()},
            "feedback_fraction": self.feedback_steps / self.steps if self.steps else 0.0,
        }
