"""`twin run`: builds a scenario's participants where the flags place them, runs the master, sums up."""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any, Callable, Sequence

from twin import config as configuration
from twin import scenarios
from twin.can.bus import bus_spec
from twin.can.timing import bus_load
from twin.clock import Clock
from twin.deploy import Deployment, note
from twin.errors import TwinError
from twin.fmu.build import built_fmu, cache_dir
from twin.fmu.contract import check, check_map, has_source, load_map
from twin.fmu.participant import read_fmu
from twin.fmu.probe import probe
from twin.master import Master, Observer
from twin.observers import Progress, TrajectoryHash
from twin.pacing import Realtime
from twin.participant import Participant, ParticipantSpec
from twin.transport.publisher import ZenohPublisher
from twin.transport.session import free_port


@dataclass
class RunOptions:
    """What `twin run` was asked for; the CLI flags of the same names (None: not given)."""

    scenario: str | None = "reaching"
    config: str | None = None
    steps: int | None = None
    seed: int | None = None
    p_right: float | None = None
    pedestrians: int | None = None
    sparsity: str | None = None
    policy: str = "scripted"
    fmu_process: bool = False
    policy_process: bool = False
    hosted: list[str] | None = None  # participants served by hosts started elsewhere (twin host)
    fmu: str | None = None
    fmu_map: str | None = None  # --map: a TOML map from the contract's variable names to the --fmu's
    realtime: bool = False
    speed: float = 1.0
    viz: bool = False
    html: str | None = None
    zenoh_port: int | None = None  # None: a free port, or EXTERNAL_PORT with --policy external
    step_timeout: float = 2.0
    connect_timeout: float = 60.0
    twin_id: str = "0"
    service_endpoint: str | None = None
    service_config: str | None = None
    can_user_config: bool = False
    zenoh_config: str | None = None
    summary_json: str | None = None
    record: str | None = None  # an MCAP file of every message of the run (twin.recording)
    on_participant_loss: str = "stop"  # or "continue" on its safe outputs
    participant_grace: float = 60.0  # s a participant in another process may stay away before it is lost
    client_config: str | None = None  # where an external client's configuration goes (default: client_config())

    @classmethod
    def from_args(cls, args) -> "RunOptions":
        return cls(**{f.name: getattr(args, f.name) for f in fields(cls) if hasattr(args, f.name)})


EXTERNAL_PORT = 7447  # where a twin waits for an external policy unless told otherwise (docs/protocol.md)


def client_config(twin_id: str) -> Path:
    """Where `--policy external` writes the Zenoh configuration its client joins with (mode 0600)."""
    return cache_dir() / "twins" / twin_id / "zenoh-client.json5"


def configure(args: RunOptions):
    """The scenario class and its configuration from a scenario name, a config file and flags."""
    name = args.scenario
    if args.config:
        named = configuration.scenario_of(args.config)
        if name and named and named != name:
            raise TwinError(f"{args.config} configures the {named} scenario, not {name}")
        name = name or named
    if not name:
        raise TwinError("name a scenario, or a config file with a 'scenario' field")
    cls = scenarios.get(name)
    return cls, cls.configure(args.config, steps=args.steps, seed=args.seed, p_right=args.p_right,
                              pedestrians=args.pedestrians, sparsity=args.sparsity)


def make_scenario(args: RunOptions):
    """The scenario to run, its configuration and FMU (and the map onto that FMU's names)."""
    cls, config = configure(args)
    if args.fmu_map and not args.fmu:
        raise TwinError("--map renames the variables of the FMU given with --fmu; give --fmu too")
    names = load_map(args.fmu_map) if args.fmu_map else None
    return cls(config, Path(args.fmu) if args.fmu else built_fmu(cls.fmu_model), args.policy, names)


def check_user_model(scenario, shown: int = 3) -> None:
    """Refuses (one line) a user model that does not fit the scenario's contract, with its first problems.
    A scenario whose own user model fmus/ does not keep has no contract to check against."""
    description = read_fmu(scenario.fmu)
    if not has_source(scenario.fmu_model):
        return
    contract = scenario.contract(scenario.config)
    check_map(scenario.names, description, scenario.fmu.name, contract)
    problems = check(description, contract, scenario.names).problems
    if problems:
        more = f"; and {len(problems) - shown} more" if len(problems) > shown else ""
        raise TwinError(f"{scenario.fmu.name} does not fit the {scenario.name} contract, {len(problems)} "
                        f"problem{'s' if len(problems) != 1 else ''}: {'; '.join(problems[:shown])}{more} "
                        f"(twin fmu check {scenario.fmu} --scenario {scenario.name} lists them)")


def probe_start(scenario) -> dict[str, Any]:
    """The user model's start values under the FMU's own names, without the optional ones it lacks."""
    names = {v.name for v in read_fmu(scenario.fmu).modelVariables}
    start = {scenario.names.get(k, k): v for k, v in scenario.config.fmu_start_values().items()}
    if not has_source(scenario.fmu_model):
        return start
    optional = {scenario.names.get(k, k) for k in scenario.contract(scenario.config).optional}
    return {k: v for k, v in start.items() if k in names or k not in optional}


def check_output(path: str | None, flag: str) -> None:
    """Refuses, before anything runs, an output file that could not be written at the end."""
    if path is None:
        return
    target = Path(path)
    if target.is_dir():
        raise TwinError(f"{flag} {path} is a folder, not a file")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise TwinError(f"{flag} {path}: there is no folder {folder}")
    if not os.access(folder, os.W_OK) or (target.exists() and not os.access(target, os.W_OK)):
        raise TwinError(f"{flag} {path} cannot be written")


def run_scenario(args: RunOptions, quiet: bool = False, observers: Sequence[Observer] = (),
                 preflight: Callable[[Any], None] | None = None) -> dict[str, Any]:
    """Runs a scenario as `twin run` does; prints (unless quiet) and returns the summary.

    observers: more observers of the run (after the built-in ones). preflight: called with the configured
    scenario before anything starts, to refuse what a caller can tell cheaply (the CLI: an agent of another
    scenario, before its learners' imports). However the run ends (completed, on an error, on SIGINT or
    SIGTERM) its summary so far is written to args.summary_json with its "status", and the HTML replay up to
    that point; the error or the interruption then goes on up.
    """
    if args.policy == "external" and (args.policy_process or "policy" in (args.hosted or ())):
        raise TwinError("--policy external already runs outside twin; drop --policy-process and --hosted policy")
    check_output(args.summary_json, "--summary-json")
    check_output(args.record, "--record")
    check_output(args.html, "--html")
    check_output(args.client_config, "--client-config")
    written: list[bool] = []
    try:
        return _run(args, quiet, observers, written, preflight)
    except BaseException as failure:  # a run that never started says so too, in place of an older summary
        if args.summary_json and not written:
            interrupted = isinstance(failure, KeyboardInterrupt)
            error = "interrupted (SIGINT or SIGTERM)" if interrupted else str(failure)
            write_summary(args.summary_json, {"status": "interrupted" if interrupted else "error", "error": error,
                                              "steps": 0})
        raise


def write_summary(path: str, summary: dict[str, Any]) -> None:
    """Writes the summary JSON whole or not at all (a signal mid-write leaves the file as it was)."""
    target = Path(path)
    partial = target.with_name(f".{target.name}.partial")
    partial.write_text(json.dumps(summary, indent=2) + "\n")
    os.replace(partial, target)


def _run(args: RunOptions, quiet: bool, observers: Sequence[Observer], written: list[bool],
         preflight: Callable[[Any], None] | None) -> dict[str, Any]:
    scenario = make_scenario(args)
    if preflight is not None:
        preflight(scenario)
    if args.fmu:  # an FMU from elsewhere: it must fit the contract, and may crash a child, not this process
        check_user_model(scenario)
        if not args.fmu_process:
            probe(scenario.fmu, probe_start(scenario))
    remote = {"user"} if args.fmu_process else set()
    if args.policy_process:
        remote.add("policy")
    external = args.policy == "external"
    clock = Clock.from_seconds(scenario.control_step)
    port = args.zenoh_port or (EXTERNAL_PORT if external else free_port())
    with Deployment(args.twin_id, port, remote, zenoh=external, step_timeout=args.step_timeout,
                    connect_timeout=args.connect_timeout, config_file=args.zenoh_config,
                    client_config=(args.client_config or client_config(args.twin_id)) if external else None,
                    grace=args.participant_grace, on_loss=args.on_participant_loss,
                    hosted=args.hosted or ()) as deployment:
        can = bus_spec(args.twin_id, scenario.name, user_config=args.can_user_config)
        options = {"twin_id": args.twin_id, "step_timeout": args.step_timeout, "connect_timeout": args.connect_timeout,
                   "participant_grace": args.participant_grace, "on_participant_loss": args.on_participant_loss,
                   **{key: getattr(args, key) for key in ("service_endpoint", "service_config", "zenoh_config")
                      if getattr(args, key)}}
        participants = [_placed(deployment, spec, scenario, args) for spec in scenario.specs(can, options)]
        deployment.wait_until_ready()
        if external:
            joins = f"with the Zenoh configuration in {deployment.client_config}" if deployment.client_config \
                else f"with your Zenoh configuration {args.zenoh_config}"
            note(f"waiting for an external policy on twin/{args.twin_id}/participant/policy/* at "
                 f"{deployment.endpoint}, {joins} (see docs/protocol.md)")
        world = next(p for p in participants if p.name == "world")
        hasher, metrics = TrajectoryHash(scenario.hash_names), scenario.metrics()
        pacer = Realtime(args.speed) if args.realtime else None
        watchers = [hasher, metrics,
                     Progress(scenario.steps, scenario.name, (lambda: pacer.rolling_rtf) if pacer else None)]
        if deployment.session is not None:
            watchers.append(ZenohPublisher(deployment.session, args.twin_id, scenario.topics))
        if args.viz:
            from twin.viz.live import LiveView

            watchers.append(LiveView(world, on_url=lambda url: note(f"Meshcat live view: {url}")))
        if args.html:
            from twin.viz.replay import HtmlReplay

            watchers.append(HtmlReplay(world, Path(args.html)))
        recorder = None
        if args.record:
            recorder = _recorder(args, scenario, can, participants, world, hasher)
            watchers.append(recorder)
        master = Master(participants, scenario.connections(), clock, [*watchers, *observers], pacer)
        started = stepping = time.perf_counter()
        status, error, reports = "error", None, {}
        try:
            master.initialize()
            stepping = time.perf_counter()
            master.run(scenario.steps)
            status = "completed"
        except KeyboardInterrupt:
            status, error = "interrupted", "interrupted (SIGINT or SIGTERM)"
            raise
        except Exception as failure:
            error = str(failure)
            raise
        finally:
            stepping = time.perf_counter() - stepping
            unfinished = None
            try:
                reports = master.terminate()
            except Exception as failure:  # after an error, that error is the one to report
                if status == "completed":
                    status, error, unfinished = "error", str(failure), failure
            summary = _summary(master, metrics, reports, hasher, time.perf_counter() - started, deployment)
            summary.update(status=status, error=error,
                           steps_per_second=master.tick / stepping if stepping > 0 and master.tick else None)
            if pacer is not None:
                summary["late_ticks"] = pacer.late_ticks
            if recorder is not None:
                summary["recording"] = recorder.report()
            if args.summary_json:
                write_summary(args.summary_json, summary)
                written.append(True)
            if recorder is not None:
                recorder.finish(summary, master.tick)
        if unfinished is not None:
            raise unfinished
    if not quiet:
        print_summary(scenario, summary)
    return summary


def _placed(deployment: Deployment, spec: ParticipantSpec, scenario, args: RunOptions) -> Participant:
    """The participant where the deployment places it; a recorded policy in another process is tapped there
    (twin.policy.tap), its messages taken out of its outputs here."""
    tapped = args.record and spec.name == "policy" and spec.name in deployment.remote
    if tapped:
        spec = ParticipantSpec(spec.kind, spec.name, {**spec.config, "record": True})
    participant = deployment.participant(spec, scenario.safe_outputs(spec.name))
    if tapped:
        from twin.policy.tap import TapReceiver

        participant = TapReceiver(participant)
    return participant


def _recorder(args: RunOptions, scenario, can: dict[str, Any], participants, world, hasher: TrajectoryHash):
    """The MCAP recorder of a run (twin.recording): the outputs, and the taps that see more (the CAN bus, the
    scene, and what the policy saw and decided, here or in its own process)."""
    from twin.can.tap import CanTap
    from twin.policy.participant import PolicyParticipant
    from twin.policy.tap import PolicyTap, TapReceiver
    from twin.recording import McapRecorder
    from twin.scenarios.schemas import recording_schemas
    from twin.viz.tap import SceneTap

    taps = [CanTap(scenario.name, can, scenario.controller.dbc), SceneTap(world)]
    policy = next((p for p in participants if p.name == "policy"), None)
    if isinstance(policy, PolicyParticipant):
        schemas = recording_schemas(scenario.name)
        taps.append(PolicyTap(policy, schemas["observation"], schemas["decision"]))
    elif isinstance(policy, TapReceiver):  # in another process, tapped there
        taps.append(policy)
    return McapRecorder(args.record, {"scenario": scenario.name, "config": json.dumps(asdict(scenario.config)),
                                      "policy": args.policy}, taps, hasher)


def _summary(master: Master, metrics, reports: dict, hasher: TrajectoryHash, wall: float,
             deployment: Deployment) -> dict:
    sim = master.time
    try:
        scenario_metrics = metrics.summary(master)
    except (KeyError, TypeError, ValueError):  # a run that ended before its first tick has no figures yet
        scenario_metrics = {}
    can_reports = [r["can"] for r in reports.values() if isinstance(r, dict) and "can" in r]
    bits = sum(r["bits_sent"] for r in can_reports)
    return {
        "steps": master.tick,
        "sim_time_s": sim,
        "wall_time_s": wall,
        "real_time_factor": sim / wall if wall > 0 else None,
        **scenario_metrics,
        "can_frames_sent": sum(r["frames_sent"] for r in can_reports),
        "can_frames_rejected": sum(r["frames_rejected"] for r in can_reports),
        "can_bus_load": bus_load(bits, sim),
        "policy_decisions": reports.get("policy", {}).get("decisions"),
        "policy_timeouts": master.misses.get("policy", 0),
        "policy_score": reports.get("policy", {}).get("score"),  # a trained agent's decision confidence
        "policy_service_misses": reports.get("policy", {}).get("service_misses"),
        "participant_misses": master.misses,
        "participants_lost": {**deployment.lost(), **({"policy": reports["policy"]["external_lost"]}
                                                      if reports.get("policy", {}).get("external_lost") else {})},
        "foreign_messages": {**deployment.foreign_messages(), **({"policy": reports["policy"]["foreign_messages"]}
                                                               if "foreign_messages" in reports.get("policy", {})
                                                               else {})},
        "counters": _counters(reports, deployment),
        "trajectory_sha256": hasher.hexdigest,
    }


COUNTERS = ("watchdog_trips", "clamped_commands", "missing_command_frames", "missing_state_frames",
            "non_finite_commands", "clamped_setpoints", "caught_up_steps")


def _counters(reports: dict, deployment: Deployment) -> dict[str, dict[str, int]]:
    """What went wrong quietly, per participant: its own counters (COUNTERS), the CAN frames it rejected by
    reason, and for one in another process the stale step queries its host dropped and foreign replies."""
    counters: dict[str, dict[str, int]] = {}
    for name, report in reports.items():
        if not isinstance(report, dict):
            continue
        found = {key: int(report[key]) for key in COUNTERS if key in report}
        found.update({f"can_rejected_{reason.replace(' ', '_')}": count
                      for reason, count in report.get("can", {}).get("rejected_by_reason", {}).items()})
        counters[name] = found
    for name, proxy in deployment.proxies().items():
        counters.setdefault(name, {}).update(stale_queries=proxy.stale_queries, foreign_messages=proxy.foreign_messages)
    return counters


def print_summary(scenario, s: dict) -> None:
    print(f"{scenario.name}: {s['steps']} steps ({s['sim_time_s']:.1f} s simulated) in {s['wall_time_s']:.1f} s, "
          f"real-time factor {s['real_time_factor']:.1f}")
    for line in scenario.summary_lines(s):
        print(line)
    print(f"  CAN: {s['can_frames_sent']} frames, {s['can_frames_rejected']} rejected, "
          f"bus load {100 * s['can_bus_load']:.1f}% of 1 Mbit/s; policy timeouts {s['policy_timeouts']}"
          + (f"; policy service misses {s['policy_service_misses']}" if s.get("policy_service_misses") is not None
             else ""))
    noted = [f"{name} {key.replace('_', ' ')} {value}" for name, values in s.get("counters", {}).items()
             for key, value in values.items() if value]
    if noted or s.get("participants_lost"):
        lost = [f"{name} lost ({why})" for name, why in s.get("participants_lost", {}).items()]
        print("  counted: " + "; ".join(lost + noted))
    print(f"  trajectory sha256 {s['trajectory_sha256']}")
