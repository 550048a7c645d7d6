"""`twin fmu simulate`: one FMU co-simulated through the master, results as CSV plus metadata."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Sequence

from twin.clock import Clock
from twin.errors import TwinError
from twin.fmu.participant import FmuParticipant, read_fmu
from twin.fmu.probe import probe
from twin.master import Master
from twin.observers import CsvRecorder

_TRUE, _FALSE = {"1", "true", "yes", "on"}, {"0", "false", "no", "off"}


def parse_start_values(path: str | Path, assignments: Sequence[str]) -> dict[str, Any]:
    """Turns NAME=VALUE strings into typed start values, naming the first bad one."""
    variables = {v.name: v for v in read_fmu(path).modelVariables}
    values: dict[str, Any] = {}
    for text in assignments:
        name, sep, raw = text.partition("=")
        name, raw = name.strip(), raw.strip()
        if not sep or not name:
            raise TwinError(f"--start expects NAME=VALUE, got '{text}'")
        if name not in variables:
            raise TwinError(f"--start: {Path(path).name} has no variable '{name}'")
        kind = variables[name].type
        try:
            if kind == "Real":
                values[name] = float(raw)
            elif kind in ("Integer", "Enumeration"):
                values[name] = int(raw)
            elif kind == "Boolean":
                if raw.lower() not in _TRUE | _FALSE:
                    raise ValueError
                values[name] = raw.lower() in _TRUE
            else:
                raise TwinError(f"--start: variable '{name}' has type {kind}, which twin does not set")
        except ValueError:
            raise TwinError(f"--start: '{raw}' is not a valid {kind} for '{name}'") from None
    return values


def simulate(path: str | Path, stop_time: float | None = None, step: float | None = None,
             start: dict[str, Any] | None = None, out: str | Path | None = None) -> Path:
    """Co-simulates the FMU from 0 to stop_time with communication step `step`.

    Defaults come from the FMU's DefaultExperiment (else 1 s and 500 steps).
    Writes time and every output to `out` (default <model>.csv) and a
    metadata file next to it; returns the CSV path.
    """
    description = read_fmu(path)
    experiment = description.defaultExperiment
    if stop_time is None:
        stop_time = float(experiment.stopTime) if experiment and experiment.stopTime else 1.0
    if step is None:
        step = float(experiment.stepSize) if experiment and experiment.stepSize else stop_time / 500
    if not stop_time > 0:
        raise TwinError(f"--stop-time must be positive, got {stop_time:g}")
    if not step > 0:
        raise TwinError(f"--step must be positive, got {step:g}")
    clock = Clock.from_seconds(step)
    try:
        ticks = clock.ticks_in(stop_time)
    except ValueError as error:
        raise TwinError(f"--stop-time: {error}") from None
    out = Path(out) if out else Path(f"{description.modelName}.csv")
    probe(path, start)  # an FMU from anywhere: one that crashes its process does so in a child's
    participant = FmuParticipant("fmu", path, start)
    master = Master([participant], [], clock, [CsvRecorder(out, "fmu", participant.output_names)])
    try:
        master.initialize()
        master.run(ticks)
    finally:
        master.terminate()
    units = {v.name: v.unit or (v.declaredType.unit if v.declaredType else None)
             for v in description.modelVariables if v.name in participant.output_names}
    metadata = {
        "fmu": str(Path(path).resolve()),
        "model": description.modelName,
        "guid": description.guid,
        "start_time": 0.0,
        "stop_time": clock.time(ticks),
        "step": clock.step,
        "steps": ticks,
        "start_values": start or {},
        "columns": ["time", *participant.output_names],
        "units": {"time": "s", **{k: v for k, v in units.items() if v}},
        "algorithm": "fixed-step lockstep, inputs held over each step",
    }
    out.with_suffix(out.suffix + ".json").write_text(json.dumps(metadata, indent=2) + "\n")
    return out
