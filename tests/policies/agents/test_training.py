"""CI-sized training: on fixed seeds a short run beats the random policy on each scenario, by the margin
stated here, measured as `twin eval` measures it (the real co-simulation, the same seeds for both)."""

import json

import pytest

from tests.helpers import run_twin

# scenario -> training flags, evaluation episodes, the episode-return margin over random
# (measured on this machine, 2026-12: reaching -0.03 vs -0.96, hallway -1.97 vs -5.37, home see below)
CASES = {
    "reaching": (["--steps", "4000", "--belief-episodes", "1"], 2, 0.5),
    "hallway": (["--steps", "3000", "--belief-episodes", "1"], 3, 2.0),
    "home": (["--steps", "2048", "--belief-episodes", "2"], 2, 10.0),
}


def mean_return(folder, episodes, *policy):
    out = folder / f"eval{'-'.join(policy)}.json"
    run_twin("eval", str(folder), "--episodes", str(episodes), *policy, "--json", str(out), check=True, timeout=600)
    return json.loads(out.read_text())["mean"]["episode_return"]


@pytest.mark.parametrize("scenario", CASES)
def test_a_short_run_beats_the_random_policy(tmp_path, user_fmu, scenario):
    flags, episodes, margin = CASES[scenario]
    folder = tmp_path / scenario
    result = run_twin("train", scenario, *flags, "--eval-every", "1000000", "--out", str(folder), check=True,
                      timeout=900)
    assert "learning curve" in result.stdout
    for name in ("agent.json", "config.toml", "model.zip", "belief.pt", "learning_curve.png"):
        assert (folder / name).is_file(), name
    assert list((folder / "checkpoints").glob("model_*_steps.zip")) and list((folder / "tb").rglob("events.*"))
    agent, random = mean_return(folder, episodes), mean_return(folder, episodes, "--policy", "random")
    assert agent > random + margin, (agent, random)
