"""Direct FMI calls on a built FMU, for tests that exercise the FMI layer itself."""

from __future__ import annotations

import tempfile

import fmpy
from fmpy.fmi2 import FMU2Slave


class Fmu:
    """An extracted FMU; .slave() makes instances, .vr maps names to value references."""

    def __init__(self, path) -> None:
        self.path = path
        self.description = fmpy.read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.description.modelVariables}
        self.variables = {v.name: v for v in self.description.modelVariables}
        self._dir = tempfile.mkdtemp(prefix="twin-test-fmu-")
        fmpy.extract(str(path), self._dir)

    def slave(self, name: str = "instance") -> FMU2Slave:
        slave = FMU2Slave(guid=self.description.guid, unzipDirectory=self._dir,
                          modelIdentifier=self.description.coSimulation.modelIdentifier, instanceName=name)
        slave.instantiate()
        return slave

    def started(self, name: str = "instance", **start) -> FMU2Slave:
        """An instance past initialisation with the given start values (name=value, dots as __)."""
        slave = self.slave(name)
        slave.setupExperiment(startTime=0.0)
        for key, value in start.items():
            self.set(slave, key.replace("__", "."), value)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        return slave

    def set(self, slave, name, value) -> None:
        kind = self.variables[name].type
        vr = [self.vr[name]]
        if kind == "Real":
            slave.setReal(vr, [float(value)])
        elif kind == "Boolean":
            slave.setBoolean(vr, [bool(value)])
        else:
            slave.setInteger(vr, [int(value)])

    def get(self, slave, name):
        kind = self.variables[name].type
        vr = [self.vr[name]]
        if kind == "Real":
            return slave.getReal(vr)[0]
        if kind == "Boolean":
            return bool(slave.getBoolean(vr)[0])
        return slave.getInteger(vr)[0]

    def outputs(self, slave) -> dict:
        return {v.name: self.get(slave, v.name) for v in self.description.modelVariables if v.causality == "output"}
