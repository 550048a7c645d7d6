"""`twin fmu validate` exits with the number of problems, FMPy's; twin's own advice is a warning, which
counts only with --strict."""

import zipfile

import pytest

from tests.helpers import run_twin


def rewrite_description(source, target, edit):
    with zipfile.ZipFile(source) as src, zipfile.ZipFile(target, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            dst.writestr(item, data)


def replaced(xml: str, old: str, new: str) -> str:
    assert old in xml, f"the model description has no {old!r}"
    return xml.replace(old, new, 1)


def test_valid_fmu_exits_zero(user_fmu):
    result = run_twin("fmu", "validate", str(user_fmu))
    assert result.returncode == 0, result.stdout
    assert "0 problems" in result.stderr


@pytest.mark.parametrize("old, new, named", [
    ('name="seed" valueReference="1" causality="parameter" variability="fixed"',
     'name="seed" valueReference="1" causality="parameter" variability="continuous"', '"seed"'),
    ('<Unknown index="18"/>', "", "ModelStructure/Outputs"),
])
def test_problems_are_listed_and_counted(user_fmu, tmp_path, old, new, named):
    broken = tmp_path / "broken.fmu"
    rewrite_description(user_fmu, broken, lambda xml: xml.replace(old, new, 1))
    result = run_twin("fmu", "validate", str(broken))
    assert result.returncode >= 1
    assert len(result.stdout.strip().splitlines()) == result.returncode
    assert named in result.stdout
    assert f"{result.returncode} problem" in result.stderr


@pytest.mark.parametrize("old, new, warning", [
    (' description="Steps since the current target appeared"', "",
     'Variable "reaching.steps_since_onset" has no description.'),
    ('<Real unit="1" min="0" max="1" start="0.5"/>', '<Real min="0" max="1" start="0.5"/>',
     'Variable "reaching.p_right" has no unit (unit="1" says it is dimensionless).'),
])
def test_twins_advice_is_a_warning_unless_strict(user_fmu, tmp_path, old, new, warning):
    conformant = tmp_path / "conformant.fmu"
    rewrite_description(user_fmu, conformant, lambda xml: replaced(xml, old, new))
    result = run_twin("fmu", "validate", str(conformant))
    assert result.returncode == 0, result.stdout
    assert result.stdout.strip() == f"warning: {warning}"
    assert "0 problems, 1 warning" in result.stderr
    strict = run_twin("fmu", "validate", "--strict", str(conformant))
    assert strict.returncode == 1 and strict.stdout.strip() == f"problem: {warning}"
    assert "1 problem" in strict.stderr


def test_not_an_fmu_is_a_user_error(tmp_path):
    bogus = tmp_path / "bogus.fmu"
    bogus.write_text("not a zip")
    result = run_twin("fmu", "validate", str(bogus))
    assert result.returncode == 1
    assert result.stderr.strip() == f"twin: error: {bogus} is not an FMU (not a ZIP archive)"
