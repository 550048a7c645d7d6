"""The study's researcher: which sound the robot should play at each moment of the three events.

During the hallway study a researcher chose the robot's sound while watching
the events; the demonstrator does the same from the user-behaviour FMU's
ground truth (the actor's state), one label per control step, mostly
no_sound. It is the reference for the sound precision and recall of a run
and the teacher of `twin record`.

    a greeting begins             -> hello
    the greeting was answered     -> thankyou-bye 2 s later, as the person walks on
    the robot comes upon a person -> oh_surprised_block (within 2 m), then request_assistance
    blocking the way                 after 1.5 s and again every 4 s while they stay
    the person has made way       -> thankyou-bye
    a guide first leads           -> happy
    the guide stops suddenly      -> oops
"""

from __future__ import annotations

import math

from twin.scenarios.user_behaviour import SOUNDS, PersonState

ABSENT, WALKING, GREETING, BLOCKING, STEPPING_ASIDE, ASIDE, GUIDING, LEAVING = (
    PersonState.ABSENT, PersonState.WALKING, PersonState.GREETING, PersonState.BLOCKING, PersonState.STEPPING_ASIDE,
    PersonState.ASIDE, PersonState.GUIDING, PersonState.LEAVING)
_SOUND = {name: i for i, name in enumerate(SOUNDS)}


class Demonstrator:
    """dt: control step, s."""

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self._state = ABSENT
        self._blocked_steps = 0
        self._first_request, self._repeat = round(1.5 / dt), round(4.0 / dt)
        self._greetings_handled = 0
        self._goodbye_in: float | None = None

    def label(self, user, world) -> int:
        """The sound for this step (index into SOUNDS), from the FMU's and the world's outputs of this step."""
        state, previous = user["hallway.person0.state"], self._state
        near = math.hypot(user["hallway.person0.x"] - world["pose_x"],
                          user["hallway.person0.y"] - world["pose_y"]) < 2.0
        if state == BLOCKING and not near:
            state = ABSENT  # not met yet: nothing to react to
        self._state = state
        handled = user["hallway.events_handled_greet"]
        if handled > self._greetings_handled:
            self._goodbye_in = 2.0
        self._greetings_handled = handled
        if user["hallway.sudden_stop"]:
            return _SOUND["oops"]
        if state == GREETING and previous != GREETING:
            return _SOUND["hello"]
        if self._goodbye_in is not None:
            self._goodbye_in -= self.dt
            if self._goodbye_in <= 1e-9:
                self._goodbye_in = None
                return _SOUND["thankyou-bye"]
        if state == BLOCKING:
            if previous != BLOCKING:
                self._blocked_steps = 0
                return _SOUND["oh_surprised_block"]
            self._blocked_steps += 1
            since = self._blocked_steps - self._first_request
            if since >= 0 and since % self._repeat == 0:
                return _SOUND["request_assistance"]
            return _SOUND["no_sound"]
        if state == ASIDE and previous == STEPPING_ASIDE:
            return _SOUND["thankyou-bye"]
        if state == GUIDING and previous in (ABSENT, WALKING, LEAVING):
            return _SOUND["happy"]
        return _SOUND["no_sound"]
