"""Home assistant: one of 21 actions when the robot is free, from the person's signals and the robot's state;
the person's intent (or behaviour category) as what the belief tracks."""

from __future__ import annotations

import numpy as np

from twin.errors import TwinError
from twin.participant import Values
from twin.scenarios.home import observation as o
from twin.scenarios.home.actions import ACTIONS, CONTINUE, K
from twin.scenarios.home.reward import face_positivity
from twin.scenarios.task import Intents, Task, modality
from twin.scenarios.user_behaviour import CATEGORIES, INTENTS, OBJECT_ROOMS

NET = {"net_arch": [128, 128, 128]}  # "a three layer fully connected policy network"
PPO = {"n_steps": 512, "n_epochs": 4, "batch_size": 64, "learning_rate": 3e-4, "gamma": 0.99, "gae_lambda": 0.95,
       "clip_range": 0.2, "ent_coef": 0.01, "policy_kwargs": NET}  # study 000, section 3.5
# The smallest rise of the person's load that something the robot does causes at once (speaking to them
# while they are busy; a wrong answer 0.2, a bump 0.3): an explicit interruption (Δact).
LOAD_JUMP = 0.1
_SEMANTIC_INPUT = slice(o.SEMANTIC.start, o.SENTIMENT + 1)  # the embedding and its sentiment


class HomeTask(Task):
    scenario = "home"
    algorithms = ("ppo",)
    state_size = o.SIZE
    defaults = {"ppo": PPO}
    targets = ("intent", "category")

    def state(self, vector):
        return np.nan_to_num(np.asarray(vector, dtype=np.float32))

    def intents(self, target: str = "intent") -> Intents:
        return HomeIntents(target)

    def confidence(self, vector):
        """The share of the speech, face and semantic channels present."""
        return 1.0 - float(np.mean([vector[o.SPEECH_MISSING], vector[o.FACE_MISSING], vector[o.SEMANTIC_MISSING]]))

    def without_intent(self, state):
        """The semantic embedding's intent axes zeroed: they one-hot-encode what the person asks for (the target
        slots, shared by the three intents, stay)."""
        state = state.copy()
        state[o.SEMANTIC.start + o.EMBEDDING_INTENTS.start:o.SEMANTIC.start + o.EMBEDDING_INTENTS.stop] = 0.0
        return state

    def action_mask(self, vector):
        """Picking with full hands or outside the object's room, placing with empty hands: unsafe. Continuing
        (interruptible runs) with no action running: meaningless."""
        room, holding = o.room(vector), o.holding(vector)
        mask = np.ones(self.action_space.n, dtype=np.float32)
        if len(mask) > CONTINUE:
            mask[CONTINUE] = float(np.argmax(vector[o.ACTION]) != K["none"])
        for i, (kind, arg) in enumerate(ACTIONS):
            if kind == K["pick"] and (holding >= 0 or OBJECT_ROOMS[arg] != room):
                mask[i] = 0.0
            elif kind == K["place"] and holding < 0:
                mask[i] = 0.0
        return mask

    def emotion(self, vector):
        """f_emo, the robot's fused and smoothed reading of the person's emotional positivity."""
        return float(vector[o.EMOTION])

    def lets_run_on(self, action):
        return action == CONTINUE

    def deviation(self, vector, previous):
        """[Δspeech, Δface, Δact] of eq. (7): the fall of the speech-emotion confidence and of the face's
        positivity since the last tick, and an interruption: idle feedback, or the person's load risen by
        LOAD_JUMP or more since the last feedback. A pending request alone raises the load 0.02 a second
        (0.05 urgent), so any rise would make every feedback on a request being served an interruption."""
        if previous is None:
            return np.zeros(3)

        def speech(v):
            return None if v[o.SPEECH_MISSING] > 0.5 else float(v[o.SPEECH_EMOTION])

        def face(v):
            return None if v[o.FACE_MISSING] > 0.5 else face_positivity(5.0 * np.asarray(v[o.FACE]))

        def fall(a, b):
            return 0.0 if a is None or b is None else max(0.0, a - b)

        feedback = vector[o.FEEDBACK]
        interrupted = float(feedback[o.FEEDBACK_PRESENT] > 0.5 and (feedback[o.FEEDBACK_IDLE] > 0.5
                                                                    or feedback[o.FEEDBACK_LOAD] >= LOAD_JUMP))
        return np.array([fall(speech(previous), speech(vector)), fall(face(previous), face(vector)), interrupted])


class HomeIntents(Intents):
    """The person's intent (navigation instruction, information request, action request) or, with
    target='category', their behaviour category; evidence: the speech, face and semantic channels."""

    size = 24

    def __init__(self, target: str = "intent") -> None:
        if target not in HomeTask.targets:
            raise TwinError(f"the home belief tracks 'intent' or 'category', not '{target}'")
        self.target = target
        self.names = INTENTS if target == "intent" else CATEGORIES

    def truth(self, user: Values) -> int:
        return int(user[f"home.{self.target}"])

    def features(self, vector: np.ndarray) -> np.ndarray:
        speech, s_missing = modality(vector[o.SPEECH], vector[o.SPEECH_MISSING])
        face, f_missing = modality(vector[o.FACE], vector[o.FACE_MISSING])
        semantic, m_missing = modality(vector[_SEMANTIC_INPUT], vector[o.SEMANTIC_MISSING])
        if s_missing and f_missing and m_missing:
            return None
        return np.concatenate([[s_missing], speech, [f_missing], face, [m_missing], semantic])
