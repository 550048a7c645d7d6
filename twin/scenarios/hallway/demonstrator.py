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

It answers the moment an event begins (`answers = "onset"`, the configuration's `metrics.demonstrator`,
the default). With `answers = "state"` it also answers what is still unanswered, as a researcher watching
would: `hello` at every step a person waits with a greeting, `oops` at every step of the window the
stopped guide has heard none, `request_assistance` 1.5 s into a block and 4 s after the last request the
person heard, whoever played them. In its own runs the two play the same sounds at the same steps (each
sound it plays is heard). They differ in the states a learner leads to, where a sound the person could
not hear (played a step before the greeting or the stop began, or dropped while the speaker was busy) or
a request that did not move them leaves the event unanswered: "onset" labels those states no_sound,
"state" the sound still due, which is what DAgger's labels of them should teach.
"""

from __future__ import annotations

import math

from twin.scenarios.user_behaviour import SOUNDS, PersonState

ABSENT, WALKING, GREETING, BLOCKING, STEPPING_ASIDE, ASIDE, GUIDING, STOPPED, LEAVING = (
    PersonState.ABSENT, PersonState.WALKING, PersonState.GREETING, PersonState.BLOCKING, PersonState.STEPPING_ASIDE,
    PersonState.ASIDE, PersonState.GUIDING, PersonState.STOPPED, PersonState.LEAVING)
_SOUND = {name: i for i, name in enumerate(SOUNDS)}
ANSWERS = ("onset", "state")


class Demonstrator:
    """dt: control step, s; answers: "onset" or "state" (above); oops_window: s after the stop within which
    the guide hears an oops (the configuration's people.oops_window)."""

    def __init__(self, dt: float, answers: str = "onset", oops_window: float = 3.0) -> None:
        if answers not in ANSWERS:
            raise ValueError(f"answers must be one of {', '.join(ANSWERS)}, got {answers!r}")
        self.dt, self.answers = dt, answers
        self._state = ABSENT
        self._blocked_steps = 0
        self._first_request, self._repeat = round(1.5 / dt), round(4.0 / dt)
        self._last_request: int | None = None  # ("state") the blocked step the last request the person heard began
        # ("state") An oops begun at the stop's m-th step reaches the guide at step m + 1, within the window while
        # (m + 1) dt <= oops_window; one step less, as the FMU's clock sums dt and may pass the window by a hair.
        self._oops_steps = round(oops_window / dt) - 1
        self._stopped_steps, self._excused = 0, False
        self._greetings_handled = 0
        self._goodbye_in: float | None = None

    @classmethod
    def of(cls, config) -> "Demonstrator":
        """The demonstrator a hallway configuration asks for."""
        return cls(config.control_step, config.demonstrator, config.oops_window)

    def label(self, user, world) -> int:
        """The sound for this step (index into SOUNDS), from the FMU's outputs of this step and the world's of
        the last (the sound that began then, `sound_started`, is what the person hears now)."""
        state, previous = user["hallway.person0.state"], self._state
        heard = world.get("sound_started", 0)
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
            self._stopped_steps, self._excused = 0, False
            return _SOUND["oops"]
        if state == STOPPED and self.answers == "state":
            self._stopped_steps += 1
            self._excused = self._excused or heard == _SOUND["oops"]
            if not self._excused and self._stopped_steps < self._oops_steps:
                return _SOUND["oops"]
        if state == GREETING and (previous != GREETING or self.answers == "state"):
            return _SOUND["hello"]  # ("state": still waiting, for a hello it heard would have ended the greeting)
        if self._goodbye_in is not None:
            self._goodbye_in -= self.dt
            if self._goodbye_in <= 1e-9:
                self._goodbye_in = None
                return _SOUND["thankyou-bye"]
        if state == BLOCKING:
            if previous != BLOCKING:
                self._blocked_steps, self._last_request = 0, None
                return _SOUND["oh_surprised_block"]
            self._blocked_steps += 1
            return _SOUND["request_assistance"] if self._request_due(heard) else _SOUND["no_sound"]
        if state == ASIDE and previous == STEPPING_ASIDE:
            return _SOUND["thankyou-bye"]
        if state == GUIDING and previous in (ABSENT, WALKING, LEAVING):
            return _SOUND["happy"]
        return _SOUND["no_sound"]

    def _request_due(self, heard: int) -> bool:
        """Whether to ask for way at this step of a block: "onset", 1.5 s into it and every 4 s after;
        "state", 1.5 s into it and 4 s after the last request the person heard (until one is heard)."""
        if self.answers == "onset":
            since = self._blocked_steps - self._first_request
            return since >= 0 and since % self._repeat == 0
        if heard == _SOUND["request_assistance"]:
            self._last_request = self._blocked_steps - 1
        if self._blocked_steps < self._first_request:
            return False
        return self._last_request is None or self._blocked_steps - self._last_request >= self._repeat
