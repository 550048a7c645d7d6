"""A learned home person: a small network (encoding.py; weights.npz, fitted by fit.py on recorded home
episodes of twin's own person) that, step by step, draws what the person says, shows and feels from what it
did one step before and what the robot did, exported as an FMI 2.0 co-simulation FMU with pythonfmu.

Its variables are the home contract's, read from home-contract.json (`twin fmu contract home --json`): every
parameter the twin sets is accepted, but only `seed` (its random draws) and `control_period` (its step) are
used; the network learned the person under the configuration the recordings were made with (twin's
defaults: moderate feedback), and other settings (e.g. `--sparsity heavy`) do not change it.

Build (pythonfmu 0.7 and numpy, nothing of twin):

    pythonfmu build -f learned_person.py -d build/ encoding.py weights.npz home-contract.json
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from encoding import (
    CATEGORIES,
    COUNTERS,
    FLAGS,
    GATE,
    GATE_OPEN,
    INPUTS,
    INTENTS,
    REALS,
    P,
    features,
    forward,
    split_heads,
)
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Initial

KINDS = {"Real": Real, "Integer": Integer, "Enumeration": Integer, "Boolean": Boolean}


def _sigmoid(z):
    return 1.0 / (1.0 + np.exp(-z))


def _softmax(z):
    e = np.exp(z - z.max())
    return e / e.sum()


class LearnedHomePerson(Fmi2Slave):
    """The home person as a network fitted on twin's recorded home episodes."""

    author = "twin"
    description = "A small network fitted on recorded home episodes, playing twin's home person"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        resources = Path(self.resources)
        contract = json.loads((resources / "home-contract.json").read_text())
        with np.load(resources / "weights.npz") as saved:
            self.weights = {k: saved[k] for k in saved.files}
        self.values: dict[str, object] = {}
        self._units: dict[str, str] = {}
        for v in contract["parameters"] + contract["inputs"] + contract["outputs"]:
            if v["causality"] == "output" and v.get("optional"):
                continue  # what the twin can do without (the request's target), this person does not model
            self.values[v["name"]] = self._cast(v["type"], v.get("start", 0))
            self._declare(v)
        self.rng: np.random.Generator | None = None
        self.increments = {c: 0 for c in COUNTERS}

    @staticmethod
    def _cast(kind: str, value):
        return {"Real": float, "Boolean": bool}.get(kind, int)(value if value is not None else 0)

    def _declare(self, v: dict) -> None:
        name, causality = v["name"], Fmi2Causality[v["causality"]]
        if causality is Fmi2Causality.parameter:
            variability, initial = Fmi2Variability.fixed, None
        else:
            continuous = v["type"] == "Real" and causality is Fmi2Causality.input
            variability = Fmi2Variability.continuous if continuous else Fmi2Variability.discrete
            initial = Fmi2Initial.calculated if causality is Fmi2Causality.output else None
        kind = KINDS[v["type"]]
        self.register_variable(kind(name, causality=causality, variability=variability, initial=initial,
                                    description=v.get("description") or None,
                                    getter=lambda n=name: self.values[n],
                                    setter=lambda value, n=name, t=v["type"]: self.values.__setitem__(
                                        n, self._cast(t, value))))
        if v["type"] == "Real":
            self._units[name] = v.get("unit") or "1"

    # ------------------------------------------------------------ FMI

    def exit_initialization_mode(self) -> None:
        if not self.values["control_period"] > 0.0:
            raise ValueError(f"control_period must be positive, got {self.values['control_period']:g}")
        if self.values["seed"] < 0:
            raise ValueError(f"seed must not be negative, got {self.values['seed']}")
        self.rng = np.random.default_rng(int(self.values["seed"]))
        # the person starts as one of the training episodes started
        initial = self.weights["initial"][self.rng.integers(len(self.weights["initial"]))]
        reals, rest = initial[:len(REALS)], initial[len(REALS):]
        for name, value in zip(REALS, reals):
            self.values[P + name] = float(value)
        for name, value in zip(FLAGS, rest[:len(FLAGS)]):
            self.values[P + name] = bool(value)
        self.values[P + "intent"] = int(rest[len(FLAGS)])
        self.values[P + "category"] = int(rest[len(FLAGS) + 1])
        for name, value in zip(COUNTERS, rest[len(FLAGS) + 2:]):
            self.values[P + name] = int(value)
        self.increments = {c: 0 for c in COUNTERS}

    def do_step(self, current_time: float, step_size: float) -> bool:
        period = self.values["control_period"]
        ratio = step_size / period
        steps = int(math.floor(ratio + 0.5))
        if steps < 1 or abs(ratio - steps) > 1e-9 * ratio:
            raise ValueError(f"communication step {step_size:g} s is not a whole number of control periods "
                             f"({period:g} s)")
        for _ in range(steps):
            self._step()
        return True

    def _step(self) -> None:
        w, rng, values = self.weights, self.rng, self.values
        inputs = {P + name: values[P + name] for name in INPUTS}
        x = features(values, self.increments, inputs, w["mean"], w["std"])
        reals, flags, intent, category, went_up = split_heads(forward(w, x))
        drawn = rng.random(len(FLAGS)) < _sigmoid(flags)
        for name, flag in zip(FLAGS, drawn):
            values[P + name] = bool(flag)
        values[P + "intent"] = int(rng.choice(INTENTS, p=_softmax(intent)))
        values[P + "category"] = int(rng.choice(CATEGORIES, p=_softmax(category)))
        up = rng.random(len(COUNTERS)) < _sigmoid(went_up)
        self.increments = {}
        for name, step_up in zip(COUNTERS, up):
            values[P + name] += int(step_up)
            self.increments[name] = int(step_up)
        for task in ("navigation", "question", "delivery"):  # a task is completed only once it was requested
            done, asked = P + f"tasks_completed_{task}", P + f"tasks_requested_{task}"
            values[done] = min(values[done], values[asked])
        signal = (reals + w["resid_sd"] * rng.standard_normal(len(REALS))) * w["std"] + w["mean"]
        for j, name in enumerate(REALS):
            gate = GATE[name]
            present = values[P + gate] == GATE_OPEN.get(gate, False)
            values[P + name] = float(signal[j]) if present else float(w["missing_value"][j])

    # ------------------------------------------------------------ the model description

    def to_xml(self, model_options=None) -> Element:
        """pythonfmu's model description with what pythonfmu 0.7 leaves out: units, UnitDefinitions and
        ModelStructure/InitialUnknowns (see examples/user_models/reaching_python/README.md)."""
        root = super().to_xml(model_options or {})
        for node in root.iter("ScalarVariable"):
            real = node.find("Real")
            if real is not None:
                real.set("unit", self._units.get(node.get("name"), "1"))
        definitions = Element("UnitDefinitions")
        for name in sorted({*self._units.values(), "1"}):
            SubElement(definitions, "Unit", name=name)
        root.insert([child.tag for child in root].index("CoSimulation") + 1, definitions)
        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs")
        if outputs is not None:
            initial = SubElement(structure, "InitialUnknowns")
            for unknown in outputs:
                SubElement(initial, "Unknown", index=unknown.get("index"))
        return root
