"""A scenario's contract names every user-model output the scenario reads, and only those cross: with the user's
outputs limited to the contract's (the default), a run's summary (its metrics, the demonstrator's labels among
them), the env's infos and rewards and the task's ground truth are what they are with all of the model's outputs."""

from __future__ import annotations

import pytest

from twin import scenarios
from twin.scenarios.core import Scenario
from twin.scenarios.run import RunOptions, run_scenario

# Figures of a run that are not the user model's doing (times), and the hash, over every output that crossed.
UNCOMPARED = {"wall_time_s", "real_time_factor", "steps_per_second", "trajectory_sha256"}
STEPS = {"reaching": 600, "hallway": 900, "home": 1200}


@pytest.fixture
def everything(monkeypatch):
    """After apply(), every run's user participant reports all of the model's outputs, as before part 6 of
    issue 13 (by default only the contract's cross)."""
    specs = Scenario.specs

    def all_outputs(self, *args, **kwargs):
        result = specs(self, *args, **kwargs)
        for spec in result:
            if spec.name == "user":
                del spec.config["outputs"]
        return result

    def apply():
        monkeypatch.setattr(Scenario, "specs", all_outputs)

    return apply


def _figures(summary):
    return {k: v for k, v in summary.items() if k not in UNCOMPARED}


@pytest.mark.parametrize("name", ["reaching", "hallway", "home"])
def test_a_run_reads_only_the_contract(name, everything, user_fmu):
    options = RunOptions(scenario=name, steps=STEPS[name])
    only = run_scenario(options, quiet=True)
    everything()
    full = run_scenario(options, quiet=True)
    assert only["status"] == "completed"
    assert _figures(only) == _figures(full)


def _episode(name, steps, seed=3):
    cls = scenarios.get(name)
    env = cls.env(config=cls.configure(steps=steps))
    task = cls.make_task(env.config)
    intents = [task.intents(target) for target in getattr(task, "targets", ("intent",))]
    env.action_space.seed(seed)
    trace = []
    try:
        _, info = env.reset(seed=seed)
        trace.append(info)
        done = False
        while not done:
            _, reward, terminated, truncated, info = env.step(env.action_space.sample())
            user = env.master.outputs["user"]
            trace.append((reward, info, [i.truth(user) for i in intents], len(user)))
            done = terminated or truncated
    finally:
        env.close()
    return trace


@pytest.mark.parametrize("name", ["reaching", "hallway", "home"])
def test_the_env_and_the_task_read_only_the_contract(name, everything, user_fmu):
    only = _episode(name, 150)
    everything()
    full = _episode(name, 150)
    outputs = len(scenarios.get(name).contract().outputs)
    assert [step[-1] for step in only[1:]] == [outputs] * (len(only) - 1)  # only those crossed
    assert [step[-1] for step in full[1:]] == [108] * (len(full) - 1)  # all three profiles' outputs
    assert [step[:-1] for step in only[1:]] == [step[:-1] for step in full[1:]]
    assert only[0] == full[0]


def test_only_the_contracts_outputs_cross(user_fmu):
    for name in ("reaching", "hallway", "home"):
        cls = scenarios.get(name)
        (user,) = [s for s in cls(cls.config_class(), user_fmu).specs({}) if s.name == "user"]
        assert user.config["outputs"] == [v.name for v in cls.contract().outputs]


def test_a_plug_in_that_declares_nothing_has_a_partial_contract_and_gets_every_output(oscillator_fmu):
    from tests.scenarios.tracking.scenario import TrackingScenario

    contract = TrackingScenario.contract()
    assert not contract.complete and contract.model == "Oscillator"
    (user,) = [s for s in TrackingScenario(TrackingScenario.config_class(), oscillator_fmu).specs({})
               if s.name == "user"]
    assert "outputs" not in user.config
    assert [v.name for v in contract.outputs] == ["x"] and {v.name for v in contract.parameters} == \
        {"x0", "stiffness", "damping"}


def test_a_plug_in_whose_model_fmus_does_not_keep_gets_every_output(oscillator_fmu):
    from tests.scenarios.tracking.scenario import TrackingScenario

    class Elsewhere(TrackingScenario):
        fmu_model = "OscillatorFromElsewhere"

    (user,) = [s for s in Elsewhere(Elsewhere.config_class(), oscillator_fmu).specs({}) if s.name == "user"]
    assert "outputs" not in user.config and "optional" not in user.config
