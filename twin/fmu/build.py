"""Builds the FMUs kept as sources in ``fmus/``.

A model folder holds ``model.c``, ``config.h``, ``modelDescription.xml`` and
``buildDescription.xml``; the FMI glue shared by all models is in
``fmus/common`` (``fmi2_cs.c`` + ``model.h`` for FMI 2.0, ``fmi3_cs.c`` +
``model3.h`` for FMI 3.0) and the FMI 2.0 headers in ``fmus/include`` (the FMI
3.0 headers are FMPy's, which its CMake project puts on the include path). Building assembles a
source FMU (every source goes into ``sources/``, so any FMI tool can compile it
again), compiles ``binaries/linux64`` with fmpy's CMake project and the
machine's C compiler, warnings as errors, and zips the result.
"""

from __future__ import annotations

import functools
import hashlib
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from pathlib import Path

import fmpy
from fmpy.build import create_cmake_settings

from fmus import SOURCE_DIR
from twin.errors import TwinError

DEFAULT_MODEL = "UserBehaviour"
# The shared files of no use to a model of the other FMI version (an FMI 3.0 build keeps model.h, which maps
# a model written for FMI 2.0's glue onto FMI 3.0's).
_OTHER_VERSION = {"2.0": {"fmi3_cs.c", "model3.h"}, "3.0": {"fmi2_cs.c"}}
# -Wall -Wextra -Wpedantic come from fmpy's FMI_ALL_WARNINGS switch.
_CMAKE_OPTIONS = {
    "CMAKE_C_FLAGS:STRING": "-Werror",
    "CMAKE_C_STANDARD_LIBRARIES:STRING": "-lm",
    "CMAKE_SHARED_LINKER_FLAGS:STRING": "-Wl,--no-undefined",
}


def models() -> list[str]:
    """Names of the models that have sources in fmus/, and of their builds for another FMI version: a
    model's subfolder with its own model and build descriptions (UserBehaviour/fmi3) over the model's code."""
    found = []
    for d in SOURCE_DIR.iterdir():
        if (d / "modelDescription.xml").is_file():
            found.append(d.name)
            found += [f"{d.name}/{v.name}" for v in d.iterdir() if (v / "modelDescription.xml").is_file()]
    return sorted(found)


def cache_dir() -> Path:
    """Where built FMUs go: $TWIN_CACHE_DIR, else $XDG_CACHE_HOME/twin, else ~/.cache/twin."""
    if os.environ.get("TWIN_CACHE_DIR"):
        return Path(os.environ["TWIN_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "twin"


def _model_dir(model: str) -> Path:
    """Where the model's descriptions are."""
    directory = SOURCE_DIR / model
    if model not in models():
        raise TwinError(f"no FMU sources named '{model}' (known: {', '.join(models())})")
    return directory


def _code_dir(model: str) -> Path:
    """Where the model's C code is: its folder, or for a variant (UserBehaviour/fmi3) its model's."""
    return _model_dir(model.split("/")[0])


def fmu_name(model: str) -> str:
    """The built file's name: UserBehaviour.fmu, UserBehaviour-fmi3.fmu."""
    return model.replace("/", "-") + ".fmu"


def fmi_version(model: str) -> str:
    """The FMI version the model's description declares: "2.0" or "3.0"."""
    match = re.search(r'fmiVersion\s*=\s*"([^"]+)"', (_model_dir(model) / "modelDescription.xml").read_text())
    if not match or match.group(1) not in _OTHER_VERSION:
        raise TwinError(f"fmus/{model}/modelDescription.xml declares no FMI version twin builds (2.0 or 3.0)")
    return match.group(1)


def _sources(model: str) -> list[Path]:
    """Every file that goes into sources/, the build description first."""
    files = [_model_dir(model) / "buildDescription.xml"]
    files += sorted(p for p in _code_dir(model).iterdir() if p.suffix in (".c", ".h"))
    other = _OTHER_VERSION[fmi_version(model)]
    files += sorted(p for p in (SOURCE_DIR / "common").iterdir() if p.suffix in (".c", ".h") and p.name not in other)
    if fmi_version(model) == "2.0":
        files += sorted(p for p in (SOURCE_DIR / "include").iterdir() if p.suffix == ".h")
    return files


def source_hash(model: str = DEFAULT_MODEL) -> str:
    """SHA-256 over the model's sources and build flags: a build is current when its stamp matches."""
    digest = hashlib.sha256(repr(sorted(_CMAKE_OPTIONS.items())).encode())
    for path in [_model_dir(model) / "modelDescription.xml", *_sources(model)]:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def cmake() -> str:
    """The cmake command: the wheel's (a dependency), else the machine's."""
    # The cmake wheel installs next to this interpreter, which need not be on PATH.
    search = os.pathsep.join([sysconfig.get_path("scripts"), os.path.dirname(sys.executable),
                              os.environ.get("PATH", "")])
    found = shutil.which("cmake", path=search)
    if not found:
        raise TwinError("cmake not found: install it with 'pip install cmake'")
    return found


def _run(command: list[str], what: str) -> None:
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        output = (result.stdout + result.stderr).strip().splitlines()
        errors = [line for line in output if "error" in line.lower()] or output[-5:]
        raise TwinError(f"{what} failed: " + " | ".join(line.strip() for line in errors[:5]))


def build_fmu(model: str = DEFAULT_MODEL, out_dir: Path | None = None) -> Path:
    """Compiles the model into ``<out_dir>/<fmu_name(model)>`` and returns its path."""
    out_dir = Path(out_dir) if out_dir else cache_dir() / "fmus"
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / fmu_name(model)
    with tempfile.TemporaryDirectory(prefix="twin-fmu-") as tmp:
        unzipped, build = Path(tmp) / "fmu", Path(tmp) / "build"
        (unzipped / "sources").mkdir(parents=True)
        build.mkdir()
        shutil.copy(_model_dir(model) / "modelDescription.xml", unzipped)
        for path in _sources(model):
            shutil.copy(path, unzipped / "sources" / path.name)
        create_cmake_settings(unzipped, build, all_warnings=True, cmake_options=dict(_CMAKE_OPTIONS))
        command = cmake()
        cmake_project = Path(fmpy.__file__).parent / "c-code"
        _run([command, "-S", str(cmake_project), "-B", str(build)], f"configuring {model}")
        _run([command, "--build", str(build), "--target", "install", "--config", "Release"], f"compiling {model}")
        partial = _partial(target)
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as archive:
            for path in sorted(unzipped.rglob("*")):
                if path.is_file():
                    archive.write(path, path.relative_to(unzipped).as_posix())
        partial.replace(target)
    stamp = _partial(_stamp(target))
    stamp.write_text(source_hash(model))
    stamp.replace(_stamp(target))
    return target


def _partial(path: Path) -> Path:
    """A fresh name beside `path` to write it under before renaming it into place: processes building the
    same FMU at once (runs starting together on one machine) each rename a whole file of their own."""
    handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(handle)
    os.chmod(name, 0o644)  # as an ordinary file: a shared cache is read by every user's runs
    return Path(name)


def fmu_sha256(path: str | Path) -> str:
    """The FMU file's sha256: a host checks it has the master's FMU, not merely one of the same name."""
    stat = Path(path).stat()
    return _sha256(str(Path(path).resolve()), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=16)
def _sha256(path: str, mtime_ns: int, size: int) -> str:
    # Once per version of the file: an env builds the user's spec at every reset.
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _stamp(fmu: Path) -> Path:
    return fmu.with_name(fmu.name + ".sha256")


def built_fmu(model: str = DEFAULT_MODEL) -> Path:
    """The model's FMU in the cache, rebuilt first when its sources have changed."""
    target = cache_dir() / "fmus" / fmu_name(model)
    stamp = _stamp(target)
    if target.is_file() and stamp.is_file() and stamp.read_text() == source_hash(model):
        return target
    print(f"twin: building {fmu_name(model)} ...", file=sys.stderr)
    return build_fmu(model)
