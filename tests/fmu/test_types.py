"""Every variable type of FMI 2.0 and FMI 3.0, arrays included, through `twin fmu simulate` and FmuParticipant:
the outputs FMPy records match FMPy's own simulate_fmu exactly; String and Binary (which FMPy does not record)
match the test models' formulas (fmus/Types2, fmus/Types3)."""

import csv
import json

import fmpy
import numpy as np
import pytest

from tests.helpers import run_twin
from twin.clock import Clock
from twin.errors import TwinError
from twin.fmu.participant import FmuParticipant


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def columns(name, value):
    """FMPy's value of one recorded variable as our CSV's columns: an array's elements, row-major."""
    if np.ndim(value):
        flat = np.asarray(value).flatten()
        shape = np.shape(value)
        indices = np.ndindex(*shape)
        return {f"{name}[{','.join(str(i + 1) for i in index)}]": v for index, v in zip(indices, flat)}
    return {name: value}


def same(ours: str, theirs) -> bool:
    """Integers and Booleans exactly. Floats to the last bits: FMPy's communication points are
    start + n * interval in floating point, twin's integer ticks (0.30000000000000004 against 0.3), so a
    value the model computes from the time may differ there."""
    if isinstance(theirs, (bool, np.bool_)):
        return int(ours) == int(theirs)
    if isinstance(theirs, np.floating):
        return float(ours) == pytest.approx(float(theirs), rel=4 * float(np.finfo(type(theirs)).eps), abs=1e-300)
    return int(ours) == int(theirs)


@pytest.mark.parametrize("model, start", [
    ("types2_fmu", {}),
    ("types2_fmu", {"Real_in": "1.5", "Integer_in": "7", "Boolean_in": "false", "Enumeration_in": "2"}),
    ("types3_fmu", {}),
    ("types3_fmu", {"Float32_in": "0.1", "Int8_in": "120", "UInt64_in": "18446744073709551600",
                    "Boolean_in": "false", "Enumeration_in": "3"}),
])
def test_outputs_match_fmpys_simulation(model, start, request, tmp_path):
    fmu = request.getfixturevalue(model)
    out = tmp_path / "out.csv"
    args = [a for k, v in start.items() for a in ("--start", f"{k}={v}")]
    run_twin("fmu", "simulate", str(fmu), "--stop-time", "2", "--step", "0.1", "--out", str(out), *args, check=True)
    ours = read(out)
    description = fmpy.read_model_description(str(fmu))
    types = {v.name: v.type for v in description.modelVariables}
    theirs = fmpy.simulate_fmu(str(fmu), stop_time=2, output_interval=0.1, step_size=0.1,
                               start_values={k: (v == "true") if types[k] == "Boolean" else
                                             float(v) if types[k] in ("Real", "Float32", "Float64") else int(v)
                                             for k, v in start.items()})
    assert len(ours) == len(theirs) == 21
    compared = 0
    for row, record in zip(ours, theirs):
        assert float(row["time"]) == pytest.approx(record["time"], abs=1e-12)
        for name in theirs.dtype.names[1:]:
            for column, value in columns(name, record[name]).items():
                assert same(row[column], value), (column, row[column], value)
                compared += 1
    assert compared == 21 * (5 if model == "types2_fmu" else 20)  # every recorded column, array elements each
    # String (and Binary) outputs, which FMPy does not record, follow the model's formula.
    text = "hello"
    for n, row in enumerate(ours):
        assert row["String_out"] == f"{text} #{n}"
        if model == "types3_fmu":
            assert row["Binary_out"] == bytes([3, 2, 1, n]).hex()
    metadata = json.loads(out.with_suffix(".csv.json").read_text())
    assert metadata["fmi_version"] == description.fmiVersion and metadata["skipped"] == []


def test_strings_binaries_and_arrays_are_set_as_start_values(types3_fmu, tmp_path):
    out = tmp_path / "out.csv"
    run_twin("fmu", "simulate", str(types3_fmu), "--stop-time", "0.2", "--step", "0.1", "--out", str(out),
             "--start", "String_in=two words", "--start", "Binary_in=c0ffee", "--start", "vector_in=1, 2, 4",
             "--start", "matrix_in=1 2 3 4", "--start", "Enumeration_in=busy", check=True)
    last = read(out)[-1]
    assert last["String_out"] == "two words #2"
    assert last["Binary_out"] == "eeffc002"
    # vector_out[i] = gain * vector_in[i] * i + time; the matrix row-major, plus steps
    assert [float(last[f"vector_out[{i}]"]) for i in (1, 2, 3)] == pytest.approx([2.2, 8.2, 24.2])
    assert [int(last[f"matrix_out[{i},{j}]"]) for i in (1, 2) for j in (1, 2)] == [3, 4, 5, 6]
    assert last["Enumeration_out"] == "1"  # busy (2) advanced by 2 steps, cyclically over 1..3


def test_inputs_of_every_type_cross_each_step(types3_fmu):
    participant = FmuParticipant("t", types3_fmu)
    assert "vector_in[3]" in participant.input_names and "matrix_out[2,2]" in participant.output_names
    try:
        participant.initialize(Clock.from_seconds(0.5))
        out = participant.step(0, {"Float64_in": 1.0, "Int16_in": -300, "UInt32_in": 4_000_000_000,
                                   "Boolean_in": False, "String_in": "é", "Binary_in": b"\x00\xff",
                                   "vector_in[1]": 0.5, "vector_in[2]": 0.5, "vector_in[3]": 0.5})
        assert out["Float64_out"] == 2.5 and out["Int16_out"] == -299 and out["UInt32_out"] == 4_000_000_001
        assert out["Boolean_out"] is True and out["String_out"] == "é #1" and out["Binary_out"] == b"\xff\x00\x01"
        assert [out[f"vector_out[{i}]"] for i in (1, 2, 3)] == [1.5, 2.5, 3.5]
        with pytest.raises(TwinError, match=r"'vector_in' is an array of 3: give all of"):
            participant.step(1, {"vector_in[1]": 1.0})
        with pytest.raises(TwinError, match=r"'Int8_in' must be Int8, got 200 \(200 is outside Int8's range"):
            participant.step(1, {"Int8_in": 200})
        with pytest.raises(TwinError, match=r"'String_in' must be String, got 5"):
            participant.step(1, {"String_in": 5})
    finally:
        participant.terminate()


def test_an_fmi3_error_carries_the_fmus_message(types3_fmu):
    participant = FmuParticipant("t", types3_fmu, {"Enumeration_in": 7})
    try:
        with pytest.raises(Exception, match=r"fmi3ExitInitializationMode: .*Enumeration_in must be 1, 2 or 3, got 7"):
            participant.initialize(Clock.from_seconds(0.1))
    finally:
        participant.terminate()


@pytest.mark.parametrize("start, message", [
    ("Int8_in=300", "'300' is not a valid Int8 for 'Int8_in' (300 is outside Int8's range -128..127)"),
    ("UInt8_in=-1", "is outside UInt8's range 0..255"),
    ("vector_in=1,2", "'vector_in' is an array of 3; give all 3 values"),
    ("Enumeration_in=nope", "'nope' is not a valid Enumeration for 'Enumeration_in' (its items: 1 idle, 2 busy"),
    ("Binary_in=xyz", "'xyz' is not a valid Binary for 'Binary_in'"),
])
def test_bad_start_values_give_one_line(types3_fmu, tmp_path, start, message):
    result = run_twin("fmu", "simulate", str(types3_fmu), "--out", str(tmp_path / "x.csv"), "--start", start)
    assert result.returncode != 0
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


def test_outputs_twin_does_not_exchange_are_named_as_skipped(types3_fmu, tmp_path):
    from tests.fmu.test_validate import replaced, rewrite_description

    clocked = tmp_path / "Clocked.fmu"
    rewrite_description(types3_fmu, clocked, lambda xml: replaced(
        xml, "  </ModelVariables>", '    <Clock name="tick" valueReference="35" causality="output" '
                                   'variability="discrete" intervalVariability="constant" intervalDecimal="0.1"/>\n'
                                   "  </ModelVariables>"))
    out = tmp_path / "out.csv"
    result = run_twin("fmu", "simulate", str(clocked), "--out", str(out), check=True)
    assert "skipping 1 output(s) twin does not exchange: tick (Clock)" in result.stderr
    assert "tick" not in read(out)[0]
    assert json.loads(out.with_suffix(".csv.json").read_text())["skipped"] == ["tick (Clock)"]
