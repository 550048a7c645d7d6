"""examples/user_models/reaching_python: the reaching person written in Python and exported with pythonfmu,
built by the command its README gives. It fits the reaching contract, FMPy's validation passes it, it plays
the C model's episode bit for bit (the same random numbers), and over several episodes its curriculum draws
the study's target frequencies as UserBehaviour.fmu does, within binomial bounds."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import REPO, run_summary, run_twin
from twin.recording import read_recording

pytest.importorskip("pythonfmu")
stats = pytest.importorskip("scipy.stats")

SOURCE = REPO / "examples" / "user_models" / "reaching_python" / "reaching_person.py"
ALPHA = 0.001  # a bound fails by chance once in a thousand for a faithful model


def build(script: Path, out: Path) -> Path:
    """The README's build command, verbatim: pythonfmu build -f SCRIPT -d DIR."""
    result = subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(script), "-d", str(out)],
                            capture_output=True, text=True, timeout=120, cwd=out)
    assert result.returncode == 0, result.stdout + result.stderr
    return out / "ReachingPerson.fmu"


@pytest.fixture(scope="module")
def person(tmp_path_factory) -> Path:
    return build(SOURCE, tmp_path_factory.mktemp("reaching-python"))


def test_the_readme_gives_the_build_command_the_tests_use():
    readme = (SOURCE.parent / "README.md").read_text()
    assert "pythonfmu build -f reaching_person.py -d build/" in readme


def test_it_fits_the_reaching_contract_and_fmpys_validation(person):
    check = run_twin("fmu", "check", str(person), "--scenario", "reaching")
    assert check.returncode == 0, check.stdout + check.stderr
    assert "ReachingPerson.fmu: 0 problems against the reaching contract" in check.stdout + check.stderr
    validate = run_twin("fmu", "validate", str(person))
    assert validate.returncode == 0, validate.stdout + validate.stderr
    assert "ReachingPerson.fmu: 0 problems, 0 warnings" in validate.stdout + validate.stderr


@pytest.mark.slow
def test_it_plays_the_c_models_episode_bit_for_bit(person, user_fmu, tmp_path):
    """The same seed draws the same targets (the C model's xoshiro256** and seeding, ported), and the scoring
    is the same arithmetic: the run's trajectory hash, which covers every output of every participant each
    tick, is the C model's."""
    for name in ("c", "python", "python8"):
        (tmp_path / name).mkdir()
    args = ("reaching", "--steps", "1200", "--seed", "7", "--p-right", "0.8")
    c = run_summary(tmp_path / "c", *args, "--fmu", str(user_fmu))
    python = run_summary(tmp_path / "python", *args, "--fmu", str(person))
    assert python["targets_presented"] == c["targets_presented"] > 10
    assert python["trajectory_sha256"] == c["trajectory_sha256"]
    other_seed = run_summary(tmp_path / "python8", "reaching", "--steps", "1200", "--seed", "8", "--p-right", "0.8",
                             "--fmu", str(person))
    assert other_seed["trajectory_sha256"] != python["trajectory_sha256"]


def test_bad_parameters_end_in_one_line(person, tmp_path):
    result = run_twin("fmu", "simulate", str(person), "--stop-time", "1", "--step", "0.02", "--start", "scenario=2",
                      "--out", str(tmp_path / "x.csv"))
    assert result.returncode == 1
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    # with the model's own reason: twin instantiates it with logging on, which pythonfmu needs to log at all
    assert "ValueError('scenario 2 is not a profile of this model (1 reaching)')" in result.stderr


# ---------------------------------------------------------------------- the curriculum's statistics

EPISODE_STEPS, P_RIGHT, EPISODES = 2000, 0.8, 5  # about 16 targets a half-episode: 80 a phase


def targets(recording) -> list[tuple[int, float, float]]:
    """(curriculum phase, x, z) of every target an episode presented, from its recording."""
    shown, previous = [], 0
    for tick in sorted(recording.outputs):
        user = recording.outputs[tick]["user"]
        if user["reaching.targets_presented"] > previous:
            shown.append((user["reaching.curriculum_phase"], user["reaching.target_x"], user["reaching.target_z"]))
        previous = user["reaching.targets_presented"]
    return shown


def curriculum(fmu: Path, seeds, folder: Path) -> list[tuple[int, float, float]]:
    shown = []
    for seed in seeds:
        record = folder / f"{fmu.stem}-{seed}.mcap"
        run_twin("run", "reaching", "--fmu", str(fmu), "--steps", str(EPISODE_STEPS), "--seed", str(seed),
                 "--p-right", str(P_RIGHT), "--record", str(record), check=True)
        episode = targets(read_recording(record))
        # the episode's halves: phase 1 until step EPISODE_STEPS / 2, then phase 2, never back
        assert [phase for phase, _, _ in episode] == sorted(phase for phase, _, _ in episode)
        shown += episode
        record.unlink()
    return shown


def right(shown, phase: int, axis: int) -> tuple[int, int]:
    """(targets at +9, targets) on an axis (1 x, 2 z) in a curriculum phase."""
    values = [target[axis] for target in shown if target[0] == phase]
    assert set(values) <= {9.0, -9.0}
    return sum(v > 0 for v in values), len(values)


@pytest.mark.slow
def test_the_curricula_draw_the_studys_frequencies_alike(person, user_fmu, tmp_path):
    """Each model over EPISODES episodes of its own seeds (disjoint, so the samples are independent): x = +9
    at the rate 0.5 in the first half and p_right in the second, z = +9 at 0.5 throughout, each within a
    two-sided binomial bound at ALPHA; and the two models' counts alike by Fisher's exact test at ALPHA. The
    bounds have the power to fail: a curriculum that kept 0.5 in the second half is rejected."""
    python = curriculum(person, range(100, 100 + EPISODES), tmp_path)
    c = curriculum(user_fmu, range(200, 200 + EPISODES), tmp_path)
    for model, shown in (("python", python), ("C", c)):
        for phase, axis, p in ((1, 1, 0.5), (2, 1, P_RIGHT), (1, 2, 0.5), (2, 2, 0.5)):
            k, n = right(shown, phase, axis)
            assert n >= 60, (phase, axis, n)
            test = stats.binomtest(k, n, p)
            low, high = test.proportion_ci(1 - ALPHA)
            print(f"{model}: phase {phase} {'xz'[axis - 1]} = +9 in {k}/{n} = {k / n:.3f} (99.9% CI {low:.3f}-"
                  f"{high:.3f}; p={p}: binomial p-value {test.pvalue:.3f})")
            assert test.pvalue > ALPHA, f"phase {phase}, axis {'xz'[axis - 1]}: {k} of {n} at +9, p={p}: {test}"
        k, n = right(shown, 2, 1)
        assert stats.binomtest(k, n, 0.5).pvalue < ALPHA  # the power: no skew would be told apart
    for phase, axis in ((1, 1), (2, 1), (1, 2), (2, 2)):
        (k1, n1), (k2, n2) = right(python, phase, axis), right(c, phase, axis)
        odds, pvalue = stats.fisher_exact([[k1, n1 - k1], [k2, n2 - k2]])
        print(f"phase {phase} {'xz'[axis - 1]} = +9: python {k1}/{n1}, C {k2}/{n2}, Fisher p={pvalue:.3f}")
        assert pvalue > ALPHA, f"phase {phase}, axis {'xz'[axis - 1]}: python {k1}/{n1}, C {k2}/{n2}, p={pvalue}"
    # the halves hold about as many targets in both models (each is EPISODE_STEPS / 2 steps of the same task)
    for phase in (1, 2):
        n1, n2 = right(python, phase, 1)[1], right(c, phase, 1)[1]
        assert abs(n1 - n2) <= 0.1 * max(n1, n2), (phase, n1, n2)
