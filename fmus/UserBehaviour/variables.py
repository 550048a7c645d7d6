"""The variables of UserBehaviour.fmu, in one place.

Running this file writes the files that must agree with each other:
modelDescription.xml (what FMI tools see), variables.c (the C variable table
and start values) and buildDescription.xml (the sources to compile), and the
same model's FMI 3.0 descriptions in fmi3/ (built from the same C code with
fmi3_cs.c: `twin fmu build UserBehaviour/fmi3`). They are committed, so the
FMU's sources stand on their own; a test checks that they are what this file
generates. Standard library only.

    python fmus/UserBehaviour/variables.py
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape

HERE = Path(__file__).resolve().parent
GUID = "{3f6c2a9e-7d41-4b8e-9a35-1c2d7e4f8b60}"
SOURCES = ["fmi2_cs.c", "rng.c", "variables.c", "model.c", "reaching.c", "hallway.c", "home.c"]
SOURCES3 = ["fmi3_cs.c", *SOURCES[1:]]
# The FMI 3.0 type of each FMI 2.0 one (an enumeration stays an Enumeration).
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}

ENUMERATIONS = {
    "Scenario": [("reaching", 1, "Target stimuli of the serial-reaction-time reaching task"),
                 ("hallway", 2, "People meeting a mobile robot in a hospital hallway"),
                 ("home", 3, "A person with changing intents at home with a service robot")],
    "Sound": [("no_sound", 0, "Nothing"), ("happy", 1, "Happy"), ("hello", 2, "Hello"), ("oops", 3, "Oops"),
              ("oh_surprised_block", 4, "Oh, surprised by a block"), ("request_assistance", 5, "Asks for help"),
              ("thankyou-bye", 6, "Thank you, bye")],
    "PersonState": [("absent", 0, "Not in the corridor"), ("walking", 1, "A passer-by"),
                    ("approaching", 2, "Walking up to greet the robot"), ("greeting", 3, "Waving, waiting for an answer"),
                    ("blocking", 4, "Standing in the robot's way"), ("stepping_aside", 5, "Making way"),
                    ("aside", 6, "Has made way, waits for the robot to pass"), ("guiding", 7, "Leading the robot"),
                    ("stopped", 8, "The guide's sudden stop"), ("leaving", 9, "Walking off after an event")],
    "HallwayEvent": [("none", 0, "No event"), ("block", 1, "A person blocks the way"),
                     ("guide", 2, "A guide stops suddenly (error mitigation)"), ("greet", 3, "A person approaches and greets")],
    "Sparsity": [("light", 0, "Light"), ("moderate", 1, "Moderate"), ("heavy", 2, "Heavy")],
    "Intent": [("navigation_instruction", 0, "Go somewhere"), ("information_request", 1, "A question"),
               ("action_request", 2, "Bring something")],
    "Category": [("request_help", 0, "Asks for help"), ("idle", 1, "Nothing to do with the robot"),
                 ("urgent", 2, "Needs help now"), ("chatting", 3, "Wants company and small talk"),
                 ("busy", 4, "Occupied; must not be interrupted")],
    "ActionKind": [("none", 0, "No action"), ("wait", 1, "Wait"), ("answer", 2, "Answer a question"),
                   ("acknowledge", 3, "Acknowledge"), ("clarify", 4, "Ask to clarify"), ("chat", 5, "Small talk"),
                   ("nod", 6, "Nod"), ("wave", 7, "Wave"), ("point", 8, "Point"), ("navigate", 9, "Drive to a room"),
                   ("pick", 10, "Pick an object up"), ("place", 11, "Put the held object down")],
}


@dataclass
class Var:
    name: str
    type: str  # Real, Integer, Boolean or an enumeration name
    causality: str
    field: str  # C member path inside ModelData
    description: str
    start: object = None
    unit: str | None = None
    minimum: float | None = None
    maximum: float | None = None

    @property
    def kind(self) -> str:
        return "Integer" if self.type in ENUMERATIONS else self.type

    @property
    def variability(self) -> str:
        if self.causality == "parameter":
            return "fixed"
        return "continuous" if self.type == "Real" and self.causality == "input" else "discrete"


def P(name, type_, field, start, description, unit=None, minimum=None, maximum=None):
    return Var(name, type_, "parameter", field, description, start, unit, minimum, maximum)


def I(name, type_, field, start, description, unit=None):
    return Var(name, type_, "input", field, description, start, unit)


def O(name, type_, field, description, unit=None):
    return Var(name, type_, "output", field, description, None, unit)


def variables() -> list[Var]:
    v = [
        P("scenario", "Scenario", "scenario", 1, "Behaviour profile to simulate"),
        P("seed", "Integer", "seed", 1, "Seed of the random stream; the same seed gives the same behaviour", minimum=0),
        P("control_period", "Real", "control_period", 0.02,
          "Duration of one behaviour step; communication steps must be whole multiples of it", "s", 1e-6),
    ]
    r = "reaching."
    v += [
        P(r + "episode_steps", "Integer", "reaching.p.episode_steps", 4000,
          "Steps in an episode", minimum=1),
        P(r + "max_target_steps", "Integer", "reaching.p.max_target_steps", 200,
          "A target stays up at most this many steps unless touched", minimum=1),
        P(r + "isi_steps", "Integer", "reaching.p.isi_steps", 50,
          "Inter-stimulus interval between a target and the next, in steps", minimum=1),
        P(r + "p_right", "Real", "reaching.p.p_right", 0.5,
          "Probability that a target appears at x = +offset from step skew_from_step on (the study's frequency condition)",
          minimum=0, maximum=1),
        P(r + "skew_from_step", "Integer", "reaching.p.skew_from_step", -1,
          "Step of the episode from which x follows p_right; before it both axes are drawn 50-50 "
          "(-1: halfway, episode_steps / 2, the per-episode curriculum; 0: p_right throughout)", minimum=-1),
        P(r + "target_offset", "Real", "reaching.p.target_offset", 9.0,
          "Distance of the targets from the shoulder along x and along z", "su", 0),
        P(r + "target_height", "Real", "reaching.p.target_height", 9.0, "Height of the targets above the shoulder", "su"),
        P(r + "touch_reward", "Real", "reaching.p.touch_reward", 1.0, "Reward for touching a target at its onset"),
        P(r + "touch_decay", "Real", "reaching.p.touch_decay", 0.001, "Touch reward lost per step between onset and touch"),
        P(r + "motion_penalty", "Real", "reaching.p.motion_penalty", 0.0001,
          "Penalty per study unit the hand moves in a step"),
        I(r + "touch", "Boolean", "reaching.in.touch", False, "The robot's hand touches the current target"),
    ]
    for axis, i, meaning in (("x", 0, "x (right)"), ("y", 1, "y (up)"), ("z", 2, "z (forward)")):
        v.append(I(r + f"hand_{axis}", "Real", f"reaching.in.hand[{i}]", 0.0,
                   f"Hand position relative to the shoulder, {meaning}", "su"))
    for axis, i in (("x", 0), ("y", 1), ("z", 2)):
        v.append(O(r + f"target_{axis}", "Real", f"reaching.out.target[{i}]",
                   f"Current target relative to the shoulder, {axis}; 0 when no target is shown", "su"))
    v += [
        O(r + "target_present", "Boolean", "reaching.out.target_present", "A target is shown"),
        O(r + "steps_since_onset", "Integer", "reaching.out.steps_since_onset", "Steps since the current target appeared"),
        O(r + "isi", "Boolean", "reaching.out.isi", "Within the inter-stimulus interval"),
        O(r + "isi_end", "Boolean", "reaching.out.isi_end",
          "Last step of the inter-stimulus interval, one step before the next target appears"),
        O(r + "reward_touch", "Real", "reaching.out.reward_touch",
          "Touch reward of this step: touch_reward - touch_decay * steps since onset on a touch, else 0"),
        O(r + "penalty_motion", "Real", "reaching.out.penalty_motion",
          "Motion penalty of this step: motion_penalty * hand displacement in su"),
        O(r + "reward", "Real", "reaching.out.reward", "Reward of this step: reward_touch - penalty_motion"),
        O(r + "targets_presented", "Integer", "reaching.out.targets_presented", "Targets shown so far"),
        O(r + "targets_touched", "Integer", "reaching.out.targets_touched", "Targets touched so far"),
        O(r + "curriculum_phase", "Integer", "reaching.out.curriculum_phase",
          "Curriculum phase: 1 draws both axes 50-50 (before skew_from_step), 2 draws x with p_right"),
        O(r + "step_count", "Integer", "reaching.out.step_count", "Behaviour steps taken"),
    ]
    v += hallway_variables() + home_variables()
    return v


EVENTS = ["block", "guide", "greet"]  # the hallway study's three events, as counted in events_*_<event>
TASKS = ["navigation", "question", "delivery"]  # the task each home intent asks for, as in tasks_*_<task>

# The study's Table 3: frames with at least 1, 2, 3, 4, 5 people detected.
_AT_LEAST = (2736825, 381775, 161800, 40325, 2725)
COUNT_WEIGHTS = [(_AT_LEAST[i] - (_AT_LEAST[i + 1] if i + 1 < 5 else 0)) / _AT_LEAST[0] for i in range(5)]


def hallway_variables() -> list[Var]:
    h, f = "hallway.", "hallway.p."
    v = [
        P(h + "length", "Real", f + "length", 30.0, "Length of the corridor", "m", 4),
        P(h + "width", "Real", f + "width", 2.4, "Width of the corridor", "m", 1),
        P(h + "pedestrians", "Integer", f + "pedestrians", 0,
          "People in the corridor, the event actor included; 0 draws the count from count_weight_1..5",
          minimum=0, maximum=5),
    ]
    for i, weight in enumerate(COUNT_WEIGHTS):
        v.append(P(h + f"count_weight_{i + 1}", "Real", f + f"count_weight[{i}]", round(weight, 6),
                   f"Relative frequency of {i + 1} people (the hallway study's Table 3)", minimum=0))
    v += [
        P(h + "speed_mean", "Real", f + "speed_mean", 1.34, "Mean preferred walking speed (Weidmann)", "m/s", 0),
        P(h + "speed_sd", "Real", f + "speed_sd", 0.26, "Standard deviation of the preferred walking speed", "m/s", 0),
        P(h + "speed_min", "Real", f + "speed_min", 0.8, "Slowest preferred walking speed", "m/s", 0),
        P(h + "speed_max", "Real", f + "speed_max", 1.7, "Fastest preferred walking speed", "m/s", 0),
        P(h + "body_radius", "Real", f + "body_radius", 0.25, "Radius of a person's body", "m", 0),
        P(h + "personal_space", "Real", f + "personal_space", 1.2,
          "Reach of the social repulsion between people and from the robot (Hall's personal zone)", "m", 0),
        P(h + "event_start", "Real", f + "event_start", 4.0, "Robot position along the corridor of the first event", "m"),
        P(h + "event_spacing", "Real", f + "event_spacing", 8.0, "Distance the robot travels between events", "m", 0),
        P(h + "step_aside_probability", "Real", f + "step_aside_probability", 0.7,
          "Probability that a blocking person steps aside when the robot asks for assistance", minimum=0, maximum=1),
        P(h + "greeting_patience", "Real", f + "greeting_patience", 4.0,
          "Time a greeting person waits for the robot to answer", "s", 0),
        P(h + "block_patience", "Real", f + "block_patience", 30.0,
          "Time a blocking person stays unless asked to make way", "s", 0),
        P(h + "guide_speed", "Real", f + "guide_speed", 0.8, "Walking speed of a person guiding the robot", "m/s", 0),
        P(h + "guide_stop_duration", "Real", f + "guide_stop_duration", 2.0, "Length of the guide's sudden stop", "s", 0),
        P(h + "oops_window", "Real", f + "oops_window", 3.0,
          "Time after a sudden stop within which the robot's 'oops' mitigates it", "s", 0),
        I(h + "robot_x", "Real", "hallway.in.robot_x", 0.0, "Robot position along the corridor", "m"),
        I(h + "robot_y", "Real", "hallway.in.robot_y", 0.0, "Robot position across the corridor", "m"),
        I(h + "robot_heading", "Real", "hallway.in.robot_heading", 0.0, "Robot heading, 0 along +x", "rad"),
        I(h + "robot_speed", "Real", "hallway.in.robot_speed", 0.0, "Robot forward speed", "m/s"),
        I(h + "sound", "Sound", "hallway.in.sound", 0, "Sound the robot started playing this step"),
        I(h + "collision", "Boolean", "hallway.in.collision", False, "The robot touches a person"),
    ]
    for i in range(5):
        p, o = f"{h}person{i}.", f"hallway.out.people[{i}]."
        who = "the event actor" if i == 0 else f"passer-by {i}"
        v += [
            O(p + "x", "Real", o + "x", f"Position along the corridor of person {i} ({who})", "m"),
            O(p + "y", "Real", o + "y", f"Position across the corridor of person {i}", "m"),
            O(p + "heading", "Real", o + "heading", f"Heading of person {i}, 0 along +x", "rad"),
            O(p + "speed", "Real", o + "speed", f"Walking speed of person {i}", "m/s"),
            O(p + "present", "Boolean", o + "present", f"Person {i} is in the corridor"),
            O(p + "state", "PersonState", o + "state", f"What person {i} is doing"),
            O(p + "gesture", "Integer", o + "gesture", f"Gesture of person {i}: 1 while waving, else 0"),
            O(p + "engagement", "Real", o + "engagement", f"How keen person {i} is to interact, 0-1"),
        ]
    v += [
        O(h + "pedestrian_count", "Integer", "hallway.out.pedestrian_count", "People in this episode, the actor included"),
        O(h + "event", "HallwayEvent", "hallway.out.event", "The event being played (ground truth)"),
        O(h + "event_active", "Boolean", "hallway.out.event_active", "The event still waits for the robot's response"),
        O(h + "sudden_stop", "Boolean", "hallway.out.sudden_stop", "The guide stopped suddenly in this step"),
    ]
    for i, event in enumerate(EVENTS):
        v += [
            O(h + f"events_presented_{event}", "Integer", f"hallway.out.events_presented[{i}]",
              f"'{event}' events begun so far"),
            O(h + f"events_handled_{event}", "Integer", f"hallway.out.events_handled[{i}]",
              f"'{event}' events the robot handled as the study's researcher would"),
        ]
    v += [
        O(h + "collisions", "Integer", "hallway.out.collisions", "Times the robot ran into a person"),
        O(h + "step_count", "Integer", "hallway.out.step_count", "Behaviour steps taken"),
    ]
    return v


# Default chains per 0.1 s behaviour step. Intents last about 100 s; a request is kept up for a minute
# or two; a satisfied person goes idle, then asks again.
INTENT_TRANSITION = [[0.999, 0.0005, 0.0005], [0.0005, 0.999, 0.0005], [0.0005, 0.0005, 0.999]]
CATEGORY_TRANSITION = [
    [0.9988, 0.0006, 0.0003, 0.0002, 0.0001],  # request_help
    [0.0060, 0.9900, 0.0015, 0.0015, 0.0010],  # idle
    [0.0006, 0.0002, 0.9990, 0.0001, 0.0001],  # urgent
    [0.0030, 0.0030, 0.0005, 0.9920, 0.0015],  # chatting
    [0.0030, 0.0030, 0.0005, 0.0015, 0.9920],  # busy
]
CATEGORIES = [name for name, _, _ in ENUMERATIONS["Category"]]
INTENTS = [name for name, _, _ in ENUMERATIONS["Intent"]]
ROOMS = ["living_room", "kitchen", "bedroom", "bathroom", "study"]
OBJECTS = ["cup", "book", "remote", "medicine"]
OBJECT_ROOMS = [1, 4, 0, 3]
TOPICS = ["weather", "schedule", "medication", "news"]
AUS = ["au1", "au2", "au4", "au6", "au12", "au15", "au25"]
DROP = [0.25, 0.6, 0.85]


def home_variables() -> list[Var]:
    h, f = "home.", "home.p."
    v = []
    for i, row in enumerate(INTENT_TRANSITION):
        for j, value in enumerate(row):
            v.append(P(h + f"intent_transition_{i}_{j}", "Real", f + f"intent_transition[{i}][{j}]", value,
                       f"P(intent {INTENTS[j]} next step | intent {INTENTS[i]} now)", minimum=0, maximum=1))
    for i, row in enumerate(CATEGORY_TRANSITION):
        for j, value in enumerate(row):
            v.append(P(h + f"category_transition_{i}_{j}", "Real", f + f"category_transition[{i}][{j}]", value,
                       f"P(category {CATEGORIES[j]} next step | category {CATEGORIES[i]} now)", minimum=0, maximum=1))
    v.append(P(h + "sparsity", "Sparsity", f + "sparsity", 1, "How sparse the feedback is"))
    for i, (level, value) in enumerate(zip(("light", "moderate", "heavy"), DROP)):
        v.append(P(h + f"drop_{level}", "Real", f + f"drop_probability[{i}]", value,
                   f"P(the feedback of a step is lost) at {level} sparsity", minimum=0, maximum=1))
    v += [
        P(h + "user_room", "Integer", f + "user_room", 0, "Room the person stays in (0 living room ... 4 study)",
          minimum=0, maximum=4),
    ]
    for i, (obj, room) in enumerate(zip(OBJECTS, OBJECT_ROOMS)):
        v.append(P(h + f"object_room_{i}", "Integer", f + f"object_room[{i}]", room,
                   f"Room where the {obj} is kept", minimum=0, maximum=4))
    for modality, noise, dropout in (("speech", 1.0, 0.1), ("face", 1.0, 0.1), ("semantic", 0.3, 0.1)):
        v += [
            P(h + f"{modality}_noise", "Real", f + f"{modality}_noise", noise,
              f"Scale of the noise on the {modality} observations (1 is the default level)", minimum=0),
            P(h + f"{modality}_dropout", "Real", f + f"{modality}_dropout", dropout,
              f"P(the {modality} modality is lost in a step although available)", minimum=0, maximum=1),
        ]
    v += [
        P(h + "speak_interval", "Real", f + "speak_interval", 5.0, "Time before a pending request is said again", "s", 0),
        P(h + "urgent_speak_interval", "Real", f + "urgent_speak_interval", 3.0,
          "Time before an urgent request is said again", "s", 0),
        P(h + "idle_threshold", "Real", f + "idle_threshold", 3.0,
          "Robot inactivity on a pending request before the person counts as left idle", "s", 0),
        I(h + "robot_room", "Integer", "home.in.robot_room", 0, "Room the robot is in (0-4)"),
        I(h + "robot_near_user", "Boolean", "home.in.robot_near_user", False, "The robot is within speaking distance"),
        I(h + "robot_holding", "Integer", "home.in.robot_holding", -1, "Object the robot holds, -1 for none"),
        I(h + "placed_object", "Integer", "home.in.placed_object", -1, "Object the robot put down this step, -1 for none"),
        I(h + "collision", "Boolean", "home.in.collision", False, "The robot bumped into something this step"),
        I(h + "action_kind", "ActionKind", "home.in.action_kind", 0, "The robot's current action"),
        I(h + "action_arg", "Integer", "home.in.action_arg", -1, "Room, topic or object of the current action"),
        I(h + "action_done", "Boolean", "home.in.action_done", False, "The current action finished this step"),
        O(h + "speech_missing", "Boolean", "home.out.speech_missing", "No speech observed this step"),
        O(h + "pitch", "Real", "home.out.pitch", "Fundamental frequency of the speech", "Hz"),
        O(h + "energy", "Real", "home.out.energy", "Speech energy", "dB"),
        O(h + "speaking_rate", "Real", "home.out.speaking_rate", "Speaking rate", "1/s"),
        O(h + "speech_emotion", "Real", "home.out.speech_emotion", "Speech-emotion classifier's confidence in a positive emotion"),
        O(h + "face_missing", "Boolean", "home.out.face_missing", "No face observed this step"),
    ]
    for i, au in enumerate(AUS):
        v.append(O(h + au, "Real", f"home.out.au[{i}]", f"Facial action unit {au[2:]} intensity, 0-5"))
    v.append(O(h + "semantic_missing", "Boolean", "home.out.semantic_missing", "No semantic input this step"))
    for i in range(9):
        v.append(O(h + f"embedding_{i}", "Real", f"home.out.embedding[{i}]",
                   f"Semantic-input embedding, component {i}: intent axes 0-2, target slots 3-7, social axis 8"))
    v += [
        O(h + "semantic_sentiment", "Real", "home.out.semantic_sentiment", "P(the utterance is positive)"),
        O(h + "feedback_present", "Boolean", "home.out.feedback_present", "This step's feedback reached the robot"),
        O(h + "feedback_success", "Boolean", "home.out.feedback_success", "Feedback: a task succeeded"),
        O(h + "feedback_load_change", "Real", "home.out.feedback_load_change", "Feedback: change of the person's load"),
        O(h + "feedback_idle", "Boolean", "home.out.feedback_idle", "Feedback: the person waits on an idle robot"),
        O(h + "intent", "Intent", "home.out.intent", "The person's intent (ground truth, never observed)"),
        O(h + "category", "Category", "home.out.category", "The person's behaviour category (ground truth)"),
        O(h + "request_active", "Boolean", "home.out.request_active", "A request is pending (ground truth)"),
        O(h + "request_target", "Integer", "home.out.request_target", "Room, topic or object of the request (ground truth)"),
        O(h + "valence", "Real", "home.out.valence", "The person's emotional valence, -1..1 (ground truth)"),
        O(h + "load", "Real", "home.out.load", "The person's load (ground truth)"),
    ]
    for i, task in enumerate(TASKS):
        v += [
            O(h + f"tasks_requested_{task}", "Integer", f"home.out.tasks_requested[{i}]", f"{task} requests so far"),
            O(h + f"tasks_completed_{task}", "Integer", f"home.out.tasks_completed[{i}]", f"{task} requests completed"),
        ]
    v += [
        O(h + "intent_changes", "Integer", "home.out.intent_changes", "Times the intent changed"),
        O(h + "step_count", "Integer", "home.out.step_count", "Behaviour steps taken"),
    ]
    return v


# ---------------------------------------------------------------------- writers


def _start(var: Var) -> str:
    if var.type == "Boolean":
        return "true" if var.start else "false"
    if var.type == "Real":
        return repr(float(var.start))
    return str(int(var.start))


_UNITS = [
    "  <UnitDefinitions>",
        '    <Unit name="s"><BaseUnit s="1"/></Unit>',
        '    <Unit name="m"><BaseUnit m="1"/></Unit>',
        '    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>',
        '    <Unit name="rad"><BaseUnit rad="1"/></Unit>',
        '    <Unit name="Hz"><BaseUnit s="-1"/></Unit>',
        '    <Unit name="1/s"><BaseUnit s="-1"/></Unit>',
        '    <Unit name="dB"/>',
    "    <!-- Dimensionless: probabilities, weights, rewards, intensities, embeddings. -->",
        '    <Unit name="1"/>',
    "    <!-- One study unit of the Reacher study is 0.04 m: the targets at 9 su stand 0.36 m off the shoulder. -->",
        '    <Unit name="su"><BaseUnit m="1" factor="0.04"/></Unit>',
    "  </UnitDefinitions>",
    "",
]


# What both FMI versions' descriptions hold between the type definitions and the variables.
_BEFORE_VARIABLES = [
    "  </TypeDefinitions>",
    "",
    "  <LogCategories>",
    '    <Category name="logStatusError" description="Calls made in the wrong state, bad arguments and model errors"/>',
    "  </LogCategories>",
    "",
    '  <DefaultExperiment startTime="0" stopTime="80" stepSize="0.02"/>',
    "",
    "  <ModelVariables>",
]


def _attributes(var: Var) -> str:
    """unit, min, max and start, as both FMI versions write them."""
    attributes = ""
    unit = var.unit or ("1" if var.type == "Real" else None)  # a Real without a unit is a dimensionless one
    if unit:
        attributes += f' unit="{escape(unit)}"'
    if var.minimum is not None:
        attributes += f' min="{var.minimum:g}"'
    if var.maximum is not None:
        attributes += f' max="{var.maximum:g}"'
    if var.start is not None:
        attributes += f' start="{_start(var)}"'
    return attributes


def model_description(vs: list[Var]) -> str:
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<!-- Generated by variables.py; edit that file, not this one. -->",
        "<fmiModelDescription",
        '  fmiVersion="2.0"',
        '  modelName="UserBehaviour"',
        f'  guid="{GUID}"',
        '  description="Simulated people for the twin\'s scenarios; the \'scenario\' parameter selects the behaviour profile"',
        '  generationTool="twin"',
        '  variableNamingConvention="structured"',
        '  numberOfEventIndicators="0">',
        "",
        "  <CoSimulation",
        '    modelIdentifier="UserBehaviour"',
        '    canHandleVariableCommunicationStepSize="true"',
        '    canGetAndSetFMUstate="true"',
        '    canSerializeFMUstate="true"',
        '    canNotUseMemoryManagementFunctions="false"',
        '    canInterpolateInputs="false"',
        '    maxOutputDerivativeOrder="0">',
        "    <SourceFiles>",
        *[f'      <File name="{s}"/>' for s in SOURCES],
        "    </SourceFiles>",
        "  </CoSimulation>",
        "",
        *_UNITS,
        "  <TypeDefinitions>",
    ]
    for name, items in ENUMERATIONS.items():
        lines.append(f'    <SimpleType name="{name}">')
        lines.append("      <Enumeration>")
        for item, value, description in items:
            lines.append(f'        <Item name="{escape(item)}" value="{value}" description="{escape(description)}"/>')
        lines += ["      </Enumeration>", "    </SimpleType>"]
    lines += _BEFORE_VARIABLES
    for vr, var in enumerate(vs):
        attributes = ""
        if var.type in ENUMERATIONS:
            element, attributes = "Enumeration", f' declaredType="{var.type}"'
        else:
            element = var.type
        attributes += _attributes(var)
        lines.append(f'    <!-- {vr + 1} --><ScalarVariable name="{escape(var.name)}" valueReference="{vr}" '
                     f'causality="{var.causality}" variability="{var.variability}" '
                     f'description="{escape(var.description, {chr(34): "&quot;"})}">')
        lines.append(f"      <{element}{attributes}/></ScalarVariable>")
    outputs = [i + 1 for i, var in enumerate(vs) if var.causality == "output"]
    unknowns = "\n".join(f'      <Unknown index="{i}"/>' for i in outputs)
    lines += ["  </ModelVariables>", "", "  <ModelStructure>", "    <Outputs>", unknowns, "    </Outputs>",
              "    <InitialUnknowns>", unknowns, "    </InitialUnknowns>", "  </ModelStructure>",
              "</fmiModelDescription>", ""]
    return "\n".join(lines)


def model_description3(vs: list[Var]) -> str:
    """The FMI 3.0 model description of the same variables, value references and start values."""
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<!-- Generated by variables.py; edit that file, not this one. -->",
        "<fmiModelDescription",
        '  fmiVersion="3.0"',
        '  modelName="UserBehaviour"',
        f'  instantiationToken="{GUID}"',
        '  description="Simulated people for the twin\'s scenarios (FMI 3.0 build); the \'scenario\' parameter '
        'selects the behaviour profile"',
        '  generationTool="twin"',
        '  variableNamingConvention="structured">',
        "",
        "  <CoSimulation",
        '    modelIdentifier="UserBehaviour"',
        '    canHandleVariableCommunicationStepSize="true"',
        '    canGetAndSetFMUState="true"',
        '    canSerializeFMUState="true"/>',
        "",
        *_UNITS,
        "  <TypeDefinitions>",
    ]
    for name, items in ENUMERATIONS.items():
        lines.append(f'    <EnumerationType name="{name}">')
        for item, value, description in items:
            lines.append(f'      <Item name="{escape(item)}" value="{value}" description="{escape(description)}"/>')
        lines.append("    </EnumerationType>")
    lines += _BEFORE_VARIABLES
    for vr, var in enumerate(vs):
        if var.type in ENUMERATIONS:
            element, declared = "Enumeration", f' declaredType="{var.type}"'
        else:
            element, declared = FMI3_TYPES[var.type], ""
        lines.append(f'    <{element} name="{escape(var.name)}" valueReference="{vr}"{declared} '
                     f'causality="{var.causality}" variability="{var.variability}" '
                     f'description="{escape(var.description, {chr(34): "&quot;"})}"{_attributes(var)}/>')
    lines.append(f'    <Float64 name="time" valueReference="{len(vs)}" causality="independent" '
                 'variability="continuous" unit="s" description="Simulation time"/>')
    outputs = [vr for vr, var in enumerate(vs) if var.causality == "output"]
    lines += ["  </ModelVariables>", "", "  <ModelStructure>",
              *[f'    <Output valueReference="{vr}"/>' for vr in outputs],
              *[f'    <InitialUnknown valueReference="{vr}"/>' for vr in outputs],
              "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def variables_c(vs: list[Var]) -> str:
    causality = {"parameter": "CAUSALITY_PARAMETER", "input": "CAUSALITY_INPUT", "output": "CAUSALITY_OUTPUT"}
    macro = {"Real": "VAR_REAL", "Integer": "VAR_INTEGER", "Boolean": "VAR_BOOLEAN"}
    table = "\n".join(f'    {"VAR_ENUMERATION" if v.type in ENUMERATIONS else macro[v.kind]}({vr}, "{v.name}", '
                      f'{causality[v.causality]}, {v.field}),' for vr, v in enumerate(vs))
    starts = "\n".join(f"    m->{v.field} = {_c_value(v)};" for v in vs if v.start is not None)
    return f"""/* Generated by variables.py; edit that file, not this one. */
#include "model.h"
#include "variables.h"

/* Value references are indices into this table, as in modelDescription.xml. */
const Variable MODEL_VARIABLES[] = {{
{table}
}};

const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void set_start_values(ModelData *m) {{
{starts}
}}
"""


def _c_value(var: Var) -> str:
    if var.type == "Boolean":
        return "1" if var.start else "0"
    if var.type == "Real":
        return repr(float(var.start))
    return str(int(var.start))


def build_description(fmi3: bool = False) -> str:
    files = "\n".join(f'      <SourceFile name="{s}"/>' for s in (SOURCES3 if fmi3 else SOURCES))
    if fmi3:  # model.h then maps the model's FMI 2.0 names onto FMI 3.0's glue
        files += '\n      <PreprocessorDefinition name="TWIN_FMI3" value="1"/>'
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by variables.py; edit that file, not this one. -->
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="UserBehaviour" description="FMI {'3.0' if fmi3 else '2.0'} co-simulation binary">
    <SourceFileSet language="C99">
{files}
    </SourceFileSet>
    <Library name="m"/>
  </BuildConfiguration>
</fmiBuildDescription>
"""


# Python's copy of the names above: the one module the twin and its learners read them from.
PYTHON_MODULE = "../../twin/scenarios/user_behaviour.py"
_TUPLES = {"Scenario": None, "Sound": "SOUNDS", "PersonState": "PERSON_STATES", "HallwayEvent": "HALLWAY_EVENTS",
           "Sparsity": "SPARSITY", "Intent": "INTENTS", "Category": "CATEGORIES", "ActionKind": "ACTION_KINDS"}


def _tuple(values) -> str:
    return "(" + ", ".join(json.dumps(v) for v in values) + ")"


def python_module() -> str:
    """The enumerations (an IntEnum and a tuple of the FMU's item names, by value, for each) and the
    name lists the variable names are made of, as Python."""
    lines = ['"""The UserBehaviour FMU\'s enumerations and name lists, for Python.', "",
             "Generated by fmus/UserBehaviour/variables.py from the definitions that also generate the FMU's",
             "modelDescription.xml and variables.c; edit that file, not this one.", '"""', "",
             "from enum import IntEnum"]
    for enum, items in ENUMERATIONS.items():
        lines += ["", "", f"class {enum}(IntEnum):", f'    """{enum} (FMU enumeration)."""', ""]
        lines += [f"    {name.upper().replace('-', '_')} = {value}  # {description}" for name, value, description in items]
        if _TUPLES[enum]:
            assert [value for _, value, _ in items] == list(range(len(items))), f"{enum} values are not 0..n-1"
            lines += ["", "", f"{_TUPLES[enum]} = {_tuple(name for name, _, _ in items)}"]
    lines += ["", ""]
    for name, values in (("EVENTS", EVENTS), ("TASKS", TASKS), ("ROOMS", ROOMS), ("OBJECTS", OBJECTS),
                         ("OBJECT_ROOMS", OBJECT_ROOMS), ("TOPICS", TOPICS), ("AUS", AUS)):
        lines.append(f"{name} = {_tuple(values)}")
    return "\n".join(lines) + "\n"


def generated() -> dict[str, str]:
    """File name (relative to this folder) -> the text this file generates."""
    vs = variables()
    return {"modelDescription.xml": model_description(vs), "variables.c": variables_c(vs),
            "buildDescription.xml": build_description(), PYTHON_MODULE: python_module(),
            "fmi3/modelDescription.xml": model_description3(vs), "fmi3/buildDescription.xml": build_description(True)}


if __name__ == "__main__":
    for name, text in generated().items():
        path = (HERE / name).resolve()
        path.parent.mkdir(exist_ok=True)
        path.write_text(text)
        print(f"wrote {path}")
