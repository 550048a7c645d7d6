"""`twin run`: builds a scenario's participants where the flags place them, runs the master, sums up."""

from __future__ import annotations

import time
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Sequence

from twin import config as configuration
from twin import scenarios
from twin.can.bus import bus_spec
from twin.can.timing import bus_load
from twin.clock import Clock
from twin.deploy import Deployment, note
from twin.errors import TwinError
from twin.fmu.build import built_fmu
from twin.master import Master, Observer
from twin.observers import Progress, TrajectoryHash
from twin.pacing import Realtime
from twin.transport.publisher import ZenohPublisher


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
    fmu: str | None = None
    realtime: bool = False
    speed: float = 1.0
    viz: bool = False
    html: str | None = None
    zenoh_port: int = 7447
    step_timeout: float = 2.0
    connect_timeout: float = 60.0
    twin_id: str = "0"
    service_endpoint: str | None = None
    can_user_config: bool = False

    @classmethod
    def from_args(cls, args) -> "RunOptions":
        return cls(**{f.name: getattr(args, f.name) for f in fields(cls) if hasattr(args, f.name)})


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
    """The scenario to run, its configuration and FMU."""
    cls, config = configure(args)
    return cls(config, Path(args.fmu) if args.fmu else built_fmu(cls.fmu_model), args.policy)


def run_scenario(args: RunOptions, quiet: bool = False, observers: Sequence[Observer] = ()) -> dict[str, Any]:
    """Runs a scenario as `twin run` does; prints (unless quiet) and returns the summary.

    observers: more observers of the run (after the built-in ones).
    """
    if args.policy == "external" and args.policy_process:
        raise TwinError("--policy external already runs outside twin; drop --policy-process")
    scenario = make_scenario(args)
    remote = {"user"} if args.fmu_process else set()
    if args.policy_process:
        remote.add("policy")
    external = args.policy == "external"
    clock = Clock.from_seconds(scenario.control_step)
    with Deployment(args.twin_id, args.zenoh_port, remote, zenoh=external, step_timeout=args.step_timeout,
                    connect_timeout=args.connect_timeout) as deployment:
        can = bus_spec(args.twin_id, scenario.name, across_processes="policy" in remote,
                       user_config=args.can_user_config)
        options = {"twin_id": args.twin_id, "step_timeout": args.step_timeout, "connect_timeout": args.connect_timeout,
                   **({"service_endpoint": args.service_endpoint} if args.service_endpoint else {})}
        participants = [deployment.participant(spec, scenario.safe_outputs(spec.name))
                        for spec in scenario.specs(can, options)]
        deployment.wait_until_ready()
        if external:
            note(f"waiting for an external policy on twin/{args.twin_id}/participant/policy/* "
                 f"at {deployment.endpoint} (see docs/protocol.md)")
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
        master = Master(participants, scenario.connections(), clock, [*watchers, *observers], pacer)
        started = time.perf_counter()
        try:
            master.initialize()
            stepping = time.perf_counter()
            master.run(scenario.steps)
            stepping = time.perf_counter() - stepping
        finally:
            reports = master.terminate()
        wall = time.perf_counter() - started
    summary = _summary(master, metrics.summary(master), reports, hasher, wall)
    summary["steps_per_second"] = master.tick / stepping if stepping > 0 else None
    if pacer is not None:
        summary["late_ticks"] = pacer.late_ticks
    if not quiet:
        print_summary(scenario, summary)
    return summary


def _summary(master: Master, scenario_metrics: dict, reports: dict, hasher: TrajectoryHash, wall: float) -> dict:
    sim = master.time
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
        "policy_service_misses": reports.get("policy", {}).get("service_misses"),
        "participant_misses": master.misses,
        "trajectory_sha256": hasher.hexdigest,
    }


def print_summary(scenario, s: dict) -> None:
    print(f"{scenario.name}: {s['steps']} steps ({s['sim_time_s']:.1f} s simulated) in {s['wall_time_s']:.1f} s, "
          f"real-time factor {s['real_time_factor']:.1f}")
    for line in scenario.summary_lines(s):
        print(line)
    print(f"  CAN: {s['can_frames_sent']} frames, {s['can_frames_rejected']} rejected, "
          f"bus load {100 * s['can_bus_load']:.1f}% of 1 Mbit/s; policy timeouts {s['policy_timeouts']}"
          + (f"; policy service misses {s['policy_service_misses']}" if s.get("policy_service_misses") is not None
             else ""))
    print(f"  trajectory sha256 {s['trajectory_sha256']}")
