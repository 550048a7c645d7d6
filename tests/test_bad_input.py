"""Every input is bounded: a value the FMU, PyBullet or the master cannot hold, or one that would hang a run,
is refused in one line naming it, before anything runs; random flags and configuration files are each
accepted or refused that way, never with a traceback."""

from __future__ import annotations

import contextlib
import io
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.helpers import run_twin
from twin import config as configuration
from twin import scenarios
from twin.errors import TwinError
from twin.scenarios.run import RunOptions, configure
from twin_cli.main import build_parser, one_line


@pytest.mark.parametrize("args, says", [
    (["run", "reaching", "--seed", "4294967296"], "--seed: must be at most 2147483647"),
    (["run", "reaching", "--seed", "2147483648"], "--seed: must be at most 2147483647"),
    (["run", "reaching", "--steps", "4294967496"], "--steps: must be at most 2147483647"),
    (["run", "reaching", "--steps", "200000000"], "field 'run.steps' must be at most 1e+08"),
    (["run", "reaching", "--step-timeout", "1e300"], "--step-timeout: must be at most 1e+06"),
    (["fmu", "simulate", "x.fmu", "--stop-time", "1e300"], "--stop-time: must be at most 1e+06"),
    (["run", "--config", "/tmp"], "/tmp is a folder, not a config file"),
])
def test_out_of_range_flags_and_files_are_one_line_errors(args, says):
    result = run_twin(*args)
    assert result.returncode in (1, 2) and says in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


@pytest.mark.parametrize("field, value, says", [
    ("[run]\nsteps", "4294967496", "field 'run.steps' must fit a 32-bit integer"),
    ("[run]\nsteps", "200000000", "field 'run.steps' must be at most 1e+08"),
    ("[run]\nsteps", "1e12", "must be a whole number"),
    ("[run]\nseed", "2147483648", "field 'run.seed' must fit a 32-bit integer"),
    ("[corridor]\nlength", "1e12", "field 'corridor.length' must be at most 1000"),
    ("[lidar]\nlidar_rays", "100000000", "field 'lidar.lidar_rays' must be at most 10000"),
])
def test_out_of_range_config_fields_are_refused_by_config_check(tmp_path, field, value, says):
    path = tmp_path / "bad.toml"
    path.write_text(f'scenario = "hallway"\n{field} = {value}\n')
    result = run_twin("config", "check", str(path))
    assert result.returncode == 1 and says in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_a_config_file_that_is_not_text_is_a_one_line_error(tmp_path):
    path = tmp_path / "binary.toml"
    path.write_bytes(b"\xff\xfe\x00scenario")
    result = run_twin("config", "check", str(path))
    assert result.returncode == 1 and "is not a text file (not UTF-8)" in result.stderr


FLAGS = ["--steps", "--seed", "--p-right", "--pedestrians", "--sparsity", "--step-timeout", "--connect-timeout",
         "--speed", "--zenoh-port", "--participant-grace", "--policy", "--on-participant-loss"]
VALUES = st.one_of(st.integers(min_value=-(2**70), max_value=2**70).map(str),
                   st.floats(allow_nan=True, allow_infinity=True).map(repr),
                   st.text(alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"),
                           max_size=12),
                   st.sampled_from(["scripted", "random", "light", "heavy", "stop", "0", "1", "0.5", "-1", "nan"]))


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(scenario=st.sampled_from(["reaching", "hallway", "home"]),
       flags=st.lists(st.tuples(st.sampled_from(FLAGS), VALUES), max_size=4))
def test_random_run_flags_are_accepted_or_refused_in_one_line(scenario, flags):
    argv = ["run", scenario, *[part for flag, value in flags for part in (flag, value)]]
    stderr = io.StringIO()
    try:
        with contextlib.redirect_stderr(stderr):
            args = build_parser().parse_args(argv)
    except SystemExit as exit:
        error = stderr.getvalue().strip().splitlines()
        assert exit.code == 2 and len(error) == 1 and "error:" in error[0], error
        return
    try:
        configure(RunOptions.from_args(args))  # what twin run does before anything runs
    except TwinError as error:
        assert len(one_line(error).splitlines()) == 1


def _toml_values():
    scalars = st.one_of(st.integers(min_value=-(2**66), max_value=2**66), st.booleans(),
                        st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8))
    return st.one_of(scalars, st.lists(scalars, max_size=6), st.lists(st.lists(scalars, max_size=6), max_size=6))


@settings(max_examples=300, deadline=None, derandomize=True)
@given(scenario=st.sampled_from(["reaching", "hallway", "home"]), data=st.data())
def test_random_config_files_are_accepted_or_refused_in_one_line(tmp_path_factory, scenario, data):
    cls = scenarios.get(scenario)
    fields = configuration.fields(cls.config_class)
    chosen = data.draw(st.lists(st.sampled_from(fields), max_size=5, unique_by=lambda f: f.name))
    lines = [f'scenario = "{scenario}"']
    for f in chosen:
        value = data.draw(_toml_values())
        if isinstance(value, float) and not math.isfinite(value):
            text = "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        else:
            text = configuration._toml(value)
        lines += [f"[{f.metadata['section']}]", f"{f.name} = {text}"]
    path = tmp_path_factory.mktemp("config") / "random.toml"
    path.write_text("\n".join(lines) + "\n")
    try:
        configure(RunOptions(scenario=None, config=str(path)))
    except TwinError as error:
        assert len(one_line(error).splitlines()) == 1
