"""Building FMUs from fmus/: warnings are errors, the result validates, stale builds are rebuilt."""

import shutil
import zipfile

import pytest

import fmus
from twin.errors import TwinError
from twin.fmu import build
from twin.fmu.validate import Validation, validate


def test_built_fmu_is_a_source_and_binary_fmu(user_fmu):
    names = zipfile.ZipFile(user_fmu).namelist()
    assert "modelDescription.xml" in names
    assert "binaries/linux64/UserBehaviour.so" in names
    for source in ("sources/buildDescription.xml", "sources/model.c", "sources/reaching.c", "sources/fmi2_cs.c",
                   "sources/config.h", "sources/fmi2Functions.h"):
        assert source in names


@pytest.mark.parametrize("fixture", ["user_fmu", "oscillator_fmu"])
def test_fmus_validate_without_problems(fixture, request):
    assert validate(request.getfixturevalue(fixture)) == Validation()  # not even a warning


def test_a_compiler_warning_fails_the_build(tmp_path, monkeypatch):
    sources = tmp_path / "fmus"
    shutil.copytree(fmus.SOURCE_DIR / "Oscillator", sources / "Oscillator")
    for shared in ("common", "include"):
        shutil.copytree(fmus.SOURCE_DIR / shared, sources / shared)
    model = sources / "Oscillator" / "model.c"
    model.write_text(model.read_text() + "\nstatic int unused_helper(int x) { int y; return x; }\n")
    monkeypatch.setattr(build, "SOURCE_DIR", sources)
    with pytest.raises(TwinError, match="compiling Oscillator failed"):
        build.build_fmu("Oscillator", tmp_path / "out")


def test_unknown_model_is_named(tmp_path):
    with pytest.raises(TwinError, match="no FMU sources named 'Nope'"):
        build.build_fmu("Nope", tmp_path)


def test_built_fmu_is_rebuilt_when_sources_change(twin_cache, monkeypatch, user_fmu):
    assert build.built_fmu() == user_fmu  # current: reused
    stamp = user_fmu.with_name(user_fmu.name + ".sha256")
    stamp.write_text("stale")
    before = user_fmu.stat().st_mtime_ns
    assert build.built_fmu() == user_fmu
    assert user_fmu.stat().st_mtime_ns > before
    assert stamp.read_text() == build.source_hash()


def test_builds_of_one_fmu_at_once_each_leave_it_whole(tmp_path, monkeypatch):
    # As runs starting together on one machine do: each writes its own partial file and renames it in.
    import threading
    from concurrent.futures import ThreadPoolExecutor

    together, close = threading.Barrier(2, timeout=120), zipfile.ZipFile.close

    def close_together(archive):  # both archives written before either is renamed into place
        if archive.mode == "w":
            together.wait()
        close(archive)

    monkeypatch.setattr(zipfile.ZipFile, "close", close_together)
    with ThreadPoolExecutor(2) as pool:
        built = list(pool.map(lambda _: build.build_fmu("Oscillator", tmp_path), range(2)))
    assert built == [tmp_path / "Oscillator.fmu"] * 2
    assert validate(built[0]) == Validation()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["Oscillator.fmu", "Oscillator.fmu.sha256"]
    assert (tmp_path / "Oscillator.fmu.sha256").read_text() == build.source_hash("Oscillator")
