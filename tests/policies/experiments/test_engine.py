"""`twin experiment run`: the CI-sized plan end to end on a local Ray, resume after Ctrl-C, a two-node
cluster on loopback, and the folders and addresses it refuses."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from tests.helpers import REPO, run_twin

CI_PLAN = REPO / "configs" / "experiments" / "reaching-centering-ci.toml"


def _as_in_a_terminal() -> None:
    """Ctrl-C as a terminal delivers it: a process started in the background by a shell (CI launched that
    way, nohup) inherits SIGINT ignored, and Python then never raises KeyboardInterrupt."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _plan(tmp_path, **replace) -> str:
    text = CI_PLAN.read_text()
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "plan.toml"
    path.write_text(text)
    return str(path)


@pytest.mark.slow
def test_the_ci_plan_runs_end_to_end_and_is_analysed(tmp_path):
    out = tmp_path / "exp"
    result = run_twin("experiment", "run", str(CI_PLAN), "--out", str(out), timeout=600, check=True)
    record = json.loads((out / "experiment.json").read_text())
    assert len(record["runs"]) == 8  # 2 algorithms x 2 conditions x 2 seeds
    results = json.loads((out / "results.json").read_text())
    for run in results["runs"].values():
        assert run["steps"] >= {"ppo": 600, "sac": 300}[run["algo"]]
        assert run["isi_ends"] > 0 and run["final_x"] is not None  # the hand logged at every ISI end
    for series in ("ppo", "sac"):
        entry = results["series"][series]
        assert entry["regression"]["n"] == 4 and entry["anova"]["df"] == [1, 2]
        assert set(entry["final_x_by_p"]) == {"0.0", "1.0"}
    assert {row["sac"] for row in results["comparisons"]} == {"sac"}
    text = (out / "results.md").read_text()
    assert "slope per %" in text and "0.121" in text  # ours beside the study's
    for figure in ("returns", "final-x", "over-training"):
        assert (out / f"{figure}.png").stat().st_size > 10_000
    # the curriculum: the first half of every run drew x 50-50, the second at the run's p
    rows = (out / "runs" / "ppo-p_right=1.0-seed0" / "measures.csv").read_text().splitlines()
    header, rows = rows[0].split(","), [dict(zip(rows[0].split(","), r.split(","))) for r in rows[1:]]
    assert header == ["step", "env", "hand_x", "hand_y", "hand_z", "p_x"]
    assert {float(r["p_x"]) for r in rows if int(r["step"]) <= 300} == {0.5}
    assert {float(r["p_x"]) for r in rows if int(r["step"]) > 450} == {1.0}
    assert "runs in" in result.stdout
    again = run_twin("experiment", "run", str(CI_PLAN), "--out", str(out))
    assert again.returncode == 1 and "holds this plan's runs already; continue them with --resume" in again.stderr


@pytest.mark.slow
def test_ctrl_c_keeps_what_is_done_and_resume_finishes_without_redoing_it(tmp_path):
    # One run at a time (a local Ray of one CPU, --jobs 1) and one seed: a PPO run finishes, the other is under
    # way and the two SAC runs are queued when Ctrl-C comes.
    plan = _plan(tmp_path, **{"ppo = 600": "ppo = 5000", "sac = 300": "sac = 200", "seeds = 2": "seeds = 1"})
    out = tmp_path / "exp"
    process = subprocess.Popen([sys.executable, "-m", "twin_cli", "experiment", "run", plan, "--out", str(out),
                                "--jobs", "1"],
                               cwd=REPO, start_new_session=True, preexec_fn=_as_in_a_terminal,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def state():
        record = json.loads((out / "experiment.json").read_text()) if (out / "experiment.json").exists() else {}
        # Under way: past 1000 steps and over 2000 short of its 5000, so it cannot finish while Ctrl-C is sent.
        busy = [p.parent for p in (out / "runs").glob("*/progress.json")
                if 1000 < json.loads(p.read_text() or "{}").get("steps", 0) < 3000] \
            if (out / "runs").exists() else []
        return record.get("runs", {}), busy

    deadline = time.monotonic() + 400
    while time.monotonic() < deadline and not all(state()):  # a run finished and another well under way
        time.sleep(0.5)
    if not all(state()):
        process.kill()
        pytest.fail(f"no run finished with another under way in 400 s: {state()}\n{process.communicate()[1]}")
    os.killpg(process.pid, signal.SIGINT)  # Ctrl-C: the whole terminal group
    _, stderr = process.communicate(timeout=180)
    assert process.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    finished = dict(json.loads((out / "experiment.json").read_text())["runs"])
    stopped = [f for f in (out / "runs").iterdir() if f.is_dir() and f.name not in finished and
               (f / "agent.json").exists()]
    assert finished and stopped and len(finished) + len(stopped) < 4
    steps = {f.name: json.loads((f / "agent.json").read_text())["steps"] for f in stopped}
    assert max(steps.values()) > 1000 and min(steps.values()) < 5000  # saved on the way out, where they were
    assert all((f / "model.zip").is_file() and not (f / "stop").exists() for f in stopped)  # stop file taken
    run_twin("experiment", "run", plan, "--out", str(out), "--resume", "--jobs", "1", timeout=900, check=True)
    record = json.loads((out / "experiment.json").read_text())
    assert len(record["runs"]) == 4
    for name, result in finished.items():
        assert record["runs"][name] == result  # not run again
    for folder in stopped:  # continued from where it stopped, to its budget
        assert json.loads((folder / "agent.json").read_text())["steps"] >= 5000
        if steps[folder.name] < 5000:
            assert len(list((folder / "monitor").rglob("*.monitor.csv"))) == 2  # the first leg's and the resumed


@pytest.mark.slow
def test_runs_are_scheduled_across_the_nodes_of_a_two_node_cluster(tmp_path, monkeypatch):
    from ray.cluster_utils import Cluster

    monkeypatch.setenv("RAY_USAGE_STATS_ENABLED", "0")
    monkeypatch.setenv("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")  # both nodes on 127.0.0.1 only (engine.py)
    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1, "node_ip_address": "127.0.0.1",
                                                            "include_dashboard": False})
    try:
        cluster.add_node(num_cpus=1, node_ip_address="127.0.0.1")
        cluster.wait_for_nodes()
        plan = _plan(tmp_path, **{'algorithms = ["ppo", "sac"]': 'algorithms = ["ppo"]', "seeds = 2": "seeds = 1",
                                  "sac = 300\n": ""})
        out = tmp_path / "exp"
        run_twin("experiment", "run", plan, "--out", str(out), "--address", cluster.address, timeout=600,
                 check=True)
        record = json.loads((out / "experiment.json").read_text())
        assert len(record["runs"]) == 2
        assert len({run["node"] for run in record["runs"].values()}) == 2  # one run on each node
        results = json.loads((out / "results.json").read_text())
        assert results["nodes"] == 2 and results["hosts"] == 1  # both nodes on this machine
        assert "ran on 1 machine(s) as 2 Ray node(s)" in (out / "results.md").read_text()
    finally:
        cluster.shutdown()


TWO_PLANS = """
import json, sys
from pathlib import Path
from policies.experiments import plan as plans
from policies.experiments.engine import run_plans

text, out = Path(sys.argv[1]).read_text(), Path(sys.argv[2])
a = plans.from_text(text.replace('name = "reaching-centering-ci"', 'name = "a"'))
b = plans.from_text(text.replace('name = "reaching-centering-ci"', 'name = "b"').replace("p_right = [0.0, 1.0]",
                                                                                          "p_right = [0.5]"))
records = run_plans([(a, out / "a"), (b, out / "b")], resume=True, progress=False, cpus=2)
print(json.dumps([sorted(r["runs"]) for r in records]))
"""


def test_two_plans_run_from_one_queue_each_into_its_folder_and_are_kept_when_run_again(tmp_path):
    # twin report's way: its scenario plans in one queue, run again over the same folders
    plan = _plan(tmp_path, **{'algorithms = ["ppo", "sac"]': 'algorithms = ["ppo"]', "seeds = 2": "seeds = 1",
                              "sac = 300\n": ""})
    script = tmp_path / "two_plans.py"
    script.write_text(TWO_PLANS)
    out = tmp_path / "exp"
    first = subprocess.run([sys.executable, str(script), plan, str(out)], cwd=REPO, capture_output=True, text=True,
                           timeout=600)
    assert first.returncode == 0, first.stderr
    assert json.loads(first.stdout) == [["ppo-p_right=0.0-seed0", "ppo-p_right=1.0-seed0"], ["ppo-p_right=0.5-seed0"]]
    models = {m: m.stat().st_mtime_ns for m in out.glob("*/runs/*/model.zip")}
    assert len(models) == 3 and (out / "a" / "experiment.json").is_file() and (out / "b" / "plan.toml").is_file()
    again = subprocess.run([sys.executable, str(script), plan, str(out)], cwd=REPO, capture_output=True, text=True,
                           timeout=600)
    assert again.returncode == 0 and again.stdout == first.stdout, again.stderr
    assert {m: m.stat().st_mtime_ns for m in out.glob("*/runs/*/model.zip")} == models  # nothing trained again


def test_the_display_says_what_a_run_does_before_it_learns_then_its_steps():
    from policies.experiments.engine import _describe
    assert _describe("full", {"steps": 0, "target": 10, "phase": "cloning, epoch 3/100"}) == "full cloning, epoch 3/100"
    assert _describe("full", {"steps": 512, "target": 10240, "mean_return": -1.5}) == "full 512/10240 return -1.50"
    assert _describe("full", {}) == "full 0/?"


def test_an_unreachable_address_is_one_line(tmp_path):
    result = run_twin("experiment", "run", str(CI_PLAN), "--out", str(tmp_path / "exp"), "--address",
                      "127.0.0.1:1")
    assert result.returncode == 1
    assert result.stderr.strip() == ("twin: error: --address 127.0.0.1:1: no Ray cluster answers there "
                                     "(Connection refused)")


def test_jobs_are_the_local_rays_and_refused_with_a_cluster(tmp_path):
    result = run_twin("experiment", "run", str(CI_PLAN), "--out", str(tmp_path / "exp"), "--address",
                      "127.0.0.1:1", "--jobs", "1")
    assert result.returncode == 1 and not (tmp_path / "exp").exists()
    assert result.stderr.strip() == ("twin: error: --jobs is the CPUs of a local Ray; the cluster at --address "
                                     "127.0.0.1:1 has its own")
    plan = _plan(tmp_path, **{"cpus_per_run = 1": "cpus_per_run = 2"})
    result = run_twin("experiment", "run", plan, "--out", str(tmp_path / "exp"), "--jobs", "1")
    assert result.returncode == 1 and not (tmp_path / "exp").exists()
    assert result.stderr.strip() == ("twin: error: --jobs 1 is fewer CPUs than one run of reaching-centering-ci "
                                     "takes (cpus_per_run = 2)")


def test_a_folder_of_another_plan_is_refused_and_left_alone(tmp_path):
    out = tmp_path / "exp"
    out.mkdir()
    (out / "experiment.json").write_text(json.dumps({"plan": "other", "fingerprint": "0" * 64, "runs": {}}))
    before = (out / "experiment.json").read_text()
    for extra in ((), ("--resume",)):
        result = run_twin("experiment", "run", str(CI_PLAN), "--out", str(out), *extra)
        assert result.returncode == 1
        assert f"{out} holds the runs of another plan (other); pick another --out" in result.stderr
    assert (out / "experiment.json").read_text() == before and sorted(os.listdir(out)) == ["experiment.json"]
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "a.txt").write_text("mine")
    result = run_twin("experiment", "run", str(CI_PLAN), "--out", str(tmp_path / "notes"))
    assert result.returncode == 1 and "is not an experiment's folder and not empty" in result.stderr


def test_the_paper_plan_dry_run_prints_runs_and_core_hours():
    result = run_twin("experiment", "run", str(REPO / "configs/experiments/reaching-centering.toml"), "--dry-run",
                      "--rate", "ppo=400", "--rate", "sac=10", check=True)
    assert "880 runs (PPO 440 x 4,000,000 steps, SAC 440 x 2,000,000 steps)" in result.stdout
    # 440 x 4e6 / 400 / 3600 = 1222.2; 440 x 2e6 / 10 / 3600 = 24444.4
    assert "1,222.2 core-hours" in result.stdout and "24,444.4 core-hours" in result.stdout


STOPPABLE = """
import sys, time
from pathlib import Path
from policies.experiments.engine import map_calls, ray_session

def job(folder, name):
    (folder / f"{name}.started").touch()
    try:
        for _ in range(6000):  # Python at work, as a training run is: Ray's cancel interrupts it between steps
            time.sleep(0.1)
    finally:
        (folder / f"{name}.saved").touch()

if __name__ == "__main__":
    folder = Path(sys.argv[1])
    with ray_session(cpus=2):
        map_calls([(n, job, (folder, n)) for n in "abcd"], "jobs")
"""


def test_ctrl_c_stops_the_running_jobs_once_and_drops_the_queued_ones(tmp_path):
    script = tmp_path / "stoppable.py"
    script.write_text(STOPPABLE)
    process = subprocess.Popen([sys.executable, str(script), str(tmp_path)], cwd=REPO, start_new_session=True,
                               preexec_fn=_as_in_a_terminal, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while len(list(tmp_path.glob("*.started"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    started = sorted(p.stem for p in tmp_path.glob("*.started"))
    os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    try:
        _, stderr = process.communicate(timeout=180)  # well before the jobs' own ten minutes are up
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        pytest.fail(f"still running 180 s after Ctrl-C (jobs started: {started}):\n{process.communicate()[1]}")
    assert process.returncode != 0 and "KeyboardInterrupt" in stderr
    started = sorted(p.stem for p in tmp_path.glob("*.started"))
    assert len(started) == 2 and sorted(p.stem for p in tmp_path.glob("*.saved")) == started


def test_seeds_added_to_a_plan_continue_its_folder_with_resume_and_seeds_dropped_are_refused(tmp_path):
    from policies.experiments import plan as plans
    from policies.experiments.engine import ExperimentError, prepare

    out = tmp_path / "exp"
    two = plans.load(CI_PLAN)
    four = plans.load(_plan(tmp_path, **{"seeds = 2": "seeds = 4"}))
    record = prepare(two, out, resume=False)
    assert record["seeds"] == [0, 1]
    record["runs"]["ppo-p_right=0.0-seed0"] = {"steps": 600}  # a finished run
    (out / "experiment.json").write_text(json.dumps(record))
    with pytest.raises(ExperimentError, match="holds this plan's runs with seeds 0, 1 already; continue them with "
                                              "--resume"):
        prepare(four, out, resume=False)
    assert (out / "plan.toml").read_text() == two.source  # refused: nothing changed
    grown = prepare(four, out, resume=True)
    assert grown["runs"] == {"ppo-p_right=0.0-seed0": {"steps": 600}} and grown["seeds"] == [0, 1, 2, 3]
    assert grown["fingerprint"] == four.fingerprint() != two.fingerprint()
    assert (out / "plan.toml").read_text() == four.source
    assert json.loads((out / "experiment.json").read_text()) == grown
    assert prepare(four, out, resume=True) == grown  # the grown folder is the plan's
    assert prepare(two, out, resume=True)["seeds"] == [0, 1]  # seeds 2 and 3 have no runs: they may go again
    prepare(four, out, resume=True)
    (out / "runs" / "sac-p_right=1.0-seed3").mkdir()  # a run begun
    with pytest.raises(ExperimentError, match=r"holds runs of seeds 3 that the plan no longer lists"):
        prepare(two, out, resume=True)
    (out / "runs" / "sac-p_right=1.0-seed3").rmdir()
    # a folder from before the seeds were recorded: its seeds are its runs', finished or begun
    del grown["seeds"]
    grown["fingerprint"] = two.fingerprint()
    (out / "experiment.json").write_text(json.dumps(grown))
    (out / "runs" / "sac-p_right=1.0-seed1").mkdir()
    assert prepare(four, out, resume=True)["seeds"] == [0, 1, 2, 3]
    other = plans.load(_plan(tmp_path, **{"seeds = 2": "seeds = 4", "cpus_per_run = 1": "cpus_per_run = 2"}))
    with pytest.raises(ExperimentError, match="holds the runs of another plan"):
        prepare(other, out, resume=True)


def test_a_folder_is_checked_without_the_learners_imports():
    """So a refused --out, or a plan already done, answers in about a second (torch and scipy take seconds)."""
    loaded = subprocess.run([sys.executable, "-c", "import sys; from policies.experiments import engine, plan; "
                             "print(sorted({'torch', 'scipy', 'ray'} & set(sys.modules)))"],
                            capture_output=True, text=True, check=True, cwd=REPO)
    assert loaded.stdout.strip() == "[]"
