"""FMU validation: FMPy's checks (schema, names, value references, causality and variability, model
structure, units) are the problems, exactly as FMPy reports them; twin's own stricter advice (every variable
described, every Real with a unit) comes as warnings, which count only when asked (`--strict`)."""

from __future__ import annotations

import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import fmpy
from fmpy.validation import validate_fmu

from twin.errors import TwinError


@dataclass
class Validation:
    problems: list[str] = field(default_factory=list)  # FMPy's: the FMU does not conform to the standard
    warnings: list[str] = field(default_factory=list)  # twin's advice: conformant, but harder to use

    def count(self, strict: bool = False) -> int:
        return len(self.problems) + (len(self.warnings) if strict else 0)


def validate(path: str | Path) -> Validation:
    """FMPy's problems with the FMU and twin's warnings (none when FMPy found problems: fix those first)."""
    path = Path(path)
    # A missing file or one that is no FMU at all is a user error, not a validation problem.
    if not path.is_file():
        raise TwinError(f"FMU not found: {path}")
    if not zipfile.is_zipfile(path):
        raise TwinError(f"{path} is not an FMU (not a ZIP archive)")
    result = Validation(problems=list(validate_fmu(str(path))))
    if result.problems:
        return result
    description = fmpy.read_model_description(str(path), validate=False)
    for variable in description.modelVariables:
        if not (variable.description or "").strip():
            result.warnings.append(f'Variable "{variable.name}" has no description.')
        unit = variable.unit or (variable.declaredType.unit if variable.declaredType else None)
        if variable.type in ("Real", "Float32", "Float64") and not unit:
            result.warnings.append(f'Variable "{variable.name}" has no unit (unit="1" says it is dimensionless).')
    return result
