"""What the write-ups share: matplotlib on the file-only backend, figures saved alike, table cells."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def pyplot():
    """matplotlib's pyplot on the file-only Agg backend (no display on a cluster node or in CI)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(figure, path: Path) -> None:
    """Writes a figure as PNG and frees it: the write-ups' figures all look alike."""
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    pyplot().close(figure)


def number(value, digits: int = 2) -> str:
    """A table cell: the value to `digits` decimals, or n/a."""
    return "n/a" if value is None else f"{value:.{digits}f}"


def ci(cell: dict[str, Any] | None, digits: int = 2) -> str:
    """A table cell of analysis.mean_ci's: the mean and its interval."""
    if not cell or cell["mean"] is None:
        return "n/a"
    if cell["ci"] is None:
        return f"{cell['mean']:.{digits}f} (n = 1, no interval)"
    return f"{cell['mean']:.{digits}f} [{cell['ci'][0]:.{digits}f}, {cell['ci'][1]:.{digits}f}]"
