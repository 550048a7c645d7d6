"""A scenario's contract with its user model: built from UserBehaviour's own definitions, checked against FMUs
by `twin fmu check` (one line per problem, exit code = their count) and by `twin run --fmu` before it runs;
a map renames an FMU's variables onto the contract's."""

from __future__ import annotations

import json
import re

import pytest

from tests.fmu.test_validate import replaced, rewrite_description
from tests.helpers import run_summary, run_twin
from twin import scenarios
from twin.errors import TwinError
from twin.fmu.contract import check, load_map
from twin.fmu.participant import read_fmu

SCENARIOS = ("reaching", "hallway", "home")


def _variables():
    """UserBehaviour's variable list, from variables.py (tests/fmu/test_user_behaviour.py checks that the
    model description the contract is read from is what it generates)."""
    import importlib.util
    import sys

    from fmus import SOURCE_DIR

    spec = importlib.util.spec_from_file_location("user_behaviour_variables",
                                                  SOURCE_DIR / "UserBehaviour" / "variables.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return {v.name: v for v in module.variables()}


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_contract_is_userbehaviours_own_definitions(name):
    defined = _variables()
    contract = scenarios.get(name).contract()
    assert contract.complete and contract.parameters and contract.inputs and contract.outputs
    for v in contract.variables:
        source = defined[v.name]
        assert (v.causality, v.description) == (source.causality, source.description)
        assert v.type == ("Enumeration" if source.kind != source.type else source.type)
        assert v.unit == (source.unit or ("1" if source.type == "Real" else None))
    assert {v.name for v in contract.parameters} == set(scenarios.get(name).config_class().fmu_start_values())
    assert contract.optional == ["scenario", "control_period"] + (["home.request_target"] if name == "home" else [])


def test_each_scenario_reads_only_its_own_profile():
    for name in SCENARIOS:
        outputs = [v.name for v in scenarios.get(name).contract().outputs]
        assert all(o.startswith(f"{name}.") for o in outputs), outputs
    assert len(scenarios.get("reaching").contract().outputs) == 9


def test_the_contract_as_json(tmp_path):
    result = run_twin("fmu", "contract", "hallway", "--json", check=True)
    data = json.loads(result.stdout)
    assert data["scenario"] == "hallway" and data["model"] == "UserBehaviour" and data["complete"]
    sound = next(v for v in data["inputs"] if v["name"] == "hallway.sound")
    assert sound["type"] == "Enumeration" and sound["declared_type"] == "Sound" and sound["items"]["hello"] == 2
    assert sound["when"] == "set every step, before fmi2DoStep"
    seed = next(v for v in data["parameters"] if v["name"] == "seed")
    assert seed == {"name": "seed", "causality": "parameter", "type": "Integer", "min": 0, "start": 0,
                    "description": seed["description"], "optional": False,
                    "when": "set once, before fmi2EnterInitializationMode"}


def test_userbehaviour_fits_every_contract(user_fmu):
    for name in SCENARIOS:
        result = run_twin("fmu", "check", str(user_fmu), "--scenario", name)
        assert result.returncode == 0 and result.stdout == "", result.stdout + result.stderr
        assert f"0 problems against the {name} contract" in result.stderr


# (the edit to the model description, the line `twin fmu check` prints for it)
BREAKAGES = [
    ('name="reaching.hand_x"', 'name="reaching.hand_right"', "reaching.hand_x: missing (a Real input in su)"),
    ('name="reaching.touch" valueReference="13" causality="input"',
     'name="reaching.touch" valueReference="13" causality="local"',
     "reaching.touch: causality is local, the contract's is input"),
    ('<Real unit="su"/></ScalarVariable>', '<Integer/></ScalarVariable>',
     "reaching.target_x: type is Integer, the contract's is Real"),
    ('<Real unit="su" start="0.0"/>', '<Real unit="m" start="0.0"/>',
     "reaching.hand_x: unit is m, the contract's is su"),
    ('<Real unit="1" min="0" max="1" start="0.5"/>', '<Real unit="1" min="0" max="0.9" start="0.5"/>',
     "reaching.p_right: range is 0..0.9, narrower than the contract's 0..1, which the twin may set"),
]


@pytest.mark.parametrize("old, new, line", BREAKAGES)
def test_a_broken_fmu_has_its_problem_listed(user_fmu, tmp_path, old, new, line):
    broken = tmp_path / "broken.fmu"
    rewrite_description(user_fmu, broken, lambda xml: replaced(xml, old, new))
    result = run_twin("fmu", "check", str(broken), "--scenario", "reaching")
    assert result.stdout.splitlines() == [line] and result.returncode == 1, result.stdout + result.stderr
    assert "1 problem against the reaching contract" in result.stderr
    assert run_twin("fmu", "check", str(broken), "--scenario", "home").returncode == 0  # home reads none of them


def test_problems_are_counted(user_fmu, tmp_path):
    broken = tmp_path / "broken.fmu"

    def edit(xml):
        for old, new, _ in BREAKAGES[:3]:
            xml = replaced(xml, old, new)
        return xml.replace('name="reaching.isi_end"', 'name="isi_end"')

    rewrite_description(user_fmu, broken, edit)
    result = run_twin("fmu", "check", str(broken), "--scenario", "reaching")
    assert result.returncode == len(result.stdout.splitlines()) == 4, result.stdout
    assert "reaching.isi_end: missing (a Boolean output)" in result.stdout


def test_run_refuses_a_mismatch_in_one_line(user_fmu, tmp_path):
    broken = tmp_path / "broken.fmu"
    rewrite_description(user_fmu, broken, lambda xml: xml.replace('name="reaching.', 'name="r.'))
    result = run_twin("run", "reaching", "--steps", "5", "--fmu", str(broken))
    assert result.returncode == 1 and "Traceback" not in result.stderr
    (line,) = result.stderr.splitlines()
    assert re.fullmatch(r"twin: error: broken\.fmu does not fit the reaching contract, 18 problems: "
                        r"reaching\.episode_steps: missing \(an Integer parameter\); .*; and 15 more "
                        r"\(twin fmu check .*broken\.fmu --scenario reaching lists them\)", line), line


def _renamed(user_fmu, tmp_path):
    """UserBehaviour with the reaching contract's variables in CamelCase (the C code goes by value reference),
    and the map back."""
    contract = scenarios.get("reaching").contract()
    names = {v.name: "".join(part.title() for part in re.split(r"[._]", v.name)) for v in contract.variables
             if v.name.startswith("reaching.")}

    def edit(xml):
        for ours, theirs in names.items():
            xml = replaced(xml, f'name="{ours}"', f'name="{theirs}"')
        return xml

    fmu = tmp_path / "Renamed.fmu"
    rewrite_description(user_fmu, fmu, edit)
    mapping = tmp_path / "map.toml"
    mapping.write_text("[variables]\n" + "".join(f'"{ours}" = "{theirs}"\n' for ours, theirs in names.items()))
    return fmu, mapping, names


def test_a_map_renames_the_fmus_variables_onto_the_contract(user_fmu, tmp_path):
    fmu, mapping, names = _renamed(user_fmu, tmp_path)
    assert names["reaching.hand_x"] == "ReachingHandX"
    without = run_twin("fmu", "check", str(fmu), "--scenario", "reaching")
    assert without.returncode == len(names) == 18
    assert "reaching.hand_x: missing (a Real input in su)" in without.stdout
    result = run_twin("fmu", "check", str(fmu), "--scenario", "reaching", "--map", str(mapping))
    assert result.returncode == 0 and result.stdout == "", result.stdout
    contract = scenarios.get("reaching").contract()
    assert check(read_fmu(fmu), contract, load_map(mapping)).problems == []


def test_a_renamed_fmu_with_its_map_plays_the_same_trajectory(user_fmu, tmp_path):
    fmu, mapping, _ = _renamed(user_fmu, tmp_path)
    ours = run_summary(tmp_path, "reaching", "--steps", "300")
    theirs = run_summary(tmp_path, "reaching", "--steps", "300", "--fmu", str(fmu), "--map", str(mapping))
    assert theirs["status"] == "completed" and theirs["targets_presented"] >= 1
    assert theirs["trajectory_sha256"] == ours["trajectory_sha256"]
    refused = run_twin("run", "reaching", "--steps", "5", "--fmu", str(fmu))
    assert refused.returncode == 1 and "does not fit the reaching contract, 18 problems" in refused.stderr


def test_a_model_without_the_optional_parameters_runs(user_fmu, tmp_path):
    single = tmp_path / "Single.fmu"  # a one-profile model: no selector, steps at the communication step

    def edit(xml):
        xml = replaced(xml, 'name="scenario"', 'name="profile"')
        return replaced(xml, 'name="control_period"', 'name="period"')

    rewrite_description(user_fmu, single, edit)
    result = run_twin("fmu", "check", str(single), "--scenario", "reaching")
    assert result.returncode == 0, result.stdout
    assert "optional, not in it: scenario, control_period" in result.stderr
    summary = run_summary(tmp_path, "reaching", "--steps", "200", "--fmu", str(single))
    assert summary["status"] == "completed"


@pytest.mark.parametrize("text, message", [
    ("[variables\n", "is not TOML"),
    ('[variables]\n"reaching.hand_x" = "NoSuchVariable"\n', "the map names 'NoSuchVariable', which "),
    ('[variables]\n"reaching.hand" = "reaching.hand_x"\n', "the map renames 'reaching.hand', which the reaching "
                                                          "contract has not got"),
    ('[variables]\n"reaching.hand_x" = 3\n', "a map is a [variables] table"),
    ('[names]\n"a" = "b"\n', "a map has one table, [variables]"),
])
def test_a_bad_map_is_one_line(user_fmu, tmp_path, text, message):
    mapping = tmp_path / "map.toml"
    mapping.write_text(text)
    for args in (("fmu", "check", str(user_fmu), "--scenario", "reaching", "--map", str(mapping)),
                 ("run", "reaching", "--steps", "5", "--fmu", str(user_fmu), "--map", str(mapping))):
        result = run_twin(*args)
        assert result.returncode == 1 and "Traceback" not in result.stderr, result.stderr
        (line,) = result.stderr.splitlines()
        assert message in line, line


def test_other_bad_input_is_one_line(user_fmu, tmp_path):
    for args in (("fmu", "check", str(user_fmu), "--scenario", "kitchen"),
                 ("fmu", "check", str(tmp_path / "none.fmu"), "--scenario", "reaching"),
                 ("fmu", "check", str(user_fmu), "--scenario", "reaching", "--map", str(tmp_path / "none.toml")),
                 ("fmu", "contract", "kitchen"),
                 ("run", "reaching", "--map", str(tmp_path / "none.toml"))):
        result = run_twin(*args)
        assert result.returncode != 0 and len(result.stderr.splitlines()) == 1, (args, result.stderr)
        assert "Traceback" not in result.stderr


def test_a_name_the_model_has_not_got_is_refused():
    from twin.fmu.contract import build

    with pytest.raises(TwinError, match="the reaching scenario uses 'reaching.elbow', which UserBehaviour has not got"):
        build("reaching", "UserBehaviour", {}, ["reaching.elbow"], [])
