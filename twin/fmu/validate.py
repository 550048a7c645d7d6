"""FMU validation: FMPy's checks (schema, names, value references, causality and
variability, model structure, units) plus twin's own (every variable documented)."""

from __future__ import annotations

from pathlib import Path

import fmpy
from fmpy.validation import validate_fmu

from twin.fmu.participant import read_fmu


def validate(path: str | Path) -> list[str]:
    """Returns the problems found; an empty list means the FMU is valid."""
    read_fmu(path)  # a missing or non-FMU file is a user error, not a validation problem
    problems = list(validate_fmu(str(path)))
    if problems:
        return problems
    description = fmpy.read_model_description(str(path), validate=False)
    for variable in description.modelVariables:
        if not (variable.description or "").strip():
            problems.append(f'Variable "{variable.name}" has no description.')
    return problems
