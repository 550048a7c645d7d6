"""Any FMI 2.0 or FMI 3.0 co-simulation FMU as a co-simulation participant.

Inputs and outputs are the FMU's own variable names (an FMI 3.0 array's
elements as `x[1]`, ...; see twin.fmu.binding). The loop is FMPy's
FMU2Slave/FMU3Slave as its maintainer recommends: instantiate, (setupExperiment,)
enter/exit initialisation, then set inputs, doStep, get outputs. An FMU
error status becomes a ParticipantError carrying the FMU's own log message.
"""

from __future__ import annotations

import functools
import itertools
import shutil
import tempfile
import zipfile
from ctypes import byref
from pathlib import Path
from typing import Any

import fmpy
from fmpy.fmi1 import FMICallException, printLogMessage
from fmpy.fmi2 import (
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)

from twin.clock import Clock
from twin.errors import TwinError
from twin.fmu.binding import Kind, binding_for, element_names
from twin.participant import Participant, ParticipantError, ParticipantSpec, Values

FMI_VERSIONS = ("2.0", "3.0")
_STATUS = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}

# The FMU's log messages, by instance name, so that an error status can be reported with its reason.
_messages: dict[bytes, list[str]] = {}
_instance_numbers = itertools.count(1)


def _log(environment, instance, status, category, message) -> None:
    buffer = _messages.get(instance)
    if buffer is None:  # an FMU instantiated by someone else: log as FMPy does
        printLogMessage(environment, instance, status, category, message)
        return
    text = " ".join(message.decode("utf-8", "replace").split()) if message else ""  # one line, as errors are
    buffer.append(f"[{_STATUS.get(status, status)}] {text}")
    del buffer[:-20]


# One set of callbacks for the whole process, alive as long as it: FMPy's logger proxy (which formats
# the FMU's printf-style arguments) remembers a single Python logger, so it must never be freed.
_CALLBACKS = fmi2CallbackFunctions()
_CALLBACKS.logger = fmi2CallbackLoggerTYPE(_log)
_CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
_CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
try:
    from fmpy.logging import addLoggerProxy

    addLoggerProxy(byref(_CALLBACKS))
except Exception:  # no proxy on this platform: messages arrive unformatted
    pass


def _cast_error(cast, value) -> str | None:
    try:
        cast(value)
    except (TypeError, ValueError) as error:
        return str(error)
    return None


def read_fmu(path: str | Path):
    """The FMU's model description, with a one-line TwinError for a missing or broken file."""
    path = Path(path)
    if not path.is_file():
        raise TwinError(f"FMU not found: {path}")
    if not zipfile.is_zipfile(path):
        raise TwinError(f"{path} is not an FMU (not a ZIP archive)")
    try:
        description = fmpy.read_model_description(str(path), validate=False)
    except Exception as error:
        raise TwinError(f"{path}: cannot read modelDescription.xml: {error}") from None
    if description.fmiVersion not in FMI_VERSIONS or description.coSimulation is None:
        raise TwinError(f"{path}: twin runs FMI 2.0 and 3.0 co-simulation FMUs; this one is FMI "
                        f"{description.fmiVersion}" + ("" if description.coSimulation else " without co-simulation"))
    return description


class FmuParticipant(Participant):
    """An FMU stepped by the master.

    name: participant name in the scenario.
    path: the .fmu file.
    start: start values by variable name (parameters and inputs), applied before initialisation; an array's
        as a list of all its elements (or each element by its own name).
    outputs: output variables to report (an array's elements, or the array by its name); default all outputs.
    names: the twin's name -> the FMU's, for variables the FMU names otherwise (twin fmu check --map); every
        other variable goes by the FMU's own name. Start values, inputs and outputs all use the twin's names.
    optional: variables the FMU need not have; start values and inputs for those it lacks are dropped.
    """

    def __init__(self, name: str, path: str | Path, start: dict[str, Any] | None = None,
                 outputs: list[str] | None = None, names: dict[str, str] | None = None,
                 optional: list[str] | None = None) -> None:
        self.name = name
        self.path = Path(path)
        self.description = read_fmu(self.path)
        self._binding = binding_for(self.description, _CALLBACKS)
        fmu_names = {v.name for v in self.description.modelVariables}
        renamed = {theirs: ours for ours, theirs in (names or {}).items()}
        missing = [theirs for theirs in renamed if theirs not in fmu_names]
        if missing:
            raise TwinError(f"{self.path.name} has no variable {', '.join(map(repr, missing[:5]))} (named in the map)")
        self.variables = {renamed.get(v.name, v.name): v for v in self.description.modelVariables
                          if v.name in renamed or v.name not in (names or {})}
        # Every exchanged value by its name: (the variable's twin name, its index among the variable's elements).
        self._elements: dict[str, tuple[str, int]] = {}
        for ours, v in self.variables.items():
            for index, element in enumerate(element_names(v)):
                self._elements[ours + element[len(v.name):]] = (ours, index)
        self._absent = {n for n in (optional or ()) if n not in self.variables}
        self.start = self._elementwise({k: v for k, v in (start or {}).items() if k not in self._absent})
        for key in self.start:
            variable = self._variable(key, "start value for")
            if variable.causality not in ("parameter", "input"):
                raise TwinError(f"{self.path.name}: '{key}' is an {variable.causality} and takes no start value")
        if outputs is None:
            outputs = [n for n, v in self.variables.items() if v.causality == "output" and self._binding.kind(v)]
        self.output_names = [e for n in outputs if n not in self._absent for e in self._expand(n, "output")]
        self._output_plan = self._plan(self.output_names, "output")
        self._slave = None
        self._unzipped: str | None = None
        self._instance = f"{name}#{next(_instance_numbers)}"
        self._messages: list[str] = _messages.setdefault(self._instance.encode(), [])
        self._clock: Clock | None = None
        self._next_tick = 0  # the tick the FMU's time is at
        self._set_plans: dict[tuple[str, ...], list] = {}
        self._getters: list = []
        self.caught_up_steps = 0  # missed ticks it was stepped through after a gap (see step)

    @classmethod
    def from_spec(cls, spec: ParticipantSpec, session=None) -> "FmuParticipant":
        c = spec.config
        return cls(spec.name, c["path"], c.get("start"), c.get("outputs"), c.get("names"), c.get("optional"))

    @property
    def input_names(self) -> list[str]:
        return [e for n, v in self.variables.items() if v.causality == "input" and self._binding.kind(v)
                for e in self._expand(n, "input")]

    def skips(self, variable) -> bool:
        """Whether the variable is of a type twin does not exchange (a Clock)."""
        return self._binding.kind(variable) is None

    @property
    def fmi(self) -> str:
        """The FMI function prefix: fmi2 or fmi3."""
        return self._binding.prefix

    def _variable(self, name: str, role: str):
        try:
            return self.variables[self._elements[name][0] if name in self._elements else name]
        except KeyError:
            raise TwinError(f"{self.path.name} has no variable '{name}' ({role})") from None

    def _expand(self, name: str, role: str) -> list[str]:
        """A variable's value names: itself for a scalar or an array's element, its elements for an array."""
        variable = self._variable(name, role)
        if name in self.variables and variable.shape:
            return [name + e[len(variable.name):] for e in element_names(variable)]
        return [name]

    def _elementwise(self, values: dict[str, Any]) -> dict[str, Any]:
        """Start values with an array's list spread over its elements' names."""
        spread: dict[str, Any] = {}
        for name, value in values.items():
            elements = self._expand(name, "start value for")
            if len(elements) == 1 and elements[0] == name:
                spread[name] = value
                continue
            if not isinstance(value, (list, tuple)) or len(value) != len(elements):
                raise TwinError(f"{self.path.name}: start value for '{name}' must list its {len(elements)} elements")
            spread.update(zip(elements, value))
        return spread

    def _plan(self, names, role: str) -> list[tuple[Kind, list[str], list[int], int]]:
        """The values grouped by access kind, one FMI call each: (kind, value names in the FMU's order, value
        references, number of values). An array is got or set whole: every element, in order."""
        by_variable: dict[str, list[str]] = {}
        for name in names:
            variable_name = self._elements[name][0] if name in self._elements else name
            self._variable(name, role)
            by_variable.setdefault(variable_name, []).append(name)
        groups: dict[str, tuple[Kind, list[str], list[int], int]] = {}
        for variable_name, given in by_variable.items():
            variable = self.variables[variable_name]
            kind = self._binding.kind_or_refuse(variable, self.path.name)
            elements = self._expand(variable_name, role)
            if sorted(given) != sorted(elements):
                raise TwinError(f"{self.path.name}: {role} '{variable_name}' is an array of {len(elements)}: "
                                f"give all of {', '.join(elements)}")
            _, group, vrs, _ = groups.setdefault(kind.name, (kind, [], [], 0))
            group.extend(elements)
            vrs.append(variable.valueReference)
        return [(kind, group, vrs, len(group)) for kind, group, vrs, _ in groups.values()]

    # ------------------------------------------------------------- lifecycle

    def initialize(self, clock: Clock) -> Values:
        self._clock = clock
        self._next_tick = 0
        self.caught_up_steps = 0
        self._unzipped = tempfile.mkdtemp(prefix="twin-fmu-")
        fmpy.extract(str(self.path), self._unzipped)
        binding, fmi = self._binding, self._binding.prefix
        try:
            self._slave = binding.open(self.description, self._unzipped, self._instance, self._log3)
        except Exception as error:
            raise TwinError(f"{self.path.name}: cannot load the FMU binary for {fmpy.platform}: {error}") from None
        instantiate = "fmi2Instantiate" if fmi == "fmi2" else "fmi3InstantiateCoSimulation"
        self._checked(instantiate, lambda: binding.instantiate(self._slave))
        self._set_plans = {}  # they call this instance's functions
        self._getters = [(kind, names, binding.getter(self._slave, kind, vrs, n))
                         for kind, names, vrs, n in self._output_plan]
        if fmi == "fmi2":
            self._checked("fmi2SetupExperiment", lambda: binding.setup(self._slave))
        self._set(self.start, "start value")
        self._checked(f"{fmi}EnterInitializationMode", lambda: binding.enter_initialization(self._slave))
        self._checked(f"{fmi}ExitInitializationMode", self._slave.exitInitializationMode)
        return self._get_outputs()

    def step(self, tick: int, inputs: Values) -> Values:
        """One doStep from tick's time. A step that comes after a gap (this process stalled or was cut off,
        and the master went on without it) first steps the FMU through the missed ticks on the inputs it
        had: an FMU's time advances only from where it is, and the master applied its safe outputs then."""
        clock = self._clock
        if tick < self._next_tick:
            raise ParticipantError(f"FMU '{self.name}' was asked for step {tick} after step {self._next_tick - 1}")
        for missed in range(self._next_tick, tick):
            self._do_step(clock.time(missed), clock.step)
            self.caught_up_steps += 1
        if self._absent:
            inputs = {k: v for k, v in inputs.items() if k not in self._absent}
        self._set(inputs, "input")
        self._do_step(clock.time(tick), clock.step)
        self._next_tick = tick + 1
        return self._get_outputs()

    def _do_step(self, time: float, step: float) -> None:
        fmi = self._binding.prefix
        if self._checked(f"{fmi}DoStep", lambda: self._binding.do_step(self._slave, time, step), time):
            raise ParticipantError(f"FMU '{self.name}' ({self.path.name}) asked to end the simulation at "
                                   f"t={time + step:g} s ({fmi}DoStep's terminateSimulation)")

    def terminate(self) -> dict[str, Any]:
        if self._slave is not None:
            try:
                self._slave.terminate()
            except FMICallException:
                pass  # an FMU in its error state may refuse; freeing it is what matters
            self._slave.freeInstance()
            self._slave = None
        if self._unzipped:
            shutil.rmtree(self._unzipped, ignore_errors=True)
            self._unzipped = None
        _messages.pop(self._instance.encode(), None)
        return {"caught_up_steps": self.caught_up_steps}

    # ------------------------------------------------------------- values

    def _set(self, values: Values, role: str) -> None:
        # One set call per kind, the value references made once for each set of names (a participant's inputs
        # are the same names every tick; fmpy's own setReal & co. build them per call).
        names = tuple(values)
        plan = self._set_plans.get(names)
        if plan is None:
            plan = self._set_plans[names] = [(kind, group, self._binding.setter(self._slave, kind, vrs, n))
                                              for kind, group, vrs, n in self._plan(names, role)]
        fmi = self._binding.prefix
        for kind, group, setter in plan:
            cast = kind.cast
            try:
                array = [cast(values[n]) for n in group]
            except (TypeError, ValueError):
                bad = next(n for n in group if _cast_error(cast, values[n]))
                raise TwinError(f"{self.path.name}: {role} '{bad}' must be {kind.name}, got {values[bad]!r} "
                                f"({_cast_error(cast, values[bad])})") from None
            self._checked(f"{fmi}Set{kind.name}", functools.partial(setter, array))

    def _get_outputs(self) -> Values:
        # One get call per kind into arrays made once (fmpy's own getReal & co. build them per call).
        outputs: Values = {}
        fmi = self._binding.prefix
        for kind, names, getter in self._getters:
            outputs.update(zip(names, self._checked(f"{fmi}Get{kind.name}", getter)))
        return outputs

    # ------------------------------------------------------------- errors

    def _log3(self, status: int, message: bytes) -> None:
        """An FMI 3.0 instance's log callback (FMI 2.0's come through _log, by instance name)."""
        text = " ".join(message.decode("utf-8", "replace").split()) if message else ""
        self._messages.append(f"[{_STATUS.get(status, status)}] {text}")
        del self._messages[:-20]

    def _checked(self, function: str, call, time: float | None = None):
        self._messages.clear()
        try:
            result = call()
        except FMICallException as error:
            when = f" at t={time:g} s" if time is not None else ""
            detail = self._messages[-1] if self._messages else "no message logged"
            raise ParticipantError(f"FMU '{self.name}' ({self.path.name}) returned "
                                   f"{_STATUS.get(error.status, error.status)} "
                                   f"from {function}{when}: {detail}") from None
        except Exception as error:
            if function.startswith(("fmi2Instantiate", "fmi3Instantiate")):
                detail = self._messages[-1] if self._messages else str(error)
                raise ParticipantError(f"FMU '{self.name}' ({self.path.name}) failed to instantiate: "
                                       f"{detail}") from None
            raise
        return result
