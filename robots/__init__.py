"""Robot descriptions (URDF) and the CAN database (DBC) of the twin's robots."""

from pathlib import Path

DESCRIPTION_DIR = Path(__file__).resolve().parent


def path(name: str) -> Path:
    """Path of a description file shipped with twin, e.g. path("arm.urdf")."""
    return DESCRIPTION_DIR / name
