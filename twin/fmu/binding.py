"""What differs between FMI 2.0 and FMI 3.0 co-simulation, for FmuParticipant: the variable types and how
each is accessed, and the calls that instantiate, initialise and step an instance.

Every variable is exchanged through an access kind: FMI 2.0's Real, Integer, Boolean, String (an
Enumeration as an Integer); FMI 3.0's Float32/64, (U)Int8-64, Boolean, String, Binary (an Enumeration as an
Int64). An FMI 3.0 array variable is exchanged as its elements, named `x[1]`, `x[2]`, ... (`m[1,2]` for a
matrix, row-major as FMI 3.0 serializes it). Values cross as Python floats, ints, bools, strs and bytes.
Clocks are not exchanged: a co-simulation without event mode has no use for them.
"""

from __future__ import annotations

import itertools
from ctypes import POINTER, c_size_t, c_uint8, cast, string_at
from dataclasses import dataclass
from typing import Any, Callable

from fmpy import fmi2, fmi3

from twin.errors import TwinError


def _integer(kind: str, low: int, high: int) -> Callable[[Any], int]:
    def checked(value) -> int:
        number = int(value)
        if not low <= number <= high:
            raise ValueError(f"{number} is outside {kind}'s range {low}..{high}")
        return number
    return checked


def _string(value) -> bytes:
    if not isinstance(value, str):
        raise ValueError(f"{value!r} is not a string")
    return value.encode("utf-8")


def _binary(value) -> bytes:
    if isinstance(value, (bytes, bytearray)):
        return bytes(value)
    if isinstance(value, str):
        return bytes.fromhex(value)  # as FMI 3.0 writes a Binary's start value
    raise ValueError(f"{value!r} is neither bytes nor hexadecimal text")


@dataclass(frozen=True)
class Kind:
    """An access kind: the C type of its value arrays, the cast a value set goes through, and how to read
    values got back into Python ones."""

    name: str
    ctype: Any
    cast: Callable[[Any], Any]
    read: Callable[[Any], list] = list


def _bits(signed: bool, bits: int) -> tuple[int, int]:
    return (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if signed else (0, (1 << bits) - 1)


_FMI2_KINDS = {
    "Real": Kind("Real", fmi2.fmi2Real, float),
    "Integer": Kind("Integer", fmi2.fmi2Integer, _integer("Integer", *_bits(True, 32))),
    "Boolean": Kind("Boolean", fmi2.fmi2Boolean, bool, lambda values: [bool(v) for v in values]),
    "String": Kind("String", fmi2.fmi2String, _string, lambda values: [v.decode("utf-8") for v in values]),
}
_FMI3_KINDS = {
    "Float32": Kind("Float32", fmi3.fmi3Float32, float),
    "Float64": Kind("Float64", fmi3.fmi3Float64, float),
    **{f"{sign}Int{bits}": Kind(f"{sign}Int{bits}", getattr(fmi3, f"fmi3{sign}Int{bits}"),
                                _integer(f"{sign}Int{bits}", *_bits(sign == "", bits)))
       for sign in ("", "U") for bits in (8, 16, 32, 64)},
    "Boolean": Kind("Boolean", fmi3.fmi3Boolean, bool),
    "String": Kind("String", fmi3.fmi3String, _string, lambda values: [v.decode("utf-8") for v in values]),
    "Binary": Kind("Binary", fmi3.fmi3Binary, _binary),
}


def element_names(variable) -> list[str]:
    """The names a variable's values go by: its own for a scalar, `x[1]`... for an array."""
    if not variable.shape:
        return [variable.name]
    ranges = [range(1, n + 1) for n in variable.shape]
    return [f"{variable.name}[{','.join(map(str, index))}]" for index in itertools.product(*ranges)]


class Binding:
    """One FMI version's types and calls. `prefix` names its functions in messages (fmi2DoStep)."""

    prefix: str
    kinds: dict[str, Kind]
    _enumeration: str

    def kind(self, variable) -> Kind | None:
        """The access kind of a variable; None for one not exchanged (a Clock)."""
        return self.kinds.get(self._enumeration if variable.type == "Enumeration" else variable.type)

    def kind_or_refuse(self, variable, fmu_name: str) -> Kind:
        kind = self.kind(variable)
        if kind is None:
            raise TwinError(f"{fmu_name}: variable '{variable.name}' has type {variable.type}, which twin does not "
                            "exchange")
        return kind


class Fmi2(Binding):
    prefix = "fmi2"
    kinds = _FMI2_KINDS
    _enumeration = "Integer"

    def __init__(self, callbacks) -> None:
        self._callbacks = callbacks

    def open(self, description, unzipped: str, instance: str, log) -> fmi2.FMU2Slave:
        # FMI 2.0's messages come through the process-wide callbacks, by instance name.
        return fmi2.FMU2Slave(guid=description.guid, unzipDirectory=unzipped,
                              modelIdentifier=description.coSimulation.modelIdentifier, instanceName=instance)

    def instantiate(self, slave) -> None:
        # Some FMUs (pythonfmu's) log nothing, not even the reason of an error, unless instantiated with logging
        # on; and pythonfmu files its errors under no category it declares, so logging is not narrowed.
        slave.instantiate(callbacks=self._callbacks, loggingOn=True)

    def setup(self, slave) -> None:
        slave.setupExperiment(startTime=0.0)

    def enter_initialization(self, slave) -> None:
        slave.enterInitializationMode()

    def do_step(self, slave, time: float, step: float) -> bool:
        slave.doStep(time, step)
        return False

    def getter(self, slave, kind: Kind, vrs: list[int], n_values: int) -> Callable[[], list]:
        function, component = getattr(slave, f"fmi2Get{kind.name}"), slave.component
        refs, array_type = (fmi2.fmi2ValueReference * len(vrs))(*vrs), kind.ctype * n_values

        def get() -> list:
            values = array_type()
            function(component, refs, len(vrs), values)
            return kind.read(values)
        return get

    def setter(self, slave, kind: Kind, vrs: list[int], n_values: int) -> Callable[[list], None]:
        function, component = getattr(slave, f"fmi2Set{kind.name}"), slave.component
        refs, array_type = (fmi2.fmi2ValueReference * len(vrs))(*vrs), kind.ctype * n_values

        def set_(values: list) -> None:
            function(component, refs, len(vrs), array_type(*values))
        return set_


class Fmi3(Binding):
    prefix = "fmi3"
    kinds = _FMI3_KINDS
    _enumeration = "Int64"

    def open(self, description, unzipped: str, instance: str, log) -> fmi3.FMU3Slave:
        self._log = log
        return fmi3.FMU3Slave(guid=description.guid, unzipDirectory=unzipped,
                              modelIdentifier=description.coSimulation.modelIdentifier, instanceName=instance)

    def instantiate(self, slave) -> None:
        # FMI 3.0 passes the message formatted, and no instance name: each instance gets its own callback.
        slave.instantiate(logMessage=lambda environment, status, category, message: self._log(status, message))

    def setup(self, slave) -> None:
        pass  # FMI 3.0 gives the start time when entering initialisation

    def enter_initialization(self, slave) -> None:
        slave.enterInitializationMode(startTime=0.0)

    def do_step(self, slave, time: float, step: float) -> bool:
        """True when the FMU asks to end the simulation."""
        _, terminate, _, _ = slave.doStep(time, step)
        return bool(terminate)

    def getter(self, slave, kind: Kind, vrs: list[int], n_values: int) -> Callable[[], list]:
        instance = slave.component
        refs = (fmi3.fmi3ValueReference * len(vrs))(*vrs)
        if kind.name == "Binary":
            function = slave.fmi3GetBinary

            def get_binary() -> list:
                sizes, pointers = (c_size_t * n_values)(), (fmi3.fmi3Binary * n_values)()
                function(instance, refs, len(vrs), sizes, pointers, n_values)
                return [string_at(p, size) if p else b"" for p, size in zip(pointers, sizes)]
            return get_binary
        function, array_type = getattr(slave, f"fmi3Get{kind.name}"), kind.ctype * n_values

        def get() -> list:
            values = array_type()
            function(instance, refs, len(vrs), values, n_values)
            return kind.read(values)
        return get

    def setter(self, slave, kind: Kind, vrs: list[int], n_values: int) -> Callable[[list], None]:
        instance = slave.component
        refs = (fmi3.fmi3ValueReference * len(vrs))(*vrs)
        if kind.name == "Binary":
            function = slave.fmi3SetBinary

            def set_binary(values: list) -> None:
                buffers = [(c_uint8 * len(v)).from_buffer_copy(v) for v in values]  # alive until the call returns
                pointers = (fmi3.fmi3Binary * n_values)(*[cast(b, POINTER(c_uint8)) for b in buffers])
                function(instance, refs, len(vrs), (c_size_t * n_values)(*map(len, values)), pointers, n_values)
            return set_binary
        function, array_type = getattr(slave, f"fmi3Set{kind.name}"), kind.ctype * n_values

        def set_(values: list) -> None:
            function(instance, refs, len(vrs), array_type(*values), n_values)
        return set_


def binding_for(description, callbacks) -> Binding:
    return Fmi3() if description.fmiVersion.startswith("3.") else Fmi2(callbacks)

