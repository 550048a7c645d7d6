"""`twin experiment run PLAN`: every run of a plan as a Ray task with its CPU share, on a local Ray (on
127.0.0.1, no dashboard) or an existing cluster (--address); then the plan's analysis.

The output folder:

    plan.toml          the plan as given
    experiment.json    the plan's fingerprint and seeds, its wall time over every invocation and, per
                       finished run, the node it ran on, its steps and wall time
    runs/NAME/         each run's agent folder (policies.agents.store), measures.csv and progress.json in it
    results.json       the analysis' numbers;  results.md and *.png  its write-up

Runs write their folders themselves, so on a cluster --out must be a folder every node sees at the same
path (a shared file system), as Ray Tune's storage path is. A stopped experiment (Ctrl-C, a lost node)
continues with --resume: finished runs are kept, a run stopped half-way continues from its last save.
So does one whose plan has gained seeds (the seeds are the one part of a design that may grow): --resume
trains the new seeds' runs, and the analysis covers every seed.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import socket
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable

from tqdm import tqdm

from policies.agents.info import STOP_FILE, AgentInfo, is_agent
from policies.experiments.plan import Plan, Run
from twin import config as configuration
from twin import scenarios
from twin.errors import TwinError

EXPERIMENT_FILE = "experiment.json"
STOP_GRACE_S = 120  # how long a stopped run may take to save itself
CANCEL_AGAIN_S = 30  # how long a stop may take to be seen before it is sent again, another way


class ExperimentError(TwinError):
    """An experiment that cannot start or continue; the message says why in one line."""


def _train_run(run: Run, scenario: str, envs: int, cpus: float, curriculum: dict | None,
               folder: str, study: dict[str, Any]) -> dict[str, Any]:
    """One run, in a Ray worker: trains (or continues) the agent in `folder` to the run's steps. study: the
    plan's analysis stages (Plan.study), which a DQN run's reward comes from."""
    import ray
    import torch

    from policies.agents.options import TrainOptions
    from policies.agents.train import resume, train

    torch.set_num_threads(max(1, int(cpus)))
    folder_path = Path(folder)
    (folder_path / STOP_FILE).unlink(missing_ok=True)  # left by a driver stopped before this run took it
    started = time.perf_counter()
    eval_episodes = run.train.get("eval_episodes", 0)
    if run.algo == "dqn":  # the hallway study's DQN on the plan's learned reward (hallway_rewards)
        _train_dqn(run, scenario, folder_path, study)
    elif is_agent(folder_path):
        if AgentInfo.load(folder_path).steps < run.steps:
            resume(folder_path, run.steps, progress=False, eval_episodes=eval_episodes)
    else:
        if folder_path.exists():  # stopped before its first save: nothing to continue from
            shutil.rmtree(folder_path)
        cls = scenarios.get(scenario)
        config = configuration.replace(cls.config_class(), **run.config)
        config_file = folder_path.parent / f".{run.name}.config.toml"
        config_file.write_text(configuration.dump(config, cls.name, cls.title))
        options = {"eval_episodes": 0, **run.train}
        try:
            train(TrainOptions(scenario, run.algo, steps=run.steps, seed=run.seed, out=folder, envs=envs,
                               config=str(config_file), curriculum=curriculum, progress=False, **options))
        finally:  # the run's folder holds its own config.toml; this copy was only train's input
            config_file.unlink(missing_ok=True)
    info = AgentInfo.load(folder_path)
    return {"node": ray.get_runtime_context().get_node_id(), "host": socket.gethostname(), "steps": info.steps,
            "wall_time_s": info.wall_time_s, "task_time_s": time.perf_counter() - started}


def _train_dqn(run: Run, scenario: str, folder: Path, study: dict[str, Any]) -> None:
    """A DQN run on the reward the plan fitted (OUT/reward; policies.experiments.hallway_rewards.train_dqn)."""
    from policies.experiments.hallway_rewards import train_dqn

    cls = scenarios.get(scenario)
    config_file = folder.parent / f".{run.name}.config.toml"
    config_file.write_text(configuration.dump(configuration.replace(cls.config_class(), **run.config), cls.name,
                                              cls.title))
    try:
        train_dqn(study, folder.parent.parent, study["dagger"]["rounds"], folder, run.steps, run.seed, config_file)
    finally:
        config_file.unlink(missing_ok=True)


def prepare(plan: Plan, out: Path, resume: bool) -> dict[str, Any]:
    """The output folder's record, after checking the folder holds this plan's runs or nothing."""
    record_path = out / EXPERIMENT_FILE
    if record_path.is_file():
        try:
            record = json.loads(record_path.read_text())
        except ValueError:
            raise ExperimentError(f"{record_path} is broken; pick another --out") from None
        ran = _seeds_run(out, record)
        listed = record.get("seeds") or [s for s in plan.seeds if s in ran] + sorted(ran - set(plan.seeds))
        recorded = record.get("fingerprint")
        same = recorded == plan.fingerprint()
        reseeded = not same and recorded == dataclasses.replace(plan, seeds=tuple(listed)).fingerprint()
        if not same and not reseeded:
            raise ExperimentError(f"{out} holds the runs of another plan ({record.get('plan', '?')}); pick another "
                                  f"--out (nothing was changed there)")
        dropped = sorted(ran - set(plan.seeds))
        if dropped:
            raise ExperimentError(f"{out} holds runs of seeds {', '.join(map(str, dropped))} that the plan no longer "
                                  f"lists; list them again, or pick another --out")
        if not resume:
            other = f" with seeds {', '.join(map(str, listed))}" if reseeded else ""
            raise ExperimentError(f"{out} holds this plan's runs{other} already; continue them with --resume, or "
                                  f"pick another --out")
        if reseeded:  # the plan's seeds changed: the folder is the plan's now, its finished runs kept
            (out / "plan.toml").write_text(plan.source)
        record.update(plan=plan.name if reseeded else record.get("plan", plan.name), fingerprint=plan.fingerprint(),
                      seeds=list(plan.seeds))
        _save(out, record)
        return record
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ExperimentError(f"{out} is not an experiment's folder and not empty; pick another --out")
    out.mkdir(parents=True, exist_ok=True)
    (out / "runs").mkdir()
    (out / "plan.toml").write_text(plan.source)
    record = {"plan": plan.name, "fingerprint": plan.fingerprint(), "seeds": list(plan.seeds), "runs": {}}
    record_path.write_text(json.dumps(record, indent=2) + "\n")
    return record


def _seeds_run(out: Path, record: dict[str, Any]) -> set[int]:
    """The seeds of the folder's runs, finished or begun."""
    names = set(record.get("runs", {})) | {p.name for p in (out / "runs").glob("*-seed*")}
    return {int(n.rpartition("-seed")[2]) for n in names if n.rpartition("-seed")[2].isdigit()}


def _save(out: Path, record: dict[str, Any]) -> None:
    path = out / EXPERIMENT_FILE
    path.with_suffix(".tmp").write_text(json.dumps(record, indent=2) + "\n")
    path.with_suffix(".tmp").replace(path)


def _check_address(address: str) -> None:
    """One line, instead of Ray retrying for minutes, when nothing answers at ADDRESS (host:port)."""
    if address == "auto" or "://" in address:
        return
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise ExperimentError(f"--address {address}: not HOST:PORT (the head node's GCS address, e.g. "
                              f"127.0.0.1:6379)")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=3).close()
    except OSError as error:
        raise ExperimentError(f"--address {address}: no Ray cluster answers there ({error.strerror or error})") \
            from None


LOOPBACK = ("127.0.0.1", "localhost", "::1", "[::1]")


def keep_ray_on_loopback() -> None:
    """Ray resolves 127.0.0.1 to the machine's outward address and binds its servers on every interface
    unless it is told it is not in a cluster: this keeps a local Ray (and a driver joining a cluster on
    this machine) on 127.0.0.1 only. Ray reads the variable when it is imported: its child processes (the
    Ray servers and workers) inherit it, and this process's copy is set as well."""
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    if "ray" in sys.modules:
        from ray._private import ray_constants

        ray_constants.ENABLE_RAY_CLUSTER = False


def start_ray(address: str | None, cpus: int | None = None):
    """Connects to the cluster at `address`, or starts a local Ray on 127.0.0.1 with no dashboard."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no reports home from a twin
    if not address or address.rpartition(":")[0] in LOOPBACK:
        keep_ray_on_loopback()
    import ray

    kwargs = dict(include_dashboard=False, configure_logging=False, log_to_driver=False)
    if address:
        _check_address(address)
        try:
            return ray.init(address=address, **kwargs)
        except (ConnectionError, RuntimeError) as error:
            raise ExperimentError(f"--address {address}: {str(error).splitlines()[0]}") from None
    return ray.init(address="local", num_cpus=cpus or os.cpu_count(), _node_ip_address="127.0.0.1", **kwargs)


_held = 0  # how many `one_ray` blocks are open: inside one, a session's Ray outlives the session
_cpus: int | None = None  # the CPUs of the local Ray the first session inside `one_ray` starts (None: all)


@contextmanager
def ray_session(address: str | None = None, cpus: int | None = None):
    """Ray for the duration of a `with`: the cluster at `address`, or a local one on 127.0.0.1. Inside
    another session this one is that session (twin report runs plans and then its evaluations in one);
    inside `one_ray` the Ray it starts is kept for the sessions after it."""
    import ray

    if ray.is_initialized():
        yield
        return
    start_ray(address, cpus or _cpus)
    try:
        yield
    finally:
        if not _held:
            ray.shutdown()


@contextmanager
def one_ray(cpus: int | None = None):
    """One Ray for the stages of one command (a hallway plan's recording, runs and evaluations): the
    first `ray_session` inside starts it (a local one with `cpus` CPUs, default all), the later ones join
    it, and it is shut down at the end. A local Ray's start costs about 10 s here, with its workers'
    imports; a command whose stages are all done already starts none."""
    global _held, _cpus
    _held += 1
    _cpus = _cpus if cpus is None else cpus
    try:
        yield
    finally:
        _held -= 1
        if not _held:
            _cpus = None
        if not _held and "ray" in sys.modules:
            import ray

            if ray.is_initialized():
                ray.shutdown()


def _cancel(refs: list, grace_s: float = STOP_GRACE_S) -> None:
    """Cancels Ray tasks: a queued one never starts, a running one gets KeyboardInterrupt and saves what it
    did (train's `finally`) within `grace_s`. A cancel that reaches a task in a race with its start can be
    lost (ray-project/ray#24359), so one still running CANCEL_AGAIN_S later is cancelled again."""
    import ray

    pending, deadline = list(refs), time.monotonic() + grace_s
    while pending and time.monotonic() < deadline:
        for ref in pending:
            ray.cancel(ref)
        _, pending = ray.wait(pending, num_returns=len(pending),
                              timeout=max(0.0, min(CANCEL_AGAIN_S, deadline - time.monotonic())))


def _stop_runs(running: dict[Any, Path], grace_s: float = STOP_GRACE_S) -> None:
    """Stops the running runs (Ray task -> run folder), each saving where it is: a stop file in each run's
    folder, which the run takes within its next steps (common.callbacks.StopFile), wherever it runs. A run that has
    not taken it after CANCEL_AGAIN_S (one still loading, before its first step) is cancelled through Ray."""
    import ray

    if not running:
        return
    for folder in running.values():
        folder.mkdir(parents=True, exist_ok=True)
        (folder / STOP_FILE).touch()
    started = time.monotonic()
    _, pending = ray.wait(list(running), num_returns=len(running), timeout=CANCEL_AGAIN_S)
    _cancel(pending, grace_s - (time.monotonic() - started))


def map_calls(calls: list[tuple[str, Callable, tuple]], desc: str, cpus_per_call: float = 1,
              progress: bool = True) -> dict[str, Any]:
    """Runs (key, function, args) calls as Ray tasks in the current ray_session, as many at a time as its
    CPUs allow; returns key -> result. On Ctrl-C (or a call's error) the queued calls are dropped and the
    running ones stopped, each saving what it did."""
    import ray

    task = ray.remote(lambda function, args: function(*args)).options(num_cpus=cpus_per_call, max_retries=0)
    keys = {task.remote(function, args): key for key, function, args in calls}
    results: dict[str, Any] = {}
    pending = list(keys)
    with tqdm(total=len(calls), desc=desc, unit="job", disable=not progress, file=sys.stderr) as bar:
        try:
            while pending:
                finished, pending = ray.wait(pending, num_returns=1, timeout=2.0)
                for ref in finished:
                    try:
                        results[keys[ref]] = ray.get(ref)
                    except ray.exceptions.RayTaskError as error:
                        raise ExperimentError(f"{desc} {keys[ref]} failed: {str(error.cause).splitlines()[0]}") \
                            from None
                    bar.update()
        except BaseException:
            _cancel(pending)
            raise
    return results


def _describe(name: str, progress: dict[str, Any]) -> str:
    """One running run in the progress display: its steps, or what it does before it learns."""
    if "phase" in progress:
        return f"{name} {progress['phase']}"
    mean = progress.get("mean_return")
    return (f"{name} {progress.get('steps', 0)}/{progress.get('target', '?')}"
            + (f" return {mean:.2f}" if mean is not None else ""))


def _progress(folder: Path) -> dict[str, Any]:
    try:
        return json.loads((folder / "progress.json").read_text())
    except (OSError, ValueError):
        return {}


# Seconds per training step on one core of this machine, relative to reaching PPO's (about 400 steps/s), to
# start the longest runs first: the last to finish are then short ones and the CPUs finish together.
RELATIVE_STEP_COST = {("reaching", "ppo"): 1, ("reaching", "sac"): 8, ("hallway", "ppo"): 8, ("home", "ppo"): 36}


def run(plan: Plan, out: Path, address: str | None = None, resume: bool = False, progress: bool = True,
        cpus: int | None = None) -> dict[str, Any]:
    """Runs every run of the plan not finished in `out` yet; returns the folder's record. On Ctrl-C the
    running runs save themselves before KeyboardInterrupt goes on."""
    return run_plans([(plan, out)], address, resume, progress, cpus)[0]


def run_plans(experiments: list[tuple[Plan, Path]], address: str | None = None, resume: bool = False,
              progress: bool = True, cpus: int | None = None) -> list[dict[str, Any]]:
    """Runs several plans, each into its own folder, from one queue on one Ray (so one plan's last run does
    not leave CPUs idle while the next plan waits); returns each folder's record, in order."""
    experiments = [(plan, Path(out).absolute()) for plan, out in experiments]
    records = [prepare(plan, out, resume) for plan, out in experiments]
    queue = [(i, r) for i, (plan, _) in enumerate(experiments) for r in plan.runs()
             if r.name not in records[i]["runs"]]
    queue.sort(key=lambda item: -item[1].steps * RELATIVE_STEP_COST.get((experiments[item[0]][0].scenario,
                                                                        item[1].algo), 1))
    if not queue:
        return records
    import ray

    started = time.monotonic()
    names = " + ".join(plan.name for plan, _ in experiments)
    folder = {(i, r.name): out / "runs" / r.name for i, (plan, out) in enumerate(experiments) for r in plan.runs()}
    shown = (lambda i, r: r.name) if len(experiments) == 1 else (lambda i, r: f"{experiments[i][0].name}/{r.name}")
    total = sum(r.steps for plan, _ in experiments for r in plan.runs())

    def save(i: int, record: dict[str, Any]) -> None:
        _save(experiments[i][1], {**record, "wall_time_s": record.get("wall_time_s", 0.0) + time.monotonic() - started})

    with ray_session(address, cpus):
        free = ray.cluster_resources().get("CPU", 1)
        running: dict[Any, tuple[int, Run]] = {}
        bar = tqdm(total=total, initial=sum(v["steps"] for rec in records for v in rec["runs"].values()),
                   unit="step", desc=names, disable=not progress, dynamic_ncols=True, mininterval=2, file=sys.stderr)
        try:
            while queue or running:
                while queue and (not running or experiments[queue[0][0]][0].cpus_per_run <= free):
                    i, r = queue.pop(0)
                    plan = experiments[i][0]
                    task = ray.remote(_train_run).options(num_cpus=plan.cpus_per_run, max_retries=0)
                    running[task.remote(r, plan.scenario, plan.envs, plan.cpus_per_run, plan.curriculum,
                                        str(folder[i, r.name]), plan.study)] = (i, r)
                    free -= plan.cpus_per_run
                finished, _ = ray.wait(list(running), num_returns=1, timeout=2.0)
                for ref in finished:
                    i, r = running.pop(ref)
                    free += experiments[i][0].cpus_per_run
                    try:
                        result = ray.get(ref)
                    except ray.exceptions.RayTaskError as error:
                        raise ExperimentError(f"run {shown(i, r)} failed: {str(error.cause).splitlines()[0]}") \
                            from None
                    if result["steps"] < r.steps:  # someone put a stop file in its folder
                        raise ExperimentError(f"run {shown(i, r)} was stopped at {result['steps']:,} steps of "
                                              f"{r.steps:,}; --resume continues it")
                    records[i]["runs"][r.name] = result
                    save(i, records[i])
                    if progress:
                        tqdm.write(f"{shown(i, r)}: {result['steps']} steps in {result['wall_time_s'] / 60:.1f} min",
                                   file=sys.stderr)
                live = {shown(i, r): _progress(folder[i, r.name]) for i, r in running.values()}
                done = sum(v["steps"] for rec in records for v in rec["runs"].values())
                bar.n = min(total, done + sum(p.get("steps", 0) for p in live.values()))
                bar.set_description(f"{names}: {sum(len(rec['runs']) for rec in records)} done, {len(running)} "
                                    f"running, {len(queue)} queued", refresh=False)
                bar.set_postfix_str("; ".join(_describe(name, p) for name, p in live.items()), refresh=False)
                bar.refresh()
        except BaseException:
            _stop_runs({ref: folder[i, r.name] for ref, (i, r) in running.items()})  # each saves where it is
            raise
        finally:
            bar.close()
            for i, record in enumerate(records):
                record["wall_time_s"] = record.get("wall_time_s", 0.0) + time.monotonic() - started
                _save(experiments[i][1], record)
    return records


def trained_runs(plan: Plan, out: Path) -> set[str]:
    """The names of the plan's runs trained to their steps in `out` (what may be evaluated)."""
    return {r.name for r in plan.runs() if is_agent(Path(out) / "runs" / r.name)
            and AgentInfo.load(Path(out) / "runs" / r.name).steps >= r.steps}


def estimate(plan: Plan, rates: dict[str, float]) -> dict[str, Any]:
    """Run count and core-hours of the plan at `rates` (env steps per second of one run, per algorithm)."""
    runs = plan.runs()
    by_algo = {a: [r for r in runs if r.algo == a] for a in plan.algorithms}
    hours = {a: sum(r.steps for r in rs) / rates[a] / 3600 * plan.cpus_per_run for a, rs in by_algo.items()}
    return {"runs": len(runs), "runs_per_algorithm": {a: len(rs) for a, rs in by_algo.items()},
            "steps_per_second": rates, "core_hours": hours, "total_core_hours": sum(hours.values())}


def measure_rates(plan: Plan) -> dict[str, float]:
    """Env steps per second of one run of each algorithm on this machine, with the plan's networks and
    environments, learner in the loop (policies.agents.train.training_rate), on the run's CPU share; not
    DQN's, which needs the plan's fitted reward."""
    import torch

    from policies.agents.train import training_rate

    torch.set_num_threads(max(1, int(plan.cpus_per_run)))
    steps = {"ppo": 4096, "sac": 600}
    return {algo: training_rate(plan.scenario, algo, steps.get(algo, 2048), plan.envs,
                                net=plan.train.get("net"))[0] for algo in plan.algorithms if algo != "dqn"}

