"""FMU validation: FMPy's checks (schema, names, value references, causality and
variability, model structure, units) plus twin's own (every variable documented)."""

from __future__ import annotations

import zipfile
from pathlib import Path

import fmpy
from fmpy.validation import validate_fmu

from twin.errors import TwinError


def validate(path: str | Path) -> list[str]:
    """Returns the problems found; an empty list means the FMU is valid."""
    path = Path(path)
    # A missing file or one that is no FMU at all is a user error, not a validation problem.
    if not path.is_file():
        raise TwinError(f"FMU not found: {path}")
    if not zipfile.is_zipfile(path):
        raise TwinError(f"{path} is not an FMU (not a ZIP archive)")
    problems = list(validate_fmu(str(path)))
    if problems:
        return problems
    description = fmpy.read_model_description(str(path), validate=False)
    for variable in description.modelVariables:
        if not (variable.description or "").strip():
            problems.append(f'Variable "{variable.name}" has no description.')
    return problems
