"""CI-sized training: on fixed seeds a short run beats the random policy by the margin stated here, measured
as `twin eval` measures it (the real co-simulation, the same seeds for both); a trained agent's folder holds
what the issue asks (SB3 checkpoints, TensorBoard logs, the belief, the config); resuming continues a run.

Reaching races warm-started (--warm-start: the agent cloned from the scripted arm, then PPO): from nothing,
the random policy's flailing touches about one target in two episodes (+0.2 mean return on seeds
1000-1003) and no training that fits in CI beats that (PPO 4000 steps: -0.34; SAC 20000 steps: no touches
yet); the reward is a touch, and the study trains for millions of steps.
"""

import json

import pytest
import torch

from tests.helpers import run_twin

# scenario -> training flags, evaluation episodes, the episode-return margin over random. One env (not
# twin train's default 8): at these budgets 8 envs get rollouts too short to learn from. Measured on this
# machine, 2026-12-14: reaching (warm-started) 23.1 vs -0.96 (1 episode; 24 vs 0 targets touched); cloned from
# one demonstration instead of two, 27.0 vs -0.96 (28 vs 0 targets; 2026-12-24).
RACES = {
    "reaching": (["--warm-start", "--demo-episodes", "1", "--steps", "4096", "--belief-episodes", "1", "--envs", "1"],
                 1, 5.0),
}
# Hallway left the race with commit 2b139b2, in which a guide stops suddenly only while walking, so just ahead
# of a robot that follows: a short PPO run now learns to stand still. On seeds 1000-1002 (twin eval, 3
# episodes; random -5.06): 3,072 steps -8.99, 6,144 steps -8.66, warm-started 3,072 steps -6.36; with the
# earlier user model 3,072 steps made -3.70 (2026-12-22). That a hallway agent trains with its belief and
# plays is tested below; what learning buys in the hallway is the experiments' (docs/results.md).
# Home is not in the race any more. On 2026-12-14 a 1024-decision run beat random 176.9 to 174.4 (3 episodes)
# with 1.67 against 1.00 tasks an episode: by the emotion term every policy collects. With the reward that
# counts tasks (lambda_1 = 10, f_emo centred; docs/results/home.md) the same run, from scratch or cloned from
# the scripted policy, completed no task in 3 episodes and returned -5.9 and -13.1 against random's 6.8
# (training seed 0, 2026-12-17). That a home agent trains, resumes and plays is tested below
# (test_a_home_agent_with_the_studys_mechanisms_...); whether learning pays at home is the experiment's.


def evaluation(folder, episodes, *policy):
    out = folder / f"eval{'-'.join(policy)}.json"
    run_twin("eval", str(folder), "--episodes", str(episodes), *policy, "--json", str(out), check=True, timeout=600)
    return json.loads(out.read_text())["mean"]


def train(folder, scenario, *flags):
    result = run_twin("train", scenario, *flags, "--eval-every", "1000000", "--out", str(folder), check=True,
                      timeout=900)
    assert "learning curve" in result.stdout
    for name in ("agent.json", "config.toml", "model.zip", "learning_curve.png"):
        assert (folder / name).is_file(), name
    assert list((folder / "checkpoints").glob("model_*_steps.zip")) and list((folder / "tb").rglob("events.*"))
    return json.loads((folder / "agent.json").read_text())


@pytest.mark.slow
@pytest.mark.parametrize("scenario", RACES)
def test_a_short_run_beats_the_random_policy(tmp_path, user_fmu, scenario):
    flags, episodes, margin = RACES[scenario]
    folder = tmp_path / scenario
    train(folder, scenario, *flags)
    assert (folder / "belief.pt").is_file()
    agent, random = evaluation(folder, episodes), evaluation(folder, episodes, "--policy", "random")
    assert agent["episode_return"] > random["episode_return"] + margin, (agent, random)
    if scenario == "reaching":
        assert agent["targets_touched"] > 5 * max(random["targets_touched"], 1)


@pytest.mark.slow
def test_a_hallway_agent_trains_with_its_belief_and_plays_an_episode(tmp_path, user_fmu):
    folder = tmp_path / "hallway"
    info = train(folder, "hallway", "--steps", "1024", "--belief-episodes", "1", "--envs", "1")
    assert info["steps"] == 1024 and info["intent_in_state"] and (folder / "belief.pt").is_file()
    mean = evaluation(folder, 1)
    assert mean["steps"] == 900 and mean["policy_decisions"] == 900 and mean["policy_timeouts"] == 0


@pytest.mark.slow
def test_sac_trains_on_reaching_and_its_agent_runs_in_the_twin(tmp_path, user_fmu):
    folder = tmp_path / "sac"
    info = train(folder, "reaching", "--algo", "sac", "--steps", "1000", "--belief-episodes", "1")
    assert info["algo"] == "sac" and info["steps"] == 1000 and info["hyperparameters"]["batch_size"] == 256
    # twin train's defaults: 8 envs in one process, one gradient step per env step collected (the study's ratio)
    assert info["envs"] == 8 and info["hyperparameters"]["gradient_steps"] == -1
    assert (folder / "belief.pt").is_file()
    mean = evaluation(folder, 1)
    assert mean["steps"] == 4000 and mean["policy_decisions"] == 4000 and mean["centering_distance"]["second_half"]


@pytest.mark.slow
def test_a_run_resumes_where_it_stopped(tmp_path, user_fmu):
    folder = tmp_path / "run"
    run_twin("train", "hallway", "--no-intent", "--steps", "128", "--envs", "1", "--eval-every", "1000000",
             "--out", str(folder), check=True)
    first = json.loads((folder / "agent.json").read_text())
    assert first["steps"] == 128 and not (folder / "belief.pt").exists()
    result = run_twin("train", "--resume", str(folder), "--steps", "256", check=True)
    resumed = json.loads((folder / "agent.json").read_text())
    assert resumed["steps"] == 256 and resumed["wall_time_s"] > first["wall_time_s"]
    assert resumed["eval_every"] == 1_000_000  # its schedule kept: no evaluation in the resumed leg either
    assert not (folder / "eval" / "evaluations.npz").exists()
    assert "256 steps" in result.stdout
    again = run_twin("train", "--resume", str(folder), "--steps", "256")
    assert again.returncode == 1 and "has trained 256 steps already" in again.stderr


@pytest.mark.slow
def test_a_home_agent_with_the_studys_mechanisms_and_interruptible_actions_trains_resumes_and_runs(
        tmp_path, user_fmu):
    config = tmp_path / "home.toml"
    text = run_twin("config", "show", "home", check=True).stdout
    assert "\nsteps = 3000\n" in text and "decision_period = 0.0" in text
    # 100 s episodes: the clone of one and DAgger's round of one are fitted in seconds
    config.write_text(text.replace("decision_period = 0.0", "decision_period = 1.0").replace("\nsteps = 3000\n",
                                                                                           "\nsteps = 1000\n"))
    folder = tmp_path / "home"
    run_twin("train", "home", "--no-intent", "--steps", "128", "--envs", "1", "--eval-every", "1000000",
             "--history", "10", "--history-of", "decisions", "--soft-update", "0.5", "--action-embedding",
             "--long-term", "4",
             "--automaton", "--automaton-every", "1", "--learning-rate", "1e-4", "--config", str(config),
             "--warm-start", "--demo-episodes", "1", "--dagger-rounds", "1", "--safe-kl", "1.0", "--safe-from", "clone",
             "--out", str(folder), check=True)
    info = json.loads((folder / "agent.json").read_text())
    assert (info["kl_weight"], info["safe_from"]) == (1.0, "clone")
    assert torch.load(folder / "safe_policy.pt", weights_only=True)["kind"] == "clone"  # resumed with it below
    assert info["hyperparameters"]["learning_rate"] == 1e-4 and (info["warm_start"], info["dagger_rounds"]) == (True, 1)
    assert (info["history"], info["history_of"], info["soft_update"], info["intent_in_state"], info["previous_action"],
            info["long_term"], info["automaton"]) == (10, "decisions", 0.5, False, True, 4, True)
    automaton = json.loads((folder / "automaton.json").read_text())
    assert automaton["rebuilds"] >= 1 and len(automaton["centres"]) >= 1  # rebuilt from the run's decisions
    # two updates: SB3 writes an update's losses out when the next rollout is collected
    run_twin("train", "--resume", str(folder), "--steps", "384", check=True)
    assert json.loads((folder / "agent.json").read_text())["steps"] == 384
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    (log,) = (folder / "tb").iterdir()  # the resumed leg logs on in the first leg's folder
    logged = [EventAccumulator(str(f)).Reload() for f in log.iterdir()]
    kl = [e.step for a in logged if "train/safe_kl_loss" in a.Tags()["scalars"]
          for e in a.Scalars("train/safe_kl_loss")]
    assert kl and min(kl) > 128  # the resumed leg learnt with its pi_safe
    mean = evaluation(folder, 1)
    assert mean["steps"] == 1000 and mean["policy_timeouts"] == 0


def test_the_learning_rate_is_the_scenarios_unless_asked():
    from policies.agents.options import TrainOptions, hyperparameters
    from twin import scenarios

    cls = scenarios.get("home")
    task = cls.make_task(cls.configure(None))
    assert hyperparameters(TrainOptions("home"), task, 10_240)["learning_rate"] == 3e-4
    assert hyperparameters(TrainOptions("home", learning_rate=3e-5), task, 10_240)["learning_rate"] == 3e-5


@pytest.mark.parametrize("args, message", [
    (["home", "--algo", "sac"], "--algo sac does not fit the home scenario's discrete actions"),
    (["reaching", "--algo", "sac", "--soft-update", "0.5"], "--soft-update is this PPO's mechanism"),
    (["reaching", "--algo", "sac", "--long-term", "4"], "--long-term is this PPO's value"),
    (["hallway", "--automaton"], "--automaton judges one discrete decision a step; the hallway scenario's actions "
                                 "are MultiDiscrete"),
    (["home", "--automaton", "--env-processes"], "--automaton learns from every environment's decisions in one"),
    (["reaching", "--algo", "sac", "--automaton"], "--automaton shapes PPO's rewards"),
    (["home", "--soft-update", "0"], "must be within (0, 1], got 0"),
    (["hallway", "--algo", "sac", "--safe-kl", "1"], "--algo sac does not fit"),
    (["reaching", "--algo", "sac", "--safe-kl", "1"], "--safe-kl is a PPO mechanism"),
    ([], "name a scenario to train"),
    (["home", "--gradient-steps", "4"], "--train-freq and --gradient-steps are SAC settings"),
    (["reaching", "--algo", "sac", "--gradient-steps", "0"], "must be positive"),
    (["home", "--steps", "0"], "must be positive"),
    (["home", "--learning-rate", "0"], "must be a positive number, got 0"),
    (["home", "--dagger-rounds", "1"], "--dagger-rounds refines the clone of --warm-start; add --warm-start"),
    (["reaching", "--warm-start", "--dagger-rounds", "2"], "the reaching scenario's cannot (home's can)"),
    (["home", "--warm-start", "--dagger-rounds", "-1"], "must be"),
    (["reaching", "--algo", "sac", "--critic-warmup", "512"], "--critic-warmup holds this PPO's policy still"),
    (["home", "--steps", "512", "--critic-warmup", "512"], "--critic-warmup 512 leaves the policy no decision to "
                                                           "learn from in a run of 512 steps"),
    (["home", "--critic-warmup", "-1"], "must be"),
    (["home", "--safe-kl", "1", "--safe-from", "clone"], "--safe-from clone makes the warm start's clone the KL "
                                                         "term's pi_safe; add --safe-kl and --warm-start"),
    (["home", "--safe-from", "scripted"], "--safe-from is one of demonstrations, clone, got 'scripted'"),
    (["home", "--history-of", "decisions"], "--history-of decisions says what --history's states are; add "
                                            "--history STATES"),
    (["home", "--history", "10", "--history-of", "words"], "invalid choice: 'words'"),
    (["reaching", "--critic-warmup", "512"], "--critic-warmup 512 ends before PPO's first update, after one rollout "
                                             "of"),
])
def test_bad_training_requests_are_one_line_errors(tmp_path, args, message):
    result = run_twin("train", *args, "--out", str(tmp_path / "out"))
    assert result.returncode != 0 and message in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("args, message", [
    ([], "is not a trained agent"),
    (["--steps", "512"], "is not a trained agent"),
    (["--learning-rate", "1e-4", "--warm-start"], "only --steps applies, drop --learning-rate, --warm-start"),
    (["home", "--out", "elsewhere"], "only --steps applies, drop SCENARIO, --out"),
])
def test_a_resume_takes_only_its_steps(args, message):
    """A resumed agent goes on as its agent.json says: an option that would be ignored is refused."""
    result = run_twin("train", "--resume", "/nonexistent", *args)
    assert result.returncode == 1 and message in result.stderr and "Traceback" not in result.stderr


def test_a_used_output_folder_is_refused(tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "notes.txt").write_text("mine")
    result = run_twin("train", "hallway", "--out", str(tmp_path / "out"))
    assert result.returncode == 1 and "exists and is not empty" in result.stderr and "--resume" in result.stderr


def test_eval_runs_any_policy_in_a_scenario_with_intervals(tmp_path):
    out = tmp_path / "scripted.json"
    result = run_twin("eval", "--scenario", "home", "--policy", "scripted", "--episodes", "2", "--sparsity", "heavy",
                      "--json", str(out), check=True, timeout=600)
    assert "home policy scripted: mean over 2 episodes" in result.stdout
    data = json.loads(out.read_text())
    assert data["agent"] is None and data["overrides"] == {"sparsity": "heavy"} and len(data["runs"]) == 2
    assert all(run["sparsity"] == "heavy" for run in data["runs"])
    returns = [run["episode_return"] for run in data["runs"]]
    assert data["mean"]["episode_return"] == pytest.approx(sum(returns) / 2)
    half = data["ci95"]["episode_return"]  # t(0.975, 1) * sd / sqrt(2)
    assert half == pytest.approx(12.7062 * abs(returns[0] - returns[1]) / 2 ** 0.5 / 2 ** 0.5, rel=1e-4)
    terms = data["runs"][0]["return_terms"]
    assert sum(terms.values()) == pytest.approx(data["runs"][0]["episode_return"])
