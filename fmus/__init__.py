"""FMU sources: one folder per model (model.c, config.h, modelDescription.xml,
buildDescription.xml), the shared FMI glue in common/ and the FMI headers in include/."""

from pathlib import Path

SOURCE_DIR = Path(__file__).resolve().parent
