"""Home assistant: the policy picks one of the discrete actions when the robot is free; the controller
carries it out to the end: speech (after walking up to the person, when in their room) and gestures for
their duration, drives along a planned path (A* on the flat's occupancy grid, pure pursuit on the wheels
over CAN), picks and places after driving up to the object or the person.

Interruptible runs (decision_period > 0): while an action runs, the policy is asked again every
decision_period seconds and on new evidence (the person starts to speak). It answers CONTINUE (or the
running action again) to let it run on, or another action, which replaces it at once: a drive stops where
it is, speech breaks off; the person's model judges only actions that finish."""

from __future__ import annotations

import gymnasium
import numpy as np

import robots
from twin.can.joints import WHEEL_SPEED
from twin.errors import TwinError
from twin.policy.controller import Controller, decision_index
from twin.policy.core import Observation
from twin.robots.mobile import CAN_JOINTS, wheel_speeds
from twin.robots.navigation import follow
from twin.scenarios.home import observation
from twin.scenarios.home.actions import ACTIONS, CONTINUE, DURATION_S, K, name
from twin.scenarios.home.flat import HomeMap, OccupancyGrid
from twin.scenarios.home.reward import EmotionReading

SPEECH = {K["answer"], K["acknowledge"], K["clarify"], K["chat"]}


class HomeController(Controller):
    dbc = robots.path("mobile_base.dbc")
    joints = CAN_JOINTS
    messages = WHEEL_SPEED

    def __init__(self, config) -> None:
        super().__init__(config)
        self.map = HomeMap()
        self.grid = OccupancyGrid(self.map)  # under a millisecond to build
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (observation.SIZE,), np.float64)
        self.interruptible = config.decision_period > 0
        # Decisions every this many ticks while an action runs (at least every tick).
        self.period_ticks = max(1, round(config.decision_period / config.control_step)) if self.interruptible else 0
        self.decisions = len(ACTIONS) + int(self.interruptible)  # a Python int: it goes into JSON schemas
        self.decision_space = gymnasium.spaces.Discrete(self.decisions)
        self.action_space = self.decision_space
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.action: int | None = None
        self.kind, self.arg = K["none"], -1
        self.emotion = EmotionReading(self.config.emotion_window, self.config.emotion_weights)
        self._state: dict = {}
        self._started = False
        self._since_decision = 0  # ticks the running action has run since the policy was last asked
        self._heard = False  # the person started to speak this tick
        self._was_speaking = False

    def needs_decision(self) -> bool:
        if self.action is None:
            return True
        return self.interruptible and (self._since_decision >= self.period_ticks or self._heard)

    def observe(self, tick, inputs, positions, velocities) -> Observation:
        self._inputs = inputs
        speaking = not inputs["home.semantic_missing"]
        self._heard, self._was_speaking = speaking and not self._was_speaking, speaking
        vector = observation.observe(inputs, self.emotion.update(inputs), self.kind)
        return Observation(tick, vector, positions, velocities)

    def decide(self, decision) -> None:
        decision = int(decision)
        if not 0 <= decision < self.decisions:
            raise TwinError(f"home action {decision} is not one of 0-{self.decisions - 1}")
        self._since_decision, self._heard = 0, False
        if decision == CONTINUE or decision == self.action:
            if self.action is not None:
                return  # the running action runs on
            decision = ACTIONS.index((K["wait"], -1))  # nothing to continue: wait
        self.action = decision
        self.kind, self.arg = ACTIONS[self.action]
        self._state = {"elapsed": 0.0, "path": None, "phase": "go"}
        self._started = True

    def command(self, tick, obs):
        wheels, pick, place, done = (0.0, 0.0), -1, False, False
        if self.action is not None:
            wheels, pick, place, done = self._execute()
        outputs = {"action": -1 if self.action is None else self.action, "action_kind": self.kind,
                   "action_arg": self.arg, "action_done": done, "action_started": self._started,
                   "pick": pick, "place": place}
        self._started = False
        self._since_decision += 1
        if done:
            self.action, self.kind, self.arg = None, K["none"], -1
        return list(wheels), outputs

    # ------------------------------------------------------------------ execution

    def _pose(self):
        i = self._inputs
        return float(i["pose_x"]), float(i["pose_y"]), float(i["pose_yaw"])

    def _drive(self, goal) -> tuple[tuple[float, float], bool]:
        """Wheel speeds towards goal; True once there (or the drive failed: no path, time out).
        After a bump the robot backs off for half a second and plans again."""
        state, pose = self._state, self._pose()
        if self._inputs.get("collision"):
            state["backing"], state["path"] = 0.5, None
        if state.get("backing", 0.0) > 0.0:
            state["backing"] -= self.config.control_step
            return wheel_speeds(-0.15, 0.0), False
        if state["path"] is None:
            state["path"] = self.grid.plan(pose[:2], goal)
            if state["path"] is None:
                return (0.0, 0.0), True
        v, w, arrived = follow(state["path"], pose, self.config.cruise_speed)
        timed_out = state["elapsed"] > self.config.navigation_timeout
        return wheel_speeds(v, w), arrived or timed_out

    def _execute(self):
        state, dt = self._state, self.config.control_step
        state["elapsed"] += dt
        kind, arg, inputs = self.kind, self.arg, self._inputs
        if kind in SPEECH and state["phase"] == "go":
            # Talking happens face to face: in the person's room, walk up to them first.
            if int(inputs["room"]) == self.map.room_of(*self.map.user) and not inputs["near_user"]:
                wheels, there = self._drive(self.map.place_point)
                if not there:
                    return wheels, -1, False, False
            state["phase"], state["elapsed"] = "speak", 0.0
        if kind in DURATION_S:
            return (0.0, 0.0), -1, False, state["elapsed"] >= DURATION_S[kind] - 1e-9
        if kind == K["navigate"]:
            wheels, there = self._drive(self.map.service_points[arg])
            return wheels, -1, False, there
        if kind == K["pick"]:
            home_room = self.map.room_of(*self.map.approach[arg][:2])
            if state["phase"] == "go":
                if int(inputs["room"]) != home_room or int(inputs["holding"]) >= 0:
                    return (0.0, 0.0), -1, False, True  # cannot: not here, or the hands are full
                wheels, there = self._drive(self.map.approach[arg])
                if there:
                    state["phase"], state["grip"] = "grip", 0.0
                return wheels, -1, False, False
            state["grip"] += dt
            held = int(inputs["holding"]) == arg
            return (0.0, 0.0), arg, False, held or state["grip"] > 1.5
        # place: drive up to the person, put the object down
        if state["phase"] == "go":
            if int(inputs["holding"]) < 0 or int(inputs["room"]) != self.map.room_of(*self.map.user):
                return (0.0, 0.0), -1, False, True
            wheels, there = self._drive(self.map.place_point)
            if there:
                state["phase"] = "release"
            return wheels, -1, False, False
        released = int(inputs["holding"]) < 0
        return (0.0, 0.0), -1, not released, released

    # ------------------------------------------------------------------ outputs

    def idle_outputs(self):
        return {"action": -1, "action_kind": K["none"], "action_arg": -1, "action_done": False,
                "action_started": False, "pick": -1, "place": False}

    def from_action(self, action):
        return int(np.asarray(action).item())

    def to_action(self, decision):
        return int(decision)

    @property
    def safe_action(self):
        """Wait; in an interruptible run with an action running, let it run on (a policy service that does not
        answer should not break off a delivery)."""
        if self.interruptible and self.action is not None:
            return CONTINUE
        return ACTIONS.index((K["wait"], -1))

    def external_description(self):
        return {"actions": [name(a) for a in range(self.decisions)]}

    def external_decision_schema(self):
        return {"type": "object", "required": ["action"], "properties": {"action": {
            "type": "integer", "minimum": 0, "maximum": self.decisions - 1,
            "description": "an index into the init config's actions"}}}

    def external_outputs(self, decision):
        return {"action": int(decision)}

    def external_decision(self, outputs):
        return decision_index(outputs, "action", self.decisions)
