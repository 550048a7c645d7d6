"""Scripted home-assistant baseline: understand the request from what the person says, then do it.

It reads the semantic input when there is one (the intent axis and target
slot with the largest values of the mean of the last few embeddings heard), remembers
the last request it understood and carries it out step by step:

    navigation instruction (room r)   navigate(r)
    information request (topic t)     go to the person, answer(t)
    action request (object o)         go to o's room, pick(o), go to the person, place
    small talk                        go to the person, chat
    nothing understood (yet)          wait (the person repeats a pending request)

A request counts as done once its last action finished; the same request
heard again within 6 s is the person finishing the sentence, not a new ask.
Success feedback, when it comes, confirms it. Asked while an action runs
(interruptible runs), it lets the action run on unless it has understood a
new request, which it turns to at once.

It can also label another driver's run (DAgger: the agent drives, it says
what it would have done): advise(obs) is its decision, carried_out(decision)
tells it what was done instead. Its memory follows what was done: a request
counts as done only when its last action was carried out, and an action it
did not choose serves nothing, so that it turns from it to the request.
"""

from __future__ import annotations

import numpy as np

from twin.policy.core import Observation, Policy
from twin.scenarios.home import observation as o
from twin.scenarios.home.actions import CONTINUE, K, index
from twin.scenarios.home.flat import HomeMap
from twin.scenarios.user_behaviour import OBJECTS, ROOMS, TOPICS, Intent

NAVIGATION, INFORMATION, ACTION = Intent.NAVIGATION_INSTRUCTION, Intent.INFORMATION_REQUEST, Intent.ACTION_REQUEST


class HomeBaseline(Policy):
    """config: the run's HomeConfig."""

    def __init__(self, config) -> None:
        self.dt = config.control_step
        self.interruptible = config.decision_period > 0
        self.map = HomeMap()
        self.user_room = self.map.room_of(*self.map.user)
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.request: tuple[int, int] | None = None  # (intent, target)
        self.chatting = False
        self._utterance: list[np.ndarray] = []
        self._silent_for = 0.0
        self._done: tuple[tuple[int, int], float] | None = None
        self._clock = 0.0
        self._serving: tuple[int, int] | None = None  # the request the running action serves
        self._advised: tuple[int, str | None] | None = None  # the last advice and what carrying it out means

    def _listen(self, v: np.ndarray) -> None:
        if v[o.SEMANTIC_MISSING] > 0.5:
            self._silent_for += self.dt
            if self._silent_for > 1.0:
                self._utterance = []
            return
        self._silent_for = 0.0
        self._utterance = self._utterance[-4:] + [v[o.SEMANTIC]]
        embedding = np.mean(self._utterance, axis=0)
        intent = int(np.argmax(embedding[o.EMBEDDING_INTENTS]))
        social = embedding[o.EMBEDDING_SOCIAL]
        if social > 0.5 and social > embedding[intent]:
            self.chatting, self.request = True, None
        elif embedding[intent] > 0.5:
            heard = (intent, int(np.argmax(embedding[o.EMBEDDING_TARGETS])))
            if self._done and self._done[0] == heard and self._clock - self._done[1] < 6.0:
                return
            self.request, self.chatting = heard, False

    def act(self, obs: Observation) -> int:
        decision = self.advise(obs)
        self.carried_out(decision)
        return decision

    def advise(self, obs: Observation) -> int:
        """What it would decide on `obs`; its memory changes as carried_out(decision) says."""
        v = obs.vector
        self._clock = obs.tick * self.dt
        self._listen(v)
        if v[o.FEEDBACK][o.FEEDBACK_SUCCESS] > 0.5:  # success feedback: whatever it was, it is done
            self.request = None
        running = int(np.argmax(v[o.ACTION])) != K["none"]
        if self.interruptible and running and self.request in (None, self._serving):
            decision, outcome = CONTINUE, None
        else:
            decision, outcome = self._plan(o.room(v), o.holding(v))
        self._advised = (decision, outcome)
        return decision

    def carried_out(self, decision: int) -> None:
        """Tells it the decision made on the observation it last advised on (its own, or a driver's)."""
        advised, outcome = self._advised
        if decision == CONTINUE:  # the running action runs on, serving what it served
            return
        if decision != advised:  # not its plan: the action serves no request, so it turns to the one it has
            self._serving = None
            return
        self._serving = self.request
        if outcome == "finishes":
            self._done, self.request = (self.request, self._clock), None
        elif outcome == "chats":
            self.chatting = False

    def _plan(self, room: int, holding: int) -> tuple[int, str | None]:
        """The next decision, and what carrying it out means: "finishes" the request, "chats", or None."""
        at_user = room == self.user_room  # speech and placing walk up to the person from there
        if self.request is None:
            if self.chatting:
                if at_user:
                    return index("chat"), "chats"
                return index("navigate", self.user_room), None
            if holding >= 0:  # hands full with nothing asked: hand it over
                return (index("place") if at_user else index("navigate", self.user_room)), None
            return index("wait"), None
        intent, target = self.request
        if intent == NAVIGATION:
            if target >= len(ROOMS):
                return index("clarify"), "finishes"
            return index("navigate", target), "finishes"
        if intent == INFORMATION:
            if target >= len(TOPICS):
                return index("clarify"), "finishes"
            if not at_user:
                return index("navigate", self.user_room), None
            return index("answer", target), "finishes"
        if target >= len(OBJECTS):  # action request for an object that does not exist
            return index("clarify"), "finishes"
        if holding == target:
            if at_user:
                return index("place"), "finishes"
            return index("navigate", self.user_room), None
        if holding >= 0:
            return (index("place") if at_user else index("navigate", self.user_room)), None
        object_room = self.map.room_of(*self.map.approach[target])
        if room != object_room:
            return index("navigate", object_room), None
        return index("pick", target), None
