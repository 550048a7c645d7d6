"""An FMI 3.0 user model plays every scenario: UserBehaviour built as FMI 3.0 (fmus/UserBehaviour/fmi3, the
same C code over fmi3_cs.c) fits each contract and gives the FMI 2.0 build's trajectory, bit for bit."""

import pytest

from tests.helpers import run_summary, run_twin


def test_the_fmi3_build_is_an_fmi3_fmu_fmpy_validates(user_fmu3):
    import fmpy
    from fmpy.validation import validate_fmu

    description = fmpy.read_model_description(str(user_fmu3))
    assert description.fmiVersion == "3.0"
    assert {v.type for v in description.modelVariables} == {"Float64", "Int32", "Boolean", "Enumeration"}
    assert validate_fmu(str(user_fmu3)) == []


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["reaching", "hallway", "home"])
def test_it_fits_the_contract_and_plays_the_fmi2_trajectory(user_fmu3, scenario, tmp_path):
    check = run_twin("fmu", "check", str(user_fmu3), "--scenario", scenario)
    assert check.returncode == 0 and check.stdout == "", check.stdout
    fmi2 = run_summary(tmp_path, scenario, "--steps", "300")
    fmi3 = run_summary(tmp_path, scenario, "--steps", "300", "--fmu", str(user_fmu3))
    assert fmi3["status"] == "completed"
    assert fmi3["trajectory_sha256"] == fmi2["trajectory_sha256"]
