"""Parameters of the home-assistant scenario; defaults follow the home-assistant study where it gives them."""

from __future__ import annotations

from dataclasses import dataclass

from twin.config import setting
from twin.scenarios.user_behaviour import SPARSITY, Scenario

# Per 0.1 s step: intents last about 100 s, requests are kept up for a minute or two; a satisfied
# person goes idle, then asks again.
INTENT_TRANSITION = [[0.999, 0.0005, 0.0005], [0.0005, 0.999, 0.0005], [0.0005, 0.0005, 0.999]]
CATEGORY_TRANSITION = [
    [0.9988, 0.0006, 0.0003, 0.0002, 0.0001],
    [0.0060, 0.9900, 0.0015, 0.0015, 0.0010],
    [0.0006, 0.0002, 0.9990, 0.0001, 0.0001],
    [0.0030, 0.0030, 0.0005, 0.9920, 0.0015],
    [0.0030, 0.0030, 0.0005, 0.0015, 0.9920],
]


@dataclass(frozen=True)
class HomeConfig:
    steps: int = setting(3000, "run", "control steps in an episode (5 minutes)", minimum=1,
                       maximum=100_000_000)
    seed: int = setting(0, "run", "seed of the person and of random policies", minimum=0,
                      maximum=2**31 - 1)
    control_step: float = setting(0.1, "run", "seconds per control step", minimum=0.01, maximum=10.0)
    physics_substeps: int = setting(5, "run", "base motion and bumper checks per control step", minimum=1,
                                  maximum=1000)

    intent_transition: list[list[float]] = setting(
        INTENT_TRANSITION, "person", "intent Markov chain per step, rows: navigation_instruction, "
        "information_request, action_request", minimum=0.0, maximum=1.0, shape=(3, 3), row_sums=1.0)
    category_transition: list[list[float]] = setting(
        CATEGORY_TRANSITION, "person", "behaviour-category Markov chain per step, rows: request_help, idle, "
        "urgent, chatting, busy", minimum=0.0, maximum=1.0, shape=(5, 5), row_sums=1.0)
    speech_noise: float = setting(1.0, "person", "scale of the speech-feature noise", minimum=0.0)
    face_noise: float = setting(1.0, "person", "scale of the action-unit noise", minimum=0.0)
    semantic_noise: float = setting(0.3, "person", "sd of the semantic-embedding noise", minimum=0.0)
    speech_dropout: float = setting(0.1, "person", "P(speech lost in a step although the person speaks)", 0.0, 1.0)
    face_dropout: float = setting(0.1, "person", "P(face lost in a step although in view)", 0.0, 1.0)
    semantic_dropout: float = setting(0.1, "person", "P(semantic input lost although the person speaks)", 0.0, 1.0)
    speak_interval: float = setting(5.0, "person", "s before a pending request is said again", minimum=0.5)
    urgent_speak_interval: float = setting(3.0, "person", "s before an urgent request is said again", minimum=0.5)
    idle_threshold: float = setting(3.0, "person", "s of robot inactivity on a pending request that count as idle",
                                    minimum=0.1)

    sparsity: str = setting("moderate", "feedback", "how sparse the feedback is", choices=SPARSITY)
    drop_probability: list[float] = setting([0.25, 0.6, 0.85], "feedback",
                                            "P(a step's feedback is lost) at light, moderate, heavy sparsity",
                                            minimum=0.0, maximum=1.0, shape=(3,))

    # lambda_1 and lambda_2 (with f_emo centred) make completing tasks the largest part of what tells a good
    # policy's return from a poor one (docs/results/home.md, "The reward").
    reward_success: float = setting(10.0, "reward", "lambda_1 of eq. (2): weight of task success")
    reward_emotion: float = setting(0.1, "reward", "lambda_2: weight of the emotional positivity score")
    reward_load: float = setting(0.5, "reward", "lambda_3: weight of the person's load change")
    reward_idle: float = setting(0.1, "reward", "lambda_4: weight of the idleness indicator")
    emotion_baseline: float = setting(0.5, "reward", "f_emo's neutral value, subtracted before weighting: a "
                                      "person neither pleased nor displeased adds nothing (0: eq. (2) as printed)",
                                      minimum=0.0, maximum=1.0)
    emotion_weights: list[float] = setting([0.5, 0.3, 0.2], "reward",
                                           "speech : face : semantic weights of the emotional positivity fusion",
                                           minimum=0.0, shape=(3,))
    emotion_window: int = setting(4, "reward", "frames the fused emotion score is smoothed over (3-5)",
                                  minimum=1, maximum=10)

    decision_period: float = setting(
        0.0, "robot", "s between the policy's decisions while an action runs, which it may change or let run on "
        "(the decision 'continue'); it is also asked when the person starts to speak. 0: only when the action "
        "is done, and no 'continue'", minimum=0.0, maximum=60.0)
    cruise_speed: float = setting(0.5, "robot", "navigation speed, m/s", minimum=0.05, maximum=1.0)
    reach: float = setting(1.0, "robot", "an object within this distance of the robot's centre can be picked up, m",
                           minimum=0.1)
    near_user: float = setting(1.6, "robot", "the robot talks with the person within this distance, m", minimum=0.5)
    navigation_timeout: float = setting(60.0, "robot", "a drive that has not arrived after this long fails, s",
                                        minimum=1.0)
    watchdog_s: float = setting(0.3, "robot", "wheel drivers stop after this long without a valid command, s",
                                minimum=0.0)
    can_timeout_s: float = setting(2.0, "can", "how long a CAN node waits for a tick's frames from another "
                                               "process, s", minimum=0.001)

    def fmu_start_values(self) -> dict:
        values = {"scenario": int(Scenario.HOME), "seed": self.seed, "control_period": self.control_step,
                  "home.sparsity": SPARSITY.index(self.sparsity)}
        for i, row in enumerate(self.intent_transition):
            for j, p in enumerate(row):
                values[f"home.intent_transition_{i}_{j}"] = p
        for i, row in enumerate(self.category_transition):
            for j, p in enumerate(row):
                values[f"home.category_transition_{i}_{j}"] = p
        for level, p in zip(SPARSITY, self.drop_probability):
            values[f"home.drop_{level}"] = p
        for name in ("speech_noise", "face_noise", "semantic_noise", "speech_dropout", "face_dropout",
                     "semantic_dropout", "speak_interval", "urgent_speak_interval", "idle_threshold"):
            values[f"home.{name}"] = getattr(self, name)
        return values
