"""`twin fmu simulate`: one FMU co-simulated through the master, results as CSV plus metadata."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any, Sequence

from twin.clock import Clock
from twin.errors import TwinError
from twin.fmu.binding import Kind, binding_for, element_names
from twin.fmu.participant import FmuParticipant, read_fmu
from twin.fmu.probe import probe
from twin.master import Master
from twin.observers import CsvRecorder

_TRUE, _FALSE = {"1", "true", "yes", "on"}, {"0", "false", "no", "off"}


def _parse_one(variable, kind: Kind, raw: str):
    """One value from text, by the variable's type: an Enumeration by number or item name, a Binary as hex."""
    if variable.type == "Enumeration":
        items = {item.name: int(item.value) for item in (variable.declaredType.items if variable.declaredType else [])}
        return items[raw] if raw in items else kind.cast(int(raw))
    if kind.name == "Boolean":
        if raw.lower() not in _TRUE | _FALSE:
            raise ValueError("not one of true, false, 1, 0, yes, no, on, off")
        return raw.lower() in _TRUE
    if kind.name == "String":
        return raw
    if kind.name == "Binary":
        bytes.fromhex(raw)  # checked here, and kept as text: it crosses to the probe's process as JSON
        return raw
    return kind.cast(float(raw) if kind.cast is float else int(raw))  # the numbers left: floats and integers


def parse_start_values(path: str | Path, assignments: Sequence[str]) -> dict[str, Any]:
    """Turns NAME=VALUE strings into typed start values, naming the first bad one. An array takes all its
    elements, separated by commas or spaces (NAME=1,2,3)."""
    description = read_fmu(path)
    binding = binding_for(description, None)
    variables = {v.name: v for v in description.modelVariables}
    values: dict[str, Any] = {}
    for text in assignments:
        name, sep, raw = text.partition("=")
        name, raw = name.strip(), raw.strip()
        if not sep or not name:
            raise TwinError(f"--start expects NAME=VALUE, got '{text}'")
        if name not in variables:
            raise TwinError(f"--start: {Path(path).name} has no variable '{name}'")
        variable = variables[name]
        kind = binding.kind(variable)
        if kind is None:
            raise TwinError(f"--start: variable '{name}' has type {variable.type}, which twin does not set")
        try:
            if variable.shape:
                parts = raw.replace(",", " ").split()
                count = math.prod(variable.shape)
                if len(parts) != count:
                    raise TwinError(f"--start: '{name}' is an array of {count}; give all {count} values, "
                                    f"separated by commas")
                values[name] = [_parse_one(variable, kind, part) for part in parts]
            else:
                values[name] = _parse_one(variable, kind, raw)
        except ValueError as error:
            reason = f" ({error})" if "outside" in str(error) else ""
            if variable.type == "Enumeration" and variable.declaredType is not None:
                reason = f" (its items: {', '.join(f'{i.value} {i.name}' for i in variable.declaredType.items)})"
            raise TwinError(f"--start: '{raw}' is not a valid {variable.type} for '{name}'{reason}") from None
    return values


def simulate(path: str | Path, stop_time: float | None = None, step: float | None = None,
             start: dict[str, Any] | None = None, out: str | Path | None = None) -> Path:
    """Co-simulates the FMU from 0 to stop_time with communication step `step`.

    Defaults come from the FMU's DefaultExperiment (else 1 s and 500 steps).
    Writes time and every output of every type twin exchanges to `out`
    (default <model>.csv; an array as one column per element, `x[1]`...,
    a Binary as hexadecimal) and a metadata file next to it, which also
    lists the outputs it skips (Clocks); returns the CSV path.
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
    skipped = [f"{v.name} ({v.type})" for v in description.modelVariables
               if v.causality == "output" and participant.skips(v)]
    if skipped:
        print(f"twin: skipping {len(skipped)} output(s) twin does not exchange: {', '.join(skipped)}", file=sys.stderr)
    master = Master([participant], [], clock, [CsvRecorder(out, "fmu", participant.output_names)])
    try:
        master.initialize()
        master.run(ticks)
    finally:
        master.terminate()
    units = {name: v.unit or getattr(v.declaredType, "unit", None)
             for v in description.modelVariables for name in element_names(v) if name in participant.output_names}
    metadata = {
        "fmu": str(Path(path).resolve()),
        "model": description.modelName,
        "guid": description.guid,
        "start_time": 0.0,
        "stop_time": clock.time(ticks),
        "step": clock.step,
        "steps": ticks,
        "fmi_version": description.fmiVersion,
        "start_values": start or {},
        "columns": ["time", *participant.output_names],
        "units": {"time": "s", **{k: v for k, v in units.items() if v}},
        "skipped": skipped,
        "algorithm": "fixed-step lockstep, inputs held over each step",
    }
    out.with_suffix(out.suffix + ".json").write_text(json.dumps(metadata, indent=2) + "\n")
    return out
