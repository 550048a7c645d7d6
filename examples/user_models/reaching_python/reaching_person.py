"""The reaching person of the Reacher study, written in Python and exported as an FMI 2.0 co-simulation FMU
with pythonfmu: the serial-reaction-time task's target stimuli and scoring, as twin's own C model
(fmus/UserBehaviour/reaching.c, its random numbers from fmus/common/rng.c) has them, line for line.

What the person does (van Sinttruije 2023, Method/Setup): an episode opens with an inter-stimulus interval
(ISI) of isi_steps; then a target appears at one of four places, x = +-9, y = 9, z = +-9 su from the shoulder,
each axis's sign drawn from one uniform number against a threshold; it stays until the robot's hand touches it
(reward touch_reward - touch_decay * steps since onset) or for max_target_steps, then the next ISI starts. The
curriculum: before step skew_from_step (-1: halfway through the episode) both thresholds are 0.5; from it on,
x = +9 with probability p_right. Every step the hand's motion costs motion_penalty per su.

The random numbers are xoshiro256** seeded through splitmix64 from (seed << 8) ^ scenario, as the C model's,
so the same seed draws the same targets: this FMU and UserBehaviour.fmu play the same episode.

Build (pythonfmu 0.7, nothing of twin needed):

    pythonfmu build -f reaching_person.py -d build/       # -> build/ReachingPerson.fmu

Standard library only, besides pythonfmu: the FMU runs in whatever Python loads it.
"""

from __future__ import annotations

import math
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Initial

MASK = (1 << 64) - 1
SCENARIO_REACHING = 1  # twin's `scenario` parameter: this model has only the reaching profile


# ---------------------------------------------------------------- random numbers (fmus/common/rng.c)


class Rng:
    """xoshiro256** (Blackman & Vigna 2018) seeded through splitmix64, with 64-bit wrap-around arithmetic."""

    def __init__(self, seed: int) -> None:
        x = seed & MASK
        self.s = []
        for _ in range(4):
            x = (x + 0x9E3779B97F4A7C15) & MASK
            z = x
            z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
            z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
            self.s.append(z ^ (z >> 31))

    @staticmethod
    def _rotl(x: int, k: int) -> int:
        return ((x << k) | (x >> (64 - k))) & MASK

    def next(self) -> int:
        s = self.s
        result = (self._rotl((s[1] * 5) & MASK, 7) * 9) & MASK
        t = (s[1] << 17) & MASK
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = self._rotl(s[3], 45)
        return result

    def uniform(self) -> float:
        """Uniform on [0, 1) with 53 random bits."""
        return (self.next() >> 11) * 2.0**-53


# ---------------------------------------------------------------- the person (fmus/UserBehaviour/reaching.c)


class Reaching:
    """The reaching profile's parameters, inputs, outputs and state, by the names of its FMU variables
    (reaching.<name>)."""

    def __init__(self) -> None:
        # parameters, with the C model's start values
        self.episode_steps = 4000
        self.max_target_steps = 200
        self.isi_steps = 50
        self.p_right = 0.5
        self.skew_from_step = -1
        self.target_offset = 9.0
        self.target_height = 9.0
        self.touch_reward = 1.0
        self.touch_decay = 0.001
        self.motion_penalty = 0.0001
        # inputs
        self.touch = False
        self.hand_x = self.hand_y = self.hand_z = 0.0
        # outputs
        self.target_x = self.target_y = self.target_z = 0.0
        self.target_present = False
        self.steps_since_onset = 0
        self.isi = False
        self.isi_end = False
        self.reward_touch = self.penalty_motion = self.reward = 0.0
        self.targets_presented = self.targets_touched = 0
        self.curriculum_phase = 1
        self.step_count = 0
        # state
        self.isi_left = 0
        self.skew_from = 0
        self.previous_hand = (0.0, 0.0, 0.0)

    def initialize(self) -> None:
        """reaching_initialize: ValueError (one line) for a parameter out of range."""
        checks = [
            (self.episode_steps > 0, f"episode_steps must be positive, got {self.episode_steps}"),
            (self.max_target_steps > 0, f"max_target_steps must be positive, got {self.max_target_steps}"),
            (self.isi_steps > 0, f"isi_steps must be positive, got {self.isi_steps}"),
            (0.0 <= self.p_right <= 1.0, f"p_right must be within [0, 1], got {self.p_right:g}"),
            (self.skew_from_step >= -1, f"skew_from_step must be at least -1, got {self.skew_from_step}"),
            (self.target_offset > 0.0, f"target_offset must be positive, got {self.target_offset:g}"),
        ]
        for ok, reason in checks:
            if not ok:
                raise ValueError(reason)
        self.skew_from = self.episode_steps // 2 if self.skew_from_step < 0 else self.skew_from_step
        self.target_x = self.target_y = self.target_z = 0.0
        self.target_present = False
        self.steps_since_onset = 0
        self.reward_touch = self.penalty_motion = self.reward = 0.0
        self.targets_presented = self.targets_touched = self.step_count = 0
        # An episode opens with an inter-stimulus interval, so the first centering position is measured like
        # every later one.
        self.isi_left = self.isi_steps
        self.isi = True
        self.isi_end = self.isi_left == 1
        self.curriculum_phase = 1 if self.skew_from > 0 else 2
        self.previous_hand = (self.hand_x, self.hand_y, self.hand_z)

    def _present_target(self, rng: Rng) -> None:
        # One uniform number per axis against the axis's threshold: below it +offset, otherwise -offset.
        p_x = 0.5 if self.curriculum_phase == 1 else self.p_right
        self.target_x = self.target_offset if rng.uniform() < p_x else -self.target_offset
        self.target_y = self.target_height
        self.target_z = self.target_offset if rng.uniform() < 0.5 else -self.target_offset
        self.target_present = True
        self.steps_since_onset = 0
        self.targets_presented += 1

    def _remove_target(self) -> None:
        self.target_x = self.target_y = self.target_z = 0.0
        self.target_present = False
        self.steps_since_onset = 0
        self.isi_left = self.isi_steps

    def step(self, rng: Rng, fresh_inputs: bool) -> None:
        """reaching_step: one behaviour step. fresh_inputs is False for the later steps of a communication
        step, where the master has not supplied new inputs."""
        self.reward_touch = 0.0
        self.penalty_motion = 0.0
        if fresh_inputs:
            dx = self.hand_x - self.previous_hand[0]
            dy = self.hand_y - self.previous_hand[1]
            dz = self.hand_z - self.previous_hand[2]
            self.penalty_motion = self.motion_penalty * math.sqrt(dx * dx + dy * dy + dz * dz)
            self.previous_hand = (self.hand_x, self.hand_y, self.hand_z)
        self.curriculum_phase = 1 if self.step_count < self.skew_from else 2
        if self.target_present:
            self.steps_since_onset += 1
            if self.touch and fresh_inputs:
                self.reward_touch = self.touch_reward - self.touch_decay * self.steps_since_onset
                self.targets_touched += 1
                self._remove_target()
            elif self.steps_since_onset >= self.max_target_steps:
                self._remove_target()
        else:
            self.isi_left -= 1
            if self.isi_left <= 0:
                self._present_target(rng)
        self.isi = not self.target_present
        self.isi_end = self.isi and self.isi_left == 1
        self.reward = self.reward_touch - self.penalty_motion
        self.step_count += 1


# ---------------------------------------------------------------- the FMU

UNITS = {"s": "second", "su": "the Reacher study's length unit, 0.04 m"}


class ReachingPerson(Fmi2Slave):
    """The reaching person of twin's reaching scenario (serial reaction time task), in Python."""

    author = "twin"
    description = "The Reacher study's serial-reaction-time target stimuli and scoring (twin's reaching contract)"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.scenario = SCENARIO_REACHING
        self.seed = 0
        self.control_period = 0.02
        self.reaching = Reaching()
        self.rng: Rng | None = None
        self._units: dict[str, str] = {}

        def parameter(kind, name, description, unit=None, **extra):
            self._register(kind(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                                description=description, **extra), unit)

        def put(kind, name, description, causality, unit=None):
            # Integer and Boolean variables are discrete (pythonfmu's default, continuous, is for Reals only);
            # a Real input is continuous, a Real output changes only at communication points, so discrete.
            continuous = kind is Real and causality is Fmi2Causality.input
            variability = Fmi2Variability.continuous if continuous else Fmi2Variability.discrete
            # An output's value after initialisation is computed from the parameters (initial="calculated").
            initial = Fmi2Initial.calculated if causality is Fmi2Causality.output else None
            self._register(kind(name, causality=causality, variability=variability, initial=initial,
                                description=description), unit)

        parameter(Integer, "scenario", "Behaviour profile: 1 reaching, the only one this model has")
        parameter(Integer, "seed", "Seed of the random stream; the same seed gives the same behaviour")
        parameter(Real, "control_period", "Duration of one behaviour step; communication steps must be whole "
                  "multiples of it", "s")
        r = "reaching."
        parameter(Integer, r + "episode_steps", "Steps in an episode")
        parameter(Integer, r + "max_target_steps", "A target stays up at most this many steps unless touched")
        parameter(Integer, r + "isi_steps", "Inter-stimulus interval between a target and the next, in steps")
        parameter(Real, r + "p_right", "Probability that a target appears at x = +offset from step "
                  "skew_from_step on (the study's frequency condition)")
        parameter(Integer, r + "skew_from_step", "Step of the episode from which x follows p_right; before it "
                  "both axes are drawn 50-50 (-1: halfway, episode_steps / 2; 0: p_right throughout)")
        parameter(Real, r + "target_offset", "Distance of the targets from the shoulder along x and along z", "su")
        parameter(Real, r + "target_height", "Height of the targets above the shoulder", "su")
        parameter(Real, r + "touch_reward", "Reward for touching a target at its onset")
        parameter(Real, r + "touch_decay", "Touch reward lost per step between onset and touch")
        parameter(Real, r + "motion_penalty", "Penalty per study unit the hand moves in a step")
        put(Boolean, r + "touch", "The robot's hand touches the current target", Fmi2Causality.input)
        for axis, meaning in (("x", "x (right)"), ("y", "y (up)"), ("z", "z (forward)")):
            put(Real, r + f"hand_{axis}", f"Hand position relative to the shoulder, {meaning}", Fmi2Causality.input,
                "su")
        out = Fmi2Causality.output
        for axis in "xyz":
            put(Real, r + f"target_{axis}", f"Current target relative to the shoulder, {axis}; 0 when no target "
                "is shown", out, "su")
        put(Boolean, r + "target_present", "A target is shown", out)
        put(Integer, r + "steps_since_onset", "Steps since the current target appeared", out)
        put(Boolean, r + "isi", "Within the inter-stimulus interval", out)
        put(Boolean, r + "isi_end", "Last step of the inter-stimulus interval, one step before the next target "
            "appears", out)
        put(Real, r + "reward_touch", "Touch reward of this step", out)
        put(Real, r + "penalty_motion", "Motion penalty of this step", out)
        put(Real, r + "reward", "Reward of this step: reward_touch - penalty_motion", out)
        put(Integer, r + "targets_presented", "Targets shown so far", out)
        put(Integer, r + "targets_touched", "Targets touched so far", out)
        put(Integer, r + "curriculum_phase", "Curriculum phase: 1 draws both axes 50-50 (before skew_from_step), "
            "2 draws x with p_right", out)
        put(Integer, r + "step_count", "Behaviour steps taken", out)

    def _register(self, variable, unit) -> None:
        self.register_variable(variable)
        if unit is not None:
            self._units[variable.name] = unit

    # ------------------------------------------------------------ FMI

    def exit_initialization_mode(self) -> None:
        if self.scenario != SCENARIO_REACHING:
            raise ValueError(f"scenario {self.scenario} is not a profile of this model (1 reaching)")
        if not self.control_period > 0.0:
            raise ValueError(f"control_period must be positive, got {self.control_period:g}")
        if self.seed < 0:
            raise ValueError(f"seed must not be negative, got {self.seed}")
        # The scenario is mixed in as in the C model, so the same seed draws the same stream.
        self.rng = Rng(((self.seed & 0xFFFFFFFF) << 8) ^ self.scenario)
        self.reaching.initialize()

    def do_step(self, current_time: float, step_size: float) -> bool:
        ratio = step_size / self.control_period
        steps = int(math.floor(ratio + 0.5))
        if steps < 1 or abs(ratio - steps) > 1e-9 * ratio:
            raise ValueError(f"communication step {step_size:g} s is not a whole number of control periods "
                             f"({self.control_period:g} s)")
        # Inputs are held over the communication step: only the first behaviour step sees them as new.
        for i in range(steps):
            self.reaching.step(self.rng, i == 0)
        return True

    # ------------------------------------------------------------ the model description

    def to_xml(self, model_options=None) -> Element:
        """pythonfmu's model description with what pythonfmu 0.7 leaves out: each Real's unit, the
        UnitDefinitions that declare them (FMI 2.0 puts it first), and ModelStructure/InitialUnknowns."""
        root = super().to_xml(model_options or {})
        for node in root.iter("ScalarVariable"):
            unit = self._units.get(node.get("name"))
            real = node.find("Real")
            if real is not None:
                real.set("unit", unit or "1")
        definitions = Element("UnitDefinitions")
        for name in sorted({*self._units.values(), "1"}):
            SubElement(definitions, "Unit", name=name)
        position = [child.tag for child in root].index("CoSimulation") + 1
        root.insert(position, definitions)
        # Every output is computed in initialisation mode (initial="calculated"), so FMI 2.0 lists it among the
        # InitialUnknowns too, which pythonfmu 0.7 does not write (FMPy's validation counts that a problem).
        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs")
        if outputs is not None:
            initial = SubElement(structure, "InitialUnknowns")
            for unknown in outputs:
                SubElement(initial, "Unknown", index=unknown.get("index"))
        return root
