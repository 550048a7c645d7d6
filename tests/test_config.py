"""Scenario configuration files: the shipped ones are the defaults; bad ones are refused, naming the field."""

import importlib.util
import sys
from dataclasses import asdict

import pytest

import fmus
from tests.helpers import REPO, run_twin
from twin import config as configuration
from twin import scenarios
from twin.config import ConfigError
from twin.scenarios import get as scenario_plugin

NAMES = scenarios.names()


@pytest.mark.parametrize("name", NAMES)
def test_shipped_config_files_are_the_defaults(name):
    cls = scenario_plugin(name)
    path = REPO / "configs" / f"{name}.toml"
    assert path.read_text() == cls.default_file(), f"configs/{name}.toml is stale: twin config show {name}"
    assert configuration.load(cls.config_class, path, name) == cls.config_class()


@pytest.mark.parametrize("name", NAMES)
def test_fmu_defaults_agree_with_the_scenario_defaults(name):
    spec = importlib.util.spec_from_file_location("ub_variables", fmus.SOURCE_DIR / "UserBehaviour" / "variables.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    starts = {v.name: v.start for v in module.variables() if v.start is not None}
    for variable, value in scenario_plugin(name).config_class().fmu_start_values().items():
        if variable not in ("scenario", "seed", "control_period"):
            assert starts[variable] == pytest.approx(value), variable


def write(tmp_path, name, edit):
    path = tmp_path / "bad.toml"
    path.write_text(edit(scenario_plugin(name).default_file()))
    return path


@pytest.mark.parametrize("name, edit, message", [
    ("hallway", lambda t: t.replace("[people]", "[peeple]"), "unknown section [peeple] (did you mean [people]?)"),
    ("hallway", lambda t: t.replace("speed_mean =", "speed_maen ="), "unknown field 'people.speed_maen' "
                                                                    "(did you mean 'people.speed_mean'?)"),
    ("hallway", lambda t: t.replace("pedestrians = 0", "pedestrians = 7"), "field 'people.pedestrians' must be at "
                                                                          "most 5, got 7"),
    ("hallway", lambda t: t.replace("width = 2.4", 'width = "wide"'), "field 'corridor.width' must be a number"),
    ("hallway", lambda t: t.replace("steps = 900", "steps = 9.5"), "field 'run.steps' must be a whole number"),
    ("hallway", lambda t: t.replace("goal_x = 27.0", "goal_x = 40.0"), "field 'robot.goal_x'"),
    ("hallway", lambda t: t.replace("count_weights = [", "count_weights = [0.1, "), "field 'people.count_weights' must "
                                                                                  "be a list of 5 numbers"),
    ("home", lambda t: t.replace('sparsity = "moderate"', 'sparsity = "extreme"'),
     "field 'feedback.sparsity' must be one of 'light', 'moderate', 'heavy'"),
    ("home", lambda t: t.replace("[0.999, 0.0005, 0.0005]", "[0.9, 0.0005, 0.0005]", 1),
     "field 'person.intent_transition' row 0 must sum to 1"),
    ("home", lambda t: t.replace("reward_success = 10.0", "reward_success = true"),
     "field 'reward.reward_success' must be a number"),
    ("reaching", lambda t: t.replace("p_right = 0.5", "p_right = 1.5"), "field 'targets.p_right' must be at most 1"),
    ("reaching", lambda t: t.replace('scenario = "reaching"', 'scenario = "home"'), "configures the home scenario"),
    ("reaching", lambda t: t + "\n[run\n", "not valid TOML"),
])
def test_bad_files_are_refused_naming_the_field(tmp_path, user_fmu, name, edit, message):
    path = write(tmp_path, name, edit)
    result = run_twin("run", name, "--config", str(path), "--steps", "1")
    assert result.returncode == 1
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1, result.stderr


def test_a_config_file_names_its_scenario(tmp_path, user_fmu):
    path = write(tmp_path, "hallway", lambda t: t.replace("steps = 900", "steps = 20"))
    result = run_twin("run", "--config", str(path), "--summary-json", str(tmp_path / "s.json"), check=True)
    assert result.stdout.startswith("hallway: 20 steps")
    assert run_twin("config", "check", str(path)).returncode == 0


def test_flags_override_the_file_and_are_checked():
    cls = scenario_plugin("reaching")
    config = cls.configure(None, steps=10, seed=3, p_right=0.2)
    assert (config.steps, config.seed, config.p_right) == (10, 3, 0.2)
    with pytest.raises(Exception, match="--sparsity does not apply to the reaching scenario"):
        cls.configure(None, sparsity="heavy")
    with pytest.raises(ConfigError, match="field 'feedback.sparsity'"):
        scenario_plugin("home").configure(None, sparsity="none")


def test_dump_round_trips_a_changed_config(tmp_path):
    cls = scenario_plugin("home")
    changed = configuration.replace(cls.config_class(), sparsity="heavy", steps=77)
    path = tmp_path / "home.toml"
    path.write_text(configuration.dump(changed, "home", "test"))
    assert asdict(configuration.load(cls.config_class, path, "home")) == asdict(changed)
