"""Any FMI 2.0 co-simulation FMU as a co-simulation participant.

Inputs and outputs are the FMU's own variable names. The loop is FMPy's
FMU2Slave as its maintainer recommends: instantiate, setupExperiment,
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
    FMU2Slave,
    calloc,
    fmi2Boolean,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Integer,
    fmi2Real,
    fmi2ValueReference,
    free,
)

from twin.clock import Clock
from twin.errors import TwinError
from twin.participant import Participant, ParticipantError, ParticipantSpec, Values

_CASTS = {"Real": float, "Integer": int, "Enumeration": int, "Boolean": bool}
_STATUS = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}

# The FMU's log messages, by instance name, so that an error status can be reported with its reason.
_messages: dict[bytes, list[str]] = {}
_instance_numbers = itertools.count(1)


def _log(environment, instance, status, category, message) -> None:
    buffer = _messages.get(instance)
    if buffer is None:  # an FMU instantiated by someone else: log as FMPy does
        printLogMessage(environment, instance, status, category, message)
        return
    buffer.append(f"[{_STATUS.get(status, status)}] {message.decode('utf-8', 'replace') if message else ''}")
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


def _castable(cast, value) -> bool:
    try:
        cast(value)
    except (TypeError, ValueError):
        return False
    return True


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
    if description.fmiVersion != "2.0" or description.coSimulation is None:
        raise TwinError(f"{path}: twin runs FMI 2.0 co-simulation FMUs; this one is FMI {description.fmiVersion}"
                        + ("" if description.coSimulation else " without co-simulation"))
    return description


class FmuParticipant(Participant):
    """An FMU stepped by the master.

    name: participant name in the scenario.
    path: the .fmu file.
    start: start values by variable name (parameters and inputs), applied before initialisation.
    outputs: output variables to report; default all outputs.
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
        fmu_names = {v.name for v in self.description.modelVariables}
        renamed = {theirs: ours for ours, theirs in (names or {}).items()}
        missing = [theirs for theirs in renamed if theirs not in fmu_names]
        if missing:
            raise TwinError(f"{self.path.name} has no variable {', '.join(map(repr, missing[:5]))} (named in the map)")
        self.variables = {renamed.get(v.name, v.name): v for v in self.description.modelVariables
                          if v.name in renamed or v.name not in (names or {})}
        self._absent = {n for n in (optional or ()) if n not in self.variables}
        self.start = {k: v for k, v in (start or {}).items() if k not in self._absent}
        for key in self.start:
            variable = self._variable(key, "start value for")
            if variable.causality not in ("parameter", "input"):
                raise TwinError(f"{self.path.name}: '{key}' is an {variable.causality} and takes no start value")
        wanted = outputs if outputs is not None else [n for n, v in self.variables.items() if v.causality == "output"]
        self.output_names = [n for n in wanted if self._variable(n, "output")]
        self._outputs_by_type = self._group(self.output_names)
        self._slave: FMU2Slave | None = None
        self._unzipped: str | None = None
        self._instance = f"{name}#{next(_instance_numbers)}"
        self._messages: list[str] = _messages.setdefault(self._instance.encode(), [])
        self._clock: Clock | None = None
        self._next_tick = 0  # the tick the FMU's time is at
        self._setters: dict[str, tuple[str, int, Any]] = {}
        self._set_plans: dict[tuple[str, ...], list] = {}
        self._getters: list = []
        self.caught_up_steps = 0  # missed ticks it was stepped through after a gap (see step)

    @classmethod
    def from_spec(cls, spec: ParticipantSpec, session=None) -> "FmuParticipant":
        c = spec.config
        return cls(spec.name, c["path"], c.get("start"), c.get("outputs"), c.get("names"), c.get("optional"))

    @property
    def input_names(self) -> list[str]:
        return [n for n, v in self.variables.items() if v.causality == "input"]

    def _variable(self, name: str, role: str):
        try:
            return self.variables[name]
        except KeyError:
            raise TwinError(f"{self.path.name} has no variable '{name}' ({role})") from None

    def _group(self, names) -> dict[str, tuple[list[str], list[int]]]:
        groups: dict[str, tuple[list[str], list[int]]] = {}
        for n in names:
            v = self.variables[n]
            kind = "Integer" if v.type == "Enumeration" else v.type
            if kind not in _CASTS:
                raise TwinError(f"{self.path.name}: variable '{n}' has type {v.type}, which twin does not exchange")
            groups.setdefault(kind, ([], []))
            groups[kind][0].append(n)
            groups[kind][1].append(v.valueReference)
        return groups

    # ------------------------------------------------------------- lifecycle

    def initialize(self, clock: Clock) -> Values:
        self._clock = clock
        self._next_tick = 0
        self.caught_up_steps = 0
        self._unzipped = tempfile.mkdtemp(prefix="twin-fmu-")
        fmpy.extract(str(self.path), self._unzipped)
        co = self.description.coSimulation
        try:
            self._slave = FMU2Slave(guid=self.description.guid, unzipDirectory=self._unzipped,
                                    modelIdentifier=co.modelIdentifier, instanceName=self._instance)
        except Exception as error:
            raise TwinError(f"{self.path.name}: cannot load the FMU binary for {fmpy.platform}: {error}") from None
        self._checked("fmi2Instantiate", lambda: self._slave.instantiate(callbacks=_CALLBACKS))
        self._set_plans = {}  # they call this instance's functions
        types = {"Real": fmi2Real, "Integer": fmi2Integer, "Boolean": fmi2Boolean}
        self._getters = [(kind, names, getattr(self._slave, f"fmi2Get{kind}"),
                          (fmi2ValueReference * len(vrs))(*vrs), types[kind] * len(vrs))
                         for kind, (names, vrs) in self._outputs_by_type.items()]
        self._checked("fmi2SetupExperiment", lambda: self._slave.setupExperiment(startTime=0.0))
        self._set(self.start, "start value")
        self._checked("fmi2EnterInitializationMode", self._slave.enterInitializationMode)
        self._checked("fmi2ExitInitializationMode", self._slave.exitInitializationMode)
        return self._get_outputs()

    def step(self, tick: int, inputs: Values) -> Values:
        """One doStep from tick's time. A step that comes after a gap (this process stalled or was cut off,
        and the master went on without it) first steps the FMU through the missed ticks on the inputs it
        had: an FMU's time advances only from where it is, and the master applied its safe outputs then."""
        clock = self._clock
        if tick < self._next_tick:
            raise ParticipantError(f"FMU '{self.name}' was asked for step {tick} after step {self._next_tick - 1}")
        for missed in range(self._next_tick, tick):
            self._checked("fmi2DoStep", lambda m=missed: self._slave.doStep(clock.time(m), clock.step),
                          clock.time(missed))
            self.caught_up_steps += 1
        if self._absent:
            inputs = {k: v for k, v in inputs.items() if k not in self._absent}
        self._set(inputs, "input")
        self._checked("fmi2DoStep", lambda: self._slave.doStep(clock.time(tick), clock.step), clock.time(tick))
        self._next_tick = tick + 1
        return self._get_outputs()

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
        # One fmi2Set call per type, the value references made once for each set of names (a participant's
        # inputs are the same names every tick; fmpy's own setReal & co. build them per call).
        names = tuple(values)
        plan = self._set_plans.get(names) or self._set_plan(names, role)
        component = self._slave.component
        for kind, group, cast, setter, vrs, array_type in plan:
            try:
                array = array_type(*[cast(values[n]) for n in group])
            except (TypeError, ValueError):
                bad = next(n for n in group if not _castable(cast, values[n]))
                raise TwinError(f"{self.path.name}: {role} '{bad}' must be {kind}, got {values[bad]!r}") from None
            self._checked(f"fmi2Set{kind}", functools.partial(setter, component, vrs, len(group), array))

    def _set_plan(self, names: tuple[str, ...], role: str) -> list:
        groups: dict[str, list[str]] = {}
        for name in names:
            groups.setdefault(self._setter(name, role)[0], []).append(name)
        types = {"Real": fmi2Real, "Integer": fmi2Integer, "Boolean": fmi2Boolean}
        plan = [(kind, group, _CASTS[kind], getattr(self._slave, f"fmi2Set{kind}"),
                 (fmi2ValueReference * len(group))(*[self._setters[n][1] for n in group]), types[kind] * len(group))
                for kind, group in groups.items()]
        self._set_plans[names] = plan
        return plan

    def _setter(self, name: str, role: str) -> tuple[str, int, Any]:
        """(type, value reference, cast) of a variable that is set, looked up once."""
        v = self._variable(name, role)
        kind = "Integer" if v.type == "Enumeration" else v.type
        if kind not in _CASTS:
            raise TwinError(f"{self.path.name}: variable '{name}' has type {v.type}, which twin does not exchange")
        self._setters[name] = kind, v.valueReference, _CASTS[kind]
        return self._setters[name]

    def _get_outputs(self) -> Values:
        # One fmi2Get call per type into arrays made once (fmpy's own getReal & co. build them per call).
        outputs: Values = {}
        component = self._slave.component
        for kind, names, getter, vrs, array_type in self._getters:
            values = array_type()
            self._checked(f"fmi2Get{kind}", functools.partial(getter, component, vrs, len(names), values))
            outputs.update(zip(names, map(bool, values) if kind == "Boolean" else values))
        return outputs

    # ------------------------------------------------------------- errors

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
            if function == "fmi2Instantiate":
                detail = self._messages[-1] if self._messages else str(error)
                raise ParticipantError(f"FMU '{self.name}' ({self.path.name}) failed to instantiate: "
                                       f"{detail}") from None
            raise
        return result
