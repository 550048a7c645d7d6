"""UserBehaviour.fmu: FMI conformance and the reaching profile's behaviour."""

import math
import re

import fmpy
import pytest
from fmpy.fmi1 import FMICallException

import fmus
from tests.fmu.fmi import Fmu

H = 0.02


@pytest.fixture(scope="module")
def fmu(user_fmu):
    return Fmu(user_fmu)


def run(fmu, steps, touch_every=None, **start):
    """Outputs after every step of an instance with the given start values."""
    slave = fmu.started(**start)
    trace = []
    try:
        for n in range(steps):
            present = fmu.get(slave, "reaching.target_present")
            fmu.set(slave, "reaching.touch", bool(present and touch_every and n % touch_every == 0))
            slave.doStep(n * H, H)
            trace.append(fmu.outputs(slave))
    finally:
        slave.terminate()
        slave.freeInstance()
    return trace


# ------------------------------------------------------------------ model description


def test_every_variable_is_documented_with_causality_and_variability(fmu):
    for v in fmu.description.modelVariables:
        assert v.description, v.name
        assert v.causality in ("parameter", "input", "output"), v.name
        assert v.variability in ("fixed", "discrete", "continuous"), v.name


def test_positions_and_times_carry_units(fmu):
    physical = [v for v in fmu.description.modelVariables
                if re.search(r"(hand|target)_[xyz]|target_(offset|height)|control_period", v.name)]
    assert len(physical) == 9
    for v in physical:
        assert v.unit in ("su", "s"), v.name
    su = next(u for u in fmu.description.unitDefinitions if u.name == "su")
    assert su.baseUnit.m == 1 and su.baseUnit.factor == pytest.approx(0.04)


def test_generated_sources_are_current():
    """modelDescription.xml, variables.c and buildDescription.xml are what variables.py makes of the variable list."""
    import importlib.util
    import sys

    spec = importlib.util.spec_from_file_location("user_behaviour_variables",
                                                  fmus.SOURCE_DIR / "UserBehaviour" / "variables.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    for name, text in module.generated().items():
        assert (fmus.SOURCE_DIR / "UserBehaviour" / name).read_text() == text, f"{name} is stale: run variables.py"


def test_value_references_match_the_c_variable_table(fmu):
    table = (fmus.SOURCE_DIR / "UserBehaviour" / "variables.c").read_text()
    in_c = {name: int(vr) for vr, name in re.findall(r'VAR_\w+\((\d+), "([^"]+)"', table)}
    assert in_c == fmu.vr


def test_start_values_in_the_xml_are_the_c_defaults(fmu):
    slave = fmu.slave()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    for v in fmu.description.modelVariables:
        if v.start is not None:
            expected = {"Real": float, "Integer": int, "Enumeration": int}.get(v.type, lambda s: s == "true")(v.start)
            assert fmu.get(slave, v.name) == pytest.approx(expected), v.name
    slave.freeInstance()


# ------------------------------------------------------------------ lifecycle


def test_do_step_before_initialization_is_an_error_not_a_crash(fmu):
    slave = fmu.slave()
    with pytest.raises(FMICallException):
        slave.doStep(0.0, H)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        slave.doStep(0.0, H)
    slave.exitInitializationMode()
    slave.doStep(0.0, H)  # now fine
    slave.terminate()
    with pytest.raises(FMICallException):
        slave.doStep(H, H)
    slave.freeInstance()


def test_wrong_calls_are_rejected(fmu):
    slave = fmu.started()
    with pytest.raises(FMICallException):  # parameters are fixed after initialisation
        fmu.set(slave, "reaching.p_right", 0.9)
    with pytest.raises(FMICallException):  # outputs cannot be set
        fmu.set(slave, "reaching.target_x", 1.0)
    with pytest.raises(FMICallException):  # unknown value reference
        slave.getReal([999])
    with pytest.raises(FMICallException):  # wrong type for the value reference
        slave.getReal([fmu.vr["reaching.target_present"]])
    with pytest.raises(FMICallException):  # a communication point that is not the FMU's time
        slave.doStep(1.0, H)
    with pytest.raises(FMICallException):  # steps must be whole control periods
        slave.doStep(0.0, 0.03)
    slave.freeInstance()


def test_bad_parameters_fail_initialization(fmu):
    slave = fmu.slave()
    slave.setupExperiment(startTime=0.0)
    fmu.set(slave, "reaching.p_right", 1.5)
    slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        slave.exitInitializationMode()
    slave.freeInstance()


def test_wrong_guid_is_refused(fmu, tmp_path):
    from fmpy.fmi2 import FMU2Slave

    fmpy.extract(str(fmu.path), str(tmp_path))
    slave = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=str(tmp_path),
                      modelIdentifier="UserBehaviour")
    with pytest.raises(Exception, match="instantiate"):
        slave.instantiate()


def test_two_instances_live_side_by_side(fmu):
    a, b = fmu.started("a", seed=1), fmu.started("b", seed=2)
    for n in range(120):
        a.doStep(n * H, H)
        if n < 60:
            b.doStep(n * H, H)
    assert fmu.get(a, "reaching.step_count") == 120
    assert fmu.get(b, "reaching.step_count") == 60
    a.freeInstance()
    b.freeInstance()


def test_instantiate_free_instantiate(fmu):
    """An instance made after another was freed starts afresh: the same outputs after the same steps."""
    runs = []
    for _ in range(3):
        slave = fmu.started(seed=4)
        for n in range(30):
            slave.doStep(n * H, H)
        runs.append(fmu.outputs(slave))
        slave.terminate()
        slave.freeInstance()
    assert runs[0]["reaching.step_count"] == 30
    assert runs[0] == runs[1] == runs[2]


def test_reset_returns_to_start_values(fmu):
    slave = fmu.started(seed=5)
    for n in range(60):
        slave.doStep(n * H, H)
    slave.reset()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    assert fmu.get(slave, "seed") == 1
    slave.exitInitializationMode()
    assert fmu.get(slave, "reaching.step_count") == 0
    slave.freeInstance()


def test_fmu_state_restores_outputs_exactly(fmu):
    slave = fmu.started(seed=7)
    for n in range(40):
        slave.doStep(n * H, H)
    state = slave.getFMUstate()
    after = []
    for n in range(40, 400):
        slave.doStep(n * H, H)
        after.append(fmu.outputs(slave))
    slave.setFMUstate(state)
    replay = []
    for n in range(40, 400):
        slave.doStep(n * H, H)
        replay.append(fmu.outputs(slave))
    assert replay == after
    blob = slave.serializeFMUstate(state)
    slave.freeFMUstate(state)
    restored = slave.deSerializeFMUstate(blob)
    slave.setFMUstate(restored)
    slave.doStep(40 * H, H)  # the state's clock came back with it
    assert fmu.outputs(slave) == after[0]
    slave.freeInstance()


def test_serialized_state_of_another_size_is_refused(fmu):
    slave = fmu.started()
    with pytest.raises(FMICallException):
        slave.deSerializeFMUstate(b"\0" * 16)
    slave.freeInstance()


# ------------------------------------------------------------------ reaching profile


def test_same_seed_same_behaviour_other_seed_other_behaviour(fmu):
    a = run(fmu, 3000, seed=3)
    b = run(fmu, 3000, seed=3)
    c = run(fmu, 3000, seed=4)
    assert a == b
    def positions(trace):
        return [(o["reaching.target_x"], o["reaching.target_z"]) for o in trace]

    assert positions(a) != positions(c)


def test_timing_of_targets_and_intervals(fmu):
    trace = run(fmu, 1200)
    present = [o["reaching.target_present"] for o in trace]
    runs, current, count = [], present[0], 0
    for p in present:
        if p == current:
            count += 1
        else:
            runs.append((current, count))
            current, count = p, 1
    # Untouched targets stay 200 steps; the ISI is 50 (the first one less one: step 0 is its first step).
    assert runs[0] == (False, 49)
    assert all(n == 200 for p, n in runs[1:] if p)
    assert all(n == 50 for p, n in runs[1:] if not p)
    isi_ends = [n for n, o in enumerate(trace) if o["reaching.isi_end"]]
    assert all(present[n + 1] and not present[n] for n in isi_ends)


def test_touch_reward_decays_with_steps_since_onset(fmu):
    trace = run(fmu, 800, touch_every=7)
    touches = [o for o in trace if o["reaching.reward_touch"] > 0]
    assert touches
    steps = [round((1 - o["reaching.reward_touch"]) / 0.001) for o in touches]
    for o, k in zip(touches, steps):
        assert o["reaching.reward_touch"] == pytest.approx(1 - 0.001 * k)
        assert 1 <= k <= 200
    assert trace[-1]["reaching.targets_touched"] == len(touches)


def test_motion_penalty_is_proportional_to_hand_displacement(fmu):
    slave = fmu.started()
    fmu.set(slave, "reaching.hand_x", 3.0)
    fmu.set(slave, "reaching.hand_z", 4.0)
    slave.doStep(0.0, H)
    assert fmu.get(slave, "reaching.penalty_motion") == pytest.approx(0.0001 * 5.0)
    assert fmu.get(slave, "reaching.reward") == pytest.approx(-0.0005)
    slave.doStep(H, H)
    assert fmu.get(slave, "reaching.penalty_motion") == 0.0
    slave.freeInstance()


def binomial_bound(n: int, p: float, sigmas: float = 4.5) -> float:
    return sigmas * math.sqrt(max(p * (1 - p), 1e-12) / n)


@pytest.mark.parametrize("p_right", [0.0, 0.2, 0.5, 0.9, 1.0])
def test_curriculum_frequencies_are_within_binomial_bounds(fmu, p_right):
    # One-step targets and intervals give thousands of draws per episode half.
    phases = {1: [], 2: []}
    for seed in range(3):
        slave = fmu.started(seed=seed, reaching__p_right=p_right, reaching__episode_steps=8000,
                            reaching__max_target_steps=1, reaching__isi_steps=1)
        slave.doStep(0.0, H)
        for n in range(1, 8000):
            if fmu.get(slave, "reaching.steps_since_onset") == 0 and fmu.get(slave, "reaching.target_present"):
                phases[fmu.get(slave, "reaching.curriculum_phase")].append(
                    (fmu.get(slave, "reaching.target_x"), fmu.get(slave, "reaching.target_y"),
                     fmu.get(slave, "reaching.target_z")))
            slave.doStep(n * H, H)
        slave.freeInstance()
    for phase, expected_right in ((1, 0.5), (2, p_right)):
        draws = phases[phase]
        assert len(draws) > 5000
        assert {(abs(x), y, abs(z)) for x, y, z in draws} == {(9.0, 9.0, 9.0)}
        right = sum(x > 0 for x, _, _ in draws) / len(draws)
        front = sum(z > 0 for _, _, z in draws) / len(draws)
        assert abs(right - expected_right) <= binomial_bound(len(draws), expected_right), (phase, right)
        assert abs(front - 0.5) <= binomial_bound(len(draws), 0.5), (phase, front)
