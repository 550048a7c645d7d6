"""The `twin` command line. Every user mistake ends in one line on stderr and a non-zero exit.

It also sets, once for every process of a run, how many threads torch uses (`--threads`, default 1, passed to
host processes and environment workers as OMP_NUM_THREADS): threads round a matrix product differently,
and a run must give the same actions wherever its policy runs.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import signal
import sys
import time
from pathlib import Path

from twin import scenarios
from twin.errors import TwinError
from twin.transport.remote import ParticipantLost
from twin.transport.session import POLICY_SERVICE_ENDPOINT as DEFAULT_SERVICE_ENDPOINT


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) naming the problem."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {one_line(message)}\n")


def one_line(text: str) -> str:
    """The text with its unprintable characters (line breaks a user typed among them) escaped."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


# Whole numbers reach the FMU and the master as 32-bit integers; seconds and speeds stay below eleven days.
MAX_INT = 2**31 - 1
MAX_SECONDS = 1e6


def _whole(text: str, low: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got '{text}'") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"must be {'positive' if low else 'zero or more'}, got {value}")
    if value > MAX_INT:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_INT} (a 32-bit integer), got {value}")
    return value


def _positive_int(text: str) -> int:
    return _whole(text, 1)


def _non_negative_int(text: str) -> int:
    return _whole(text, 0)


def _gradient_steps(text: str) -> int:
    return -1 if text.strip() == "-1" else _whole(text, 1)


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text}")
    if value > MAX_SECONDS:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_SECONDS:g}, got {text}")
    return value


def _unit_interval(text: str) -> float:
    """A number in (0, 1]."""
    value = _probability(text)
    if value == 0.0:
        raise argparse.ArgumentTypeError("must be within (0, 1], got 0")
    return value


def _probability(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be within [0, 1], got {text}")
    return value


def _pedestrians(text: str) -> int:
    value = _positive_int(text)
    if value > 5:
        raise argparse.ArgumentTypeError(f"must be 1-5, got {value}")
    return value


def _policy(text: str) -> str:
    if text in ("scripted", "random", "external"):
        return text
    if text.startswith("service:"):
        if not text.removeprefix("service:").replace("-", "").replace("_", "").isalnum():
            raise argparse.ArgumentTypeError(f"a service name is letters, digits, - and _, got '{text}'")
        return text
    if any((Path(text) / name).is_file() for name in ("agent.json", "reward.json")):  # twin train/dqn, twin irl
        return str(Path(text).resolve())  # the policy may run in another process, elsewhere in the tree
    raise argparse.ArgumentTypeError(f"expected scripted, random, external, service:NAME, a trained agent's folder or "
                                     f"a reward's (its argmax sound), got '{text}'")


def _key_chunk(text: str) -> str:
    """A name that goes into Zenoh keys and folder names: letters, digits, - and _ only (no wildcards)."""
    if not text or not text.replace("-", "").replace("_", "").isalnum() or not text.isascii():
        raise argparse.ArgumentTypeError(f"use letters, digits, - and _ only, got '{text}'")
    return text


def _readable_file(text: str) -> str:
    path = Path(text)
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{text} is not a file" if path.exists() else f"no file {text}")
    if not os.access(path, os.R_OK):
        raise argparse.ArgumentTypeError(f"{text} is not readable")
    return str(path.resolve())


def _port(text: str) -> int:
    value = _positive_int(text)
    if value > 65535:
        raise argparse.ArgumentTypeError(f"must be a TCP port (1-65535), got {value}")
    return value


# ------------------------------------------------------------------ commands


def _cmd_fmu_build(args) -> int:
    from twin.fmu.build import build_fmu

    print(build_fmu(args.model, Path(args.out) if args.out else None))
    return 0


def _cmd_fmu_validate(args) -> int:
    from twin.fmu.build import built_fmu
    from twin.fmu.validate import validate

    path = Path(args.file) if args.file else built_fmu()
    result = validate(path)
    for problem in result.problems:
        print(problem)
    for warning in result.warnings:
        print(f"{'problem' if args.strict else 'warning'}: {warning}")
    problems = result.count(args.strict)
    warnings = "" if args.strict else f", {len(result.warnings)} warning{'s' if len(result.warnings) != 1 else ''}"
    print(f"{path}: {problems} problem{'s' if problems != 1 else ''}{warnings}", file=sys.stderr)
    return min(problems, 255)


def _cmd_fmu_check(args) -> int:
    from twin.fmu.contract import check, check_map, load_map
    from twin.fmu.participant import read_fmu

    contract = scenarios.get(args.scenario).contract()
    mapping = load_map(args.map) if args.map else {}
    path = Path(args.file)
    description = read_fmu(path)
    check_map(mapping, description, path.name, contract)
    result = check(description, contract, mapping)
    for problem in result.problems:
        print(problem)
    count = len(result.problems)
    absent = f"; optional, not in it: {', '.join(result.absent_optional)}" if result.absent_optional else ""
    print(f"{path}: {count} problem{'s' if count != 1 else ''} against the {args.scenario} contract{absent}",
          file=sys.stderr)
    return min(count, 255)


def _cmd_fmu_contract(args) -> int:
    from twin.fmu.contract import render_table, splice

    if args.docs:
        path = Path(args.docs)
        text = path.read_text() if path.is_file() else ""
        for name in [args.scenario] if args.scenario else scenarios.names():
            if f"<!-- contract:{name} -->" in text or args.scenario:
                text = splice(text, scenarios.get(name).contract())
        path.write_text(text)
        return 0
    if not args.scenario:
        raise TwinError("name a scenario (or --docs FILE)")
    contract = scenarios.get(args.scenario).contract()
    if args.json:
        print(json.dumps(contract.to_json(), indent=2))
    else:
        print(render_table(contract))
    return 0


def _cmd_fmu_simulate(args) -> int:
    from twin.fmu.simulate import parse_start_values, simulate

    start = parse_start_values(args.file, args.start)
    print(simulate(args.file, args.stop_time, args.step, start, args.out))
    return 0


def _cmd_run(args) -> int:
    from twin.scenarios.run import RunOptions, run_scenario

    run_scenario(RunOptions.from_args(args), preflight=_policy_fits)  # writes --summary-json, however it ends
    return 0


def _policy_fits(scenario) -> None:
    """Refuses `--policy DIR` with an agent or a reward made for another scenario before the learners'
    imports (half a second, not four)."""
    if not Path(scenario.policy).is_dir():
        return
    from policies.agents.info import AgentInfo, check_scenario, is_agent
    from policies.irl import reward

    if is_agent(scenario.policy):
        check_scenario(scenario.policy, AgentInfo.load(Path(scenario.policy)), scenario.name)
    elif reward.is_reward(scenario.policy):
        reward.check_scenario(scenario.policy, scenario.name)


def _cmd_config_show(args) -> int:
    from twin import scenarios

    print(scenarios.get(args.scenario).default_file(), end="")
    return 0


def _cmd_config_check(args) -> int:
    from twin.scenarios.run import RunOptions, configure

    cls, _ = configure(RunOptions(scenario=None, config=args.file))
    print(f"{args.file}: a valid {cls.name} configuration")
    return 0


def _cmd_record(args) -> int:
    from policies.irl import balance, dataset
    from policies.record import record

    path = record(args.episodes, Path(args.out), args.seed, args.steps, args.pedestrians, args.config,
                  policy=args.policy, beta=args.beta)
    for line in balance.lines(balance.ours(dataset.load(path))):
        print(line)
    print(path)  # last: the dataset's folder, for scripts
    return 0


def _cmd_irl(args) -> int:
    from policies.irl import dataset, study

    features = tuple(f for f in dataset.FEATURES if f not in (args.without or []))
    demos = dataset.load([Path(d) for d in args.dataset], features=features, label=args.label,
                         with_history=True if args.history == [] else tuple(args.history or ()))
    learner = "bc" if args.func is _cmd_bc else args.reward
    options = study.Options(learner=learner, classes=args.classes, adjust=args.adjust,
                            literal_adjust=args.literal_adjust, folds=args.folds,
                            epochs=args.epochs or study.EPOCHS[learner], split=args.split,
                            oversample=not args.no_oversample, seed=args.seed)
    result = study.cross_validate(demos, options, progress=True)
    out = Path(args.out or f"irl-{args.scenario}-{learner}-{args.classes}{'-adjusted' if args.adjust else ''}")
    figures = study.plot(result, out)
    (out / "results.json").write_text(json.dumps(result, indent=1) + "\n")
    print(study.report(result))
    if learner != "bc" and args.classes == 7:
        from policies.irl import reward

        # for twin dqn --reward
        reward.fit_whole(demos, learner, options.epochs, options.seed, options.oversample, options.l2).save(out)
        print(f"  wrote the reward fitted on the whole dataset: {out / reward.REWARD_JSON}, {out / reward.REWARD_NPZ}")
    print(f"  wrote {out / 'results.json'}, {', '.join(str(f) for f in figures)}")
    return 0


def _cmd_dqn(args) -> int:
    from policies.agents.dqn.sound import train

    folder = train(args.reward, args.out, args.steps, args.seed, args.config, args.pedestrians, args.episode_steps,
                   step_reward=args.step_reward, gamma=args.gamma, warm_start_from=args.warm_start,
                   supervised=args.supervised)
    print(f"trained DQN (sound) on the IRL reward of {args.reward} for {args.steps} steps: {folder}")
    print(folder)  # last: the agent's folder, for scripts (twin eval DIR, twin run hallway --policy DIR)
    return 0


def _cmd_bc(args) -> int:
    return _cmd_irl(args)


def _cmd_belief_fit(args) -> int:
    from policies.belief.fit import fit_belief, plot_confusion

    if not 50 <= args.particles <= 200:
        raise TwinError(f"--particles must be within 50-200 (the filter adapts within that range), "
                        f"got {args.particles}")
    if args.beta is not None and not 0.0 < args.beta < 1.0:
        raise TwinError(f"--beta must be within (0, 1), got {args.beta}")
    options = {"particles": args.particles, **({"beta": args.beta} if args.beta is not None else {})}
    belief = fit_belief(args.scenario, args.target, args.episodes, args.held_out, args.seed, args.steps,
                        args.epochs, options)
    suffix = "" if args.target == "intent" else f"-{args.target}"
    out = Path(args.out or f"belief-{args.scenario}{suffix}.pt")
    belief.save(out)
    picture = out.with_name(out.stem + "-confusion.png")
    plot_confusion(belief, picture)
    m = belief.metrics
    print(f"{args.scenario} {args.target} belief over {', '.join(belief.names)}: "
          f"{m['train_ticks']} logged ticks ({m['evidence_ticks']} with evidence), "
          f"{m['ticks']} held-out ticks")
    for name in ("prior", "network", "belief"):
        print(f"  {name + ' accuracy':<18} {m[name + '_accuracy']:.3f}")
    print(f"  wrote {out} and {picture}")
    return 0


def _cmd_train(args) -> int:
    if args.resume:
        # A resumed agent goes on as it was trained (its agent.json): any other option would be ignored.
        given = [flag for name, (default, flag) in args.train_options.items()
                 if name not in ("resume", "steps") and getattr(args, name) != default]
        if given:
            raise TwinError(f"--resume continues an agent as it was trained; only --steps applies, drop "
                            f"{', '.join(given)}")
        from policies.agents.info import resumable

        resumable(Path(args.resume), args.steps)  # before the learners' imports: a refused resume takes a second
        from policies.agents.train import resume

        folder = resume(Path(args.resume), args.steps)
    else:
        from policies.agents.options import TrainOptions, check, default_envs

        if not args.scenario:
            raise TwinError("name a scenario to train (or --resume DIR)")
        options = TrainOptions(
            scenario=args.scenario, algo=args.algo, intent=not args.no_intent, steps=args.steps or 100_000,
            seed=args.seed, out=args.out, envs=args.envs or default_envs(args.env_processes),
            processes=args.env_processes, train_freq=args.train_freq, gradient_steps=args.gradient_steps,
            net=args.net, learning_rate=args.learning_rate,
            config=args.config, belief=args.belief,
            belief_episodes=args.belief_episodes, safe_kl=args.safe_kl, safe_from=args.safe_from,
            demo_episodes=args.demo_episodes,
            warm_start=args.warm_start, dagger_rounds=args.dagger_rounds, masking=not args.no_masking,
            entropy_schedule=not args.constant_entropy,
            consistency_discount=None if args.constant_discount else args.gamma_min, soft_update=args.soft_update,
            critic_warmup=args.critic_warmup,
            history=args.history, history_of=args.history_of, action_embedding=args.action_embedding,
            long_term=args.long_term,
            automaton=args.automaton, automaton_every=args.automaton_every,
            eval_every=args.eval_every, eval_episodes=args.eval_episodes, checkpoint_every=args.checkpoint_every)
        check(options)  # before the learners' imports (torch): a refused request is refused in a second
        from policies.agents.train import train

        folder = train(options)
    from policies.agents.info import AgentInfo

    info = AgentInfo.load(folder)
    print(f"{folder}: {info.scenario} {info.algo.upper()}{'' if info.intent else ' without intent'}, "
          f"{info.steps} steps in {info.wall_time_s:.0f} s; learning curve {folder / 'learning_curve.png'}")
    return 0


def _cmd_eval(args) -> int:
    if not args.folder and not (args.scenario and args.policy):
        raise TwinError("give an agent's folder, or --scenario and --policy")
    if args.folder and (args.scenario or args.config):
        raise TwinError("an agent's folder brings its scenario and configuration; drop --scenario and --config")
    if args.folder:  # before the learners' imports: a folder that is no agent is refused in a second
        from policies.agents.info import AgentInfo

        AgentInfo.load(Path(args.folder))
    from policies.agents.evaluate import evaluate, table, write

    overrides = {"sparsity": args.sparsity} if args.sparsity else None
    result = evaluate(Path(args.folder) if args.folder else None, args.episodes, args.seed, args.policy,
                      overrides=overrides, scenario=args.scenario, config=args.config)
    print(table(result))
    name = f"eval-{Path(args.policy).name}.json" if args.policy else "eval.json"
    out = Path(args.json) if args.json else (Path(args.folder) / name if args.folder else
                                             Path(f"eval-{args.scenario}-{Path(args.policy).name}.json"))
    write(result, out)
    print(f"  wrote {out}")
    return 0


def _cmd_policy_serve(args) -> int:
    from policies.agents.info import AgentInfo, check_learner

    check_learner(AgentInfo.load(Path(args.folder)).algo)  # before the learners' imports: refused in a second
    from policies.service import PolicyServer

    server = PolicyServer(Path(args.folder), args.name, args.listen, args.window_ms / 1000.0,
                          Path(args.config) if args.config else None, args.zenoh_config)
    joins = f"; its twins join with {server.client_config} (mode 0600)" if server.client_config else ""
    config = f" --service-config {server.client_config}" if args.config else ""
    print(f"serving {server.folder} ({server.info.scenario} {server.info.algo.upper()}) as policy service "
          f"'{server.name}' {'through the router at' if server.through_router else 'on'} {server.endpoint}{joins}; "
          f"twin run {server.info.scenario} "
          f"--policy service:{server.name}{config}", flush=True)
    try:
        server.serve(until=time.monotonic() + args.duration if args.duration else None)
    finally:
        server.close()
        print(f"served {server.served} decisions in {server.batches} batches to {len(server.contexts)} twins, "
              f"rejected {server.rejected} queries", flush=True)
    return 0


def _cmd_keys(args) -> int:
    from twin.transport.keys import make_keys

    files = make_keys(Path(args.folder), args.host or ["localhost", "127.0.0.1"], args.endpoint, args.days,
                      args.router)
    folder = Path(args.folder)
    print(f"wrote {', '.join(files)} to {folder} (keys, credentials and configurations mode 0600)")
    if args.router:
        print(f"  the router: twin router --zenoh-config {folder / 'router.json5'}")
        print(f"  a host:     twin host user --zenoh-config {folder / 'twin.json5'}")
        print(f"  the twin:   twin run SCENARIO --hosted user --zenoh-config {folder / 'twin.json5'}")
    else:
        print(f"  the twin:  twin run SCENARIO --fmu-process --policy-process --zenoh-config {folder / 'twin.json5'}")
    print(f"  a client:  open its Zenoh session with {folder / 'client.json5'}")
    return 0


def _cmd_router(args) -> int:
    from twin.transport.router import run_router

    run_router(args.listen or [], args.zenoh_config,
               on_ready=lambda endpoints: print(f"Zenoh router on {', '.join(endpoints)}", flush=True))
    return 0


def _cmd_host(args) -> int:
    from twin.transport.host import host_runs

    ready = f"hosting participant '{args.name}' of twin {args.twin_id}; waiting for a master (twin run --hosted " \
            f"{args.name})"
    served = host_runs(args.name, args.twin_id, args.zenoh_config, args.connect or [], args.fmu, args.runs,
                       on_ready=lambda: print(ready, flush=True))
    print(f"served {served} run(s)", flush=True)
    return 0


def _cmd_protocol_schema(args) -> int:
    from twin.scenarios.schemas import all_schemas

    schemas = {name.removesuffix(".schema.json"): schema for name, schema in all_schemas().items()}
    if args.out:
        out = Path(args.out)
        for name, schema in schemas.items():
            path = out / f"{name}.schema.json"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(schema, indent=2) + "\n")
        print(f"wrote {len(schemas)} JSON Schemas to {out}")
    elif args.name:
        if args.name not in schemas:
            raise TwinError(f"no schema named {args.name!r}; the schemas: {', '.join(schemas)}")
        print(json.dumps(schemas[args.name], indent=2))
    else:
        for name, schema in schemas.items():
            print(f"{name:28} {schema['title']}")
    return 0


def _cmd_replay(args) -> int:
    from twin.scenarios import replay
    from twin.scenarios.run import check_output, write_summary

    check_output(args.summary_json, "--summary-json")
    check_output(args.html, "--html")
    if args.policy:  # the agreement goes to --summary-json in place of the summary
        scored = replay.rescore(args.recording, args.policy)
        if args.summary_json:
            write_summary(args.summary_json, scored)
        dimensions = ", ".join(f"{name} {d['agreement']:.3f}" for name, d in scored["per_dimension"].items())
        recorded = f" ({scored['recorded_policy']})" if scored.get("recorded_policy") else ""
        print(f"{args.recording}: --policy {args.policy} agrees with the recorded policy{recorded} on "
              f"{scored['agreement']:.3f} of its {scored['decisions']} decisions; by dimension: {dimensions}")
        if args.html:
            print(f"wrote the Meshcat replay ({replay.html(args.recording, args.html)} frames) to {args.html}")
        return 0
    summary = replay.check(args.recording)
    if args.summary_json:
        write_summary(args.summary_json, summary)
    checked = summary["replay"]
    if checked["hash_checked"]:
        print(f"{args.recording}: {summary['steps']} steps replayed to trajectory {summary['trajectory_sha256']}, "
              f"the run's" + (f"; rebuilt figures that differ from the recorded: {', '.join(checked['differing'])}"
                               if checked["differing"] else "; every rebuilt figure is the recorded one"))
    else:
        print(f"{args.recording}: {summary['steps']} steps replayed to trajectory {summary['trajectory_sha256']}; "
              f"{checked['note']}, so nothing to check it against")
    if args.html:
        frames = replay.html(args.recording, args.html)
        print(f"wrote the Meshcat replay ({frames} frames) to {args.html}")
    return 0


def _cmd_protocol_check(args) -> int:
    from twin_cli.conformance import check

    verdicts = check(args.scenario, args.command, steps=args.steps, timeout=args.timeout)
    failed = sum(not v.passed for v in verdicts)
    print(f"{len(verdicts) - failed} of {len(verdicts)} rules passed" if failed else
          f"conformant: all {len(verdicts)} rules passed")
    return min(failed, 100)


def _cmd_protocol_model(args) -> int:
    from twin.robots.describe import robots_page

    if args.out:
        Path(args.out).write_text(robots_page())
        print(f"wrote {args.out}")
    else:
        print(robots_page())
    return 0


def _domain(text: str) -> int:
    value = _whole(text, 0)
    if value > 232:
        raise argparse.ArgumentTypeError(f"a ROS domain id is 0-232, got {value}")
    return value


def _ros_name(text: str) -> str:
    """A ROS node name: letters, digits and _, not starting with a digit."""
    if not text or not text.replace("_", "").isalnum() or not text.isascii() or text[0].isdigit():
        raise argparse.ArgumentTypeError(f"a ROS node name is letters, digits and _ (not first), got '{text}'")
    return text


def _ros_namespace(text: str) -> str:
    """An absolute ROS namespace: / or /a/b, each part a ROS name."""
    parts = text.split("/")
    if text != "/" and (not text.startswith("/") or any(not p or not p.replace("_", "").isalnum() or
                                                         not p.isascii() or p[0].isdigit() for p in parts[1:])):
        raise argparse.ArgumentTypeError(f"a ROS namespace is / or /name[/name...], got '{text}'")
    return text


def _cmd_ros2_bridge(args) -> int:
    from twin.ros2.bridge import RosSide, run_bridge
    from twin.ros2.rmw_zenoh import ROUTER_ENDPOINT, fully_qualified
    from twin.scenarios.run import write_summary

    domain = args.domain
    if domain is None:
        try:  # as every ROS 2 node takes it
            domain = _domain(os.environ.get("ROS_DOMAIN_ID", "").strip() or "0")
        except argparse.ArgumentTypeError as error:
            raise TwinError(f"ROS_DOMAIN_ID: {error}") from None

    cls = scenarios.get(args.scenario)
    mapping = cls.ros2_mapping()
    if mapping is None:
        bridged = [n for n in scenarios.names() if scenarios.get(n).ros2_mapping() is not None]
        raise TwinError(f"the ROS 2 bridge has no mapping for the {args.scenario} scenario; it bridges "
                        f"{', '.join(bridged)}")
    if args.ros_config and (args.ros_listen or args.ros_connect):
        raise TwinError("--ros-config is the ROS side's whole Zenoh configuration: give it without --ros-listen "
                        "and --ros-connect")
    # As an rmw_zenoh node: connect to the router, listen on loopback for peers. Listening alone: the ROS nodes
    # connect straight to the bridge, no router.
    connect = args.ros_connect or ([] if args.ros_listen else [ROUTER_ENDPOINT])
    ros = RosSide(args.ros_listen or ["tcp/127.0.0.1:0"], connect, args.ros_config)

    def ready(node) -> None:
        out = ", ".join(p.topic for p in node.publishers.values())
        taken = ", ".join(s.topic for s in node.subscriptions.values())
        print(f"ROS 2 node {fully_qualified(node.namespace, node.name)} on domain {node.domain} (the ROS side "
              f"{ros.describe()}): publishes {out}; takes {taken}", flush=True)
        waiting = "" if Path(args.client_config).expanduser().exists() else " (once the twin has written it)"
        print(f"joining the twin as its external policy with {args.client_config}{waiting}", flush=True)

    result = run_bridge(mapping, args.client_config, ros, domain=domain, node_name=args.node_name,
                        namespace=args.namespace, twin_id=args.twin_id, wait=args.connect_timeout, ready=ready)
    report = result.report
    if args.summary_json:
        write_summary(args.summary_json, report)
    received = ", ".join(f"{t} {n}" for t, n in report["received"].items())
    print(f"bridged {result.steps} steps; took {received}", flush=True)
    for line in result.lines:
        print(f"  {line}")
    for topic, reasons in report["rejected"].items():
        print(f"  refused on {topic}: " + "; ".join(f"{n} x {reason}" for reason, n in reasons.items()))
    for topic, types in report["other_types"].items():
        print(f"  ignored on {topic} (another type): " + "; ".join(f"{n} x {t}" for t, n in types.items()))
    nodes = ", ".join(report["ros_nodes"]) or "none"
    print(f"  ROS nodes seen: {nodes}", flush=True)
    return 0


def _cmd_report(args) -> int:
    from policies.experiments.report import render, report

    out = render(Path(args.runs), Path(args.out)) if args.render_only else report(
        args.plan, Path(args.runs), Path(args.out), args.jobs, args.address)
    print(f"wrote {out} (figures in {out.with_suffix('')}/, numbers in {Path(args.runs) / 'report.json'})")
    return 0


def _cmd_experiment_run(args) -> int:
    from policies.experiments import plan as plans

    if args.jobs and args.address:
        raise TwinError(f"--jobs is the CPUs of a local Ray; the cluster at --address {args.address} has its own")
    plan = plans.load(args.plan)  # before the engine's imports (torch, scipy): a broken plan is refused in a second
    if args.jobs and args.jobs < plan.cpus_per_run:  # Ray would hold its runs forever
        raise TwinError(f"--jobs {args.jobs} is fewer CPUs than one run of {plan.name} takes (cpus_per_run = "
                        f"{plan.cpus_per_run:g})")
    from policies.experiments import engine

    if args.dry_run:
        rates = dict(args.rate) if args.rate else engine.measure_rates(plan)
        missing = [a for a in plan.algorithms if a not in rates]
        if missing:
            raise TwinError(f"--rate gives no steps/s for {', '.join(missing)}"
                            + (" (a DQN run learns on the plan's fitted reward, so its speed is not measured: about "
                               "140 steps/s on one core here, docs/results.md)" if "dqn" in missing else ""))
        e = engine.estimate(plan, rates)
        print(f"{plan.name}: {e['runs']} runs ("
              + ", ".join(f"{a.upper()} {n} x {plan.budget[a]:,} steps" for a, n in e["runs_per_algorithm"].items())
              + f"), {plan.cpus_per_run:g} CPU each")
        for algo, hours in e["core_hours"].items():
            how = "given" if args.rate else "measured here"
            print(f"  {algo.upper()}: {rates[algo]:.1f} env steps/s per run ({how}) -> {hours:,.1f} core-hours")
        print(f"  total {e['total_core_hours']:,.1f} core-hours"
              + ("; the recording and the cross-validations come on top" if plan.analysis == "hallway" else "")
              + (f", and DAgger's {plan.study['dagger']['rounds']} rounds (each {plan.study['dagger']['episodes']} "
                 f"episodes recorded, a reward fitted"
                 + (f", a DQN of {plan.budget['dqn']:,} steps trained" if plan.study["dagger"]["learner"] == "dqn"
                    else "") + ")" if plan.study.get("dagger", {}).get("rounds") else "")
              + "; nothing was run (--dry-run)")
        return 0
    out = Path(args.out or f"experiments/{plan.name}")
    with engine.one_ray(args.jobs):
        if plan.analysis == "hallway":  # seed 001's demonstrations, reward and IRL come before the runs train
            from policies.experiments import hallway

            engine.prepare(plan, out, args.resume)  # the folder is checked (and claimed) before anything is written
            hallway.prepare(plan, out, address=args.address)
        record = engine.run(plan, out, address=args.address, resume=args.resume or plan.analysis == "hallway",
                            progress=True)
        from policies.experiments import writeup  # after the folder is checked: scipy's import takes seconds

        if plan.analysis in writeup.STUDIES:  # their figures come from evaluation episodes of every trained agent
            writeup.STUDIES[plan.analysis].evaluate(plan, out, address=args.address)
    path = writeup.write(plan, out, record)
    print(f"{plan.name}: {len(record['runs'])} runs in {out}; wrote {path} (numbers in {out / 'results.json'})")
    return 0


def _cmd_experiment_render(args) -> int:
    from policies.experiments import engine, writeup
    from policies.experiments import plan as plans

    out = Path(args.folder)
    if not (out / engine.EXPERIMENT_FILE).is_file():
        raise TwinError(f"{out} is not an experiment's folder (no {engine.EXPERIMENT_FILE})")
    plan = plans.load(args.plan or out / "plan.toml")
    record = json.loads((out / engine.EXPERIMENT_FILE).read_text())
    if plan.fingerprint() != record.get("fingerprint"):
        raise TwinError(f"{args.plan} is not the plan {out} ran (their designs differ)")
    path = writeup.write(plan, out, record, Path(args.out) if args.out else None)
    print(f"wrote {path}")
    return 0


def _rate(text: str) -> tuple[str, float]:
    algo, _, value = text.partition("=")
    try:
        rate = float(value)
    except ValueError:
        rate = 0.0
    if algo not in ("ppo", "sac", "dqn") or not rate > 0:
        raise argparse.ArgumentTypeError(f"expected ALGO=STEPS_PER_SECOND (e.g. sac=11.5), got {text!r}")
    return algo, rate


def _cmd_bench(args) -> int:
    from twin_cli.bench import bench

    bench(args.scenario, args.steps, args.seed, args.train, args.profile)
    return 0


def _add_run_arguments(p: argparse.ArgumentParser, names: list[str]) -> None:
    p.add_argument("scenario", nargs="?", choices=names, default=None,
                   help="scenario to run (optional with --config)")
    p.add_argument("--config", default=None, help="scenario configuration file (TOML; see twin config show)")
    p.add_argument("--steps", type=_positive_int, default=None, help="control steps to run (default: one episode)")
    p.add_argument("--seed", type=_non_negative_int, default=None, help="seed of every random stream (default 0)")
    p.add_argument("--p-right", type=_probability, default=None,
                   help="reaching: P(target on the right) in the episode's second half (default 0.5)")
    p.add_argument("--pedestrians", type=_pedestrians, default=None,
                   help="hallway: people in the corridor, 1-5 (default: drawn as in the study)")
    p.add_argument("--sparsity", choices=["light", "moderate", "heavy"], default=None,
                   help="home: how sparse the feedback is (default moderate)")
    p.add_argument("--policy", type=_policy, default="scripted",
                   help="who controls the robot: scripted (default), random, external (waits for a Zenoh client), "
                        "the folder of a trained agent (twin train --out), or service:NAME (twin policy serve)")
    p.add_argument("--service-endpoint", default=None,
                   help="with --policy service:NAME: where the service listens (default: as its configuration says)")
    p.add_argument("--service-config", default=None,
                   help="with --policy service:NAME: the Zenoh configuration the service wrote for its twins "
                        "(default ~/.cache/twin/services/NAME/zenoh-client.json5)")
    p.add_argument("--fmu-process", action="store_true", help="run the user-behaviour FMU in its own process")
    p.add_argument("--policy-process", action="store_true", help="run the policy in its own process")
    p.add_argument("--hosted", action="append", choices=["user", "policy"], default=None,
                   help="this participant is served by a host started elsewhere (twin host NAME, e.g. on another "
                        "machine through a router); needs --zenoh-config (repeat for both)")
    p.add_argument("--fmu", default=None, help="user-behaviour FMU to use (default: the one built from fmus/); it "
                                               "must fit the scenario's contract (twin fmu check)")
    p.add_argument("--map", dest="fmu_map", default=None, metavar="FILE.toml",
                   help="with --fmu: rename its variables onto the contract's (see twin fmu check)")
    p.add_argument("--realtime", action="store_true", help="pace the run to the wall clock")
    p.add_argument("--speed", type=_positive_float, default=1.0, help="with --realtime: simulated s per wall s")
    p.add_argument("--viz", action="store_true", help="serve a live Meshcat view (printed URL)")
    p.add_argument("--html", default=None, help="write a self-contained Meshcat replay of the run to FILE")
    p.add_argument("--summary-json", default=None, help="write the run's summary as JSON to FILE")
    p.add_argument("--record", default=None, metavar="FILE.mcap",
                   help="record every message of the run to MCAP: clock, outputs, CAN frames, the policy's "
                        "observations and decisions, the scene, the summary (twin replay reads it)")
    p.add_argument("--zenoh-port", type=_port, default=None,
                   help="loopback TCP port the master listens on (default: a free one; 7447 with --policy external)")
    p.add_argument("--zenoh-config", type=_readable_file, default=None,
                   help="your own Zenoh configuration (JSON5: TLS, user/password, access control) for the master and "
                        "its host processes, instead of the run's own credentials")
    p.add_argument("--client-config", default=None,
                   help="with --policy external: where to write the Zenoh configuration (mode 0600) the client "
                        "joins with (default ~/.cache/twin/twins/ID/zenoh-client.json5)")
    p.add_argument("--step-timeout", type=_positive_float, default=2.0,
                   help="seconds a participant in another process has to answer a step (default 2)")
    p.add_argument("--on-participant-loss", choices=["stop", "continue"], default="stop",
                   help="when a participant in another process dies or stays away past the grace: stop the run "
                        "(exit code 3, default) or continue on its safe outputs")
    p.add_argument("--participant-grace", type=_positive_float, default=60.0,
                   help="seconds a participant in another process may stay away before it counts as lost")
    p.add_argument("--connect-timeout", type=_positive_float, default=60.0,
                   help="seconds to wait for participants in other processes to appear (default 60)")
    p.add_argument("--twin-id", type=_key_chunk, default="0", help="twin id in Zenoh key expressions (default 0)")
    p.add_argument("--can-user-config", action="store_true",
                   help="let python-can's own configuration (~/.canrc, can.ini, CAN_* variables) choose the CAN bus, "
                        "e.g. socketcan or a real adapter (default: twin's own bus, whatever they say)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="twin", description="Co-simulation digital twin for service and social robots.")
    names = scenarios.names()
    parser.add_argument("-v", "--verbose", action="store_true", help="log more")
    parser.add_argument("--threads", type=_positive_int, default=1,
                        help="threads torch uses in each process of a run (default 1; the same in every process "
                             "keeps actions bit-identical wherever the policy runs)")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = commands.add_parser("run", help="run a scenario")
    _add_run_arguments(run, names)
    run.set_defaults(func=_cmd_run)

    fmu = commands.add_parser("fmu", help="build, validate and simulate FMUs")
    fmu_commands = fmu.add_subparsers(dest="fmu_command", required=True, parser_class=_Parser)
    build = fmu_commands.add_parser("build", help="compile an FMU from fmus/ and print its path")
    build.add_argument("model", nargs="?", default="UserBehaviour",
                       help="model folder in fmus/ (default UserBehaviour; UserBehaviour/fmi3 builds the same model "
                            "as an FMI 3.0 FMU)")
    build.add_argument("--out", default=None, help="output folder (default: twin's cache)")
    build.set_defaults(func=_cmd_fmu_build)
    validate = fmu_commands.add_parser("validate", help="validate an FMU as FMPy does; exits with the problem count")
    validate.add_argument("file", nargs="?", default=None, help="FMU file (default: the built UserBehaviour.fmu)")
    validate.add_argument("--strict", action="store_true",
                          help="count twin's warnings (a variable without a description or a Real without a unit) "
                               "as problems too")
    validate.set_defaults(func=_cmd_fmu_validate)
    check = fmu_commands.add_parser("check", help="check an FMU against a scenario's contract; exits with the "
                                                  "problem count")
    check.add_argument("file", help="the user model, an FMI 2.0 or 3.0 co-simulation FMU")
    check.add_argument("--scenario", required=True, choices=names, help="the scenario it is to play")
    check.add_argument("--map", default=None, metavar="FILE.toml",
                       help='rename the FMU\'s variables onto the contract\'s: [variables] "contract name" = '
                            '"the FMU\'s name"')
    check.set_defaults(func=_cmd_fmu_check)
    contract = fmu_commands.add_parser("contract", help="what a scenario sets on and reads from its user model")
    contract.add_argument("scenario", nargs="?", choices=names, help="the scenario (all of them with --docs)")
    contract.add_argument("--json", action="store_true", help="as JSON, for other tools (default: Markdown tables)")
    contract.add_argument("--docs", default=None, metavar="FILE.md",
                          help="rewrite the <!-- contract:SCENARIO --> blocks of FILE (docs/user-models.md)")
    contract.set_defaults(func=_cmd_fmu_contract)
    simulate = fmu_commands.add_parser("simulate", help="co-simulate one FMU through the master, write CSV")
    simulate.add_argument("file", help="FMI 2.0 or 3.0 co-simulation FMU")
    simulate.add_argument("--stop-time", type=_positive_float, default=None, help="end time in s (default: the FMU's)")
    simulate.add_argument("--step", type=_positive_float, default=None, help="communication step in s")
    simulate.add_argument("--start", action="append", default=[], metavar="NAME=VALUE", help="start value")
    simulate.add_argument("--out", default=None, help="CSV file (default <model>.csv)")
    simulate.set_defaults(func=_cmd_fmu_simulate)

    config = commands.add_parser("config", help="scenario configuration files")
    config_commands = config.add_subparsers(dest="config_command", required=True, parser_class=_Parser)
    show = config_commands.add_parser("show", help="print a scenario's default configuration, to copy and edit")
    show.add_argument("scenario", choices=names)
    show.set_defaults(func=_cmd_config_show)
    check = config_commands.add_parser("check", help="validate a configuration file")
    check.add_argument("file")
    check.set_defaults(func=_cmd_config_check)

    record = commands.add_parser("record", help="record demonstrations as a Minari dataset (learning from "
                                                "demonstration)")
    record.add_argument("scenario", choices=["hallway"])
    record.add_argument("--episodes", type=_positive_int, default=10, help="episodes to record (default 10)")
    record.add_argument("--out", required=True, help="folder for the dataset (becomes MINARI_DATASETS_PATH)")
    record.add_argument("--seed", type=_non_negative_int, default=0, help="seed of the first episode (default 0)")
    record.add_argument("--steps", type=_positive_int, default=None, help="steps per episode")
    record.add_argument("--pedestrians", type=_pedestrians, default=None, help="people in the corridor, 1-5")
    record.add_argument("--config", default=None, help="hallway configuration file")
    record.add_argument("--policy", type=_policy, default=None,
                        help="a learner drives (anything `twin run hallway --policy` takes) and the demonstrator "
                             "only labels its states: DAgger's aggregation (default: the demonstrator drives)")
    record.add_argument("--beta", type=float, default=0.0,
                        help="with --policy, the chance a step plays the demonstrator's sound instead (default 0)")
    record.set_defaults(func=_cmd_record)

    for name in ("irl", "bc"):
        learn = commands.add_parser(name, help="MaxEnt inverse RL of the sound choice from demonstrations (the hallway "
                                               "study): a reward, cross-validated" if name == "irl" else
                                    "behaviour cloning of the sound choice (the baseline of twin irl), cross-validated")
        learn.add_argument("scenario", choices=["hallway"])
        learn.add_argument("dataset", nargs="+", help="the dataset's folder, as `twin record hallway` printed it; "
                                                      "several are aggregated (DAgger: twin record --policy)")
        if name == "irl":
            learn.add_argument("--reward", choices=["linear", "ann"], default="linear",
                               help="linear in the features (L-BFGS-B) or the study's ANN 64-28-64-128-64")
        learn.add_argument("--classes", type=int, choices=[7, 3], default=7,
                           help="7 sounds, or 3: no_sound, positive_sound (happy, hello), other")
        learn.add_argument("--adjust", action="store_true", help="the study's confidence-interval label adjustment "
                                                                 "(with --classes 3)")
        learn.add_argument("--literal-adjust", action="store_true", help="the adjustment's case equation as the "
                                                                         "study prints it (docs/learning.md)")
        learn.add_argument("--folds", type=_positive_int, default=5, help="K of the cross-validation (default 5)")
        learn.add_argument("--epochs", type=_positive_int, default=None,
                           help="epochs: ANN epochs (default 100), L-BFGS-B iterations (default 200), trees of the "
                                "cloned forest (default 50)")
        learn.add_argument("--split", choices=["episodes", "rows"], default="episodes",
                           help="folds of whole episodes (default) or of rows dealt by class (the study's)")
        learn.add_argument("--label", choices=["held", "decision"], default="held",
                           help="a sound labels the steps it plays (the study's frames, default) or its one step")
        learn.add_argument("--without", nargs="+", choices=["keypoints", "blocked_path", "speaking", "odometry"],
                           help="leave features out (an ablation)")
        learn.add_argument("--no-oversample", action="store_true", help="train on the folds as they are")
        learn.add_argument("--history", nargs="*", default=None, metavar="FEATURE",
                           choices=["since_blocked", "since_speaking", "since_stopped", "unanswered_stop"],
                           help="features of the past besides the study's, in s: since the path became blocked, "
                                "since the speaker started (these two if none is named), since the nearest person "
                                "walking away ahead stopped, since that stop while no sound has begun since")
        learn.add_argument("--seed", type=_non_negative_int, default=0, help="seed of folds, oversampling, weights")
        learn.add_argument("--out", default=None, help="folder for results.json and the figures")
        learn.set_defaults(func=_cmd_irl if name == "irl" else _cmd_bc)

    dqn = commands.add_parser("dqn", help="DQN choosing the hallway robot's sound on a learned (twin irl) reward; the "
                                          "motion from the scripted baseline")
    dqn.add_argument("scenario", choices=["hallway"])
    dqn.add_argument("--reward", required=True,
                     help="the --out folder of twin irl hallway --reward linear|ann (7 classes)")
    dqn.add_argument("--steps", type=_positive_int, default=20_000, help="training steps (default 20000)")
    dqn.add_argument("--seed", type=_non_negative_int, default=0, help="seed of the agent and the episodes")
    dqn.add_argument("--config", default=None, help="hallway configuration file")
    dqn.add_argument("--pedestrians", type=_pedestrians, default=None, help="people in the corridor, 1-5")
    dqn.add_argument("--episode-steps", type=_positive_int, default=None, help="steps per training episode")
    step_reward = dqn.add_mutually_exclusive_group()
    step_reward.add_argument("--log-policy", dest="step_reward", action="store_const", const="log_policy",
                             default="reward", help="reward a step with log pi(a|s), the IRL reward less its "
                                                    "log-partition in the state, not R(s,a)")
    step_reward.add_argument("--advantage", dest="step_reward", action="store_const", const="advantage",
                             help="reward a step with R(s,a) - max_a' R(s,a'): the reward's own sound scores 0 "
                                  "in every state")
    dqn.add_argument("--gamma", type=_probability, default=0.9, help="discount of the Bellman target (default 0.9)")
    dqn.add_argument("--warm-start", nargs="+", default=(), metavar="DATASET",
                     help="fit the Q-network to the reward of every sound at these datasets' states first (the "
                          "twin record folders the reward was fitted on)")
    dqn.add_argument("--supervised", action="store_true",
                     help="keep that fit as a term of the loss all through learning (DQfD's supervised term; "
                          "needs --warm-start)")
    dqn.add_argument("--out", default=None, help="the agent's folder (default dqn-hallway)")
    dqn.set_defaults(func=_cmd_dqn)

    belief = commands.add_parser("belief", help="the intent belief: particle filter with a learned likelihood")
    belief_commands = belief.add_subparsers(dest="belief_command", required=True, parser_class=_Parser)
    fit = belief_commands.add_parser("fit", help="log FMU episodes, fit the likelihood and transitions, evaluate")
    fit.add_argument("scenario", choices=names)
    fit.add_argument("--target", choices=["intent", "category"], default="intent",
                     help="what to track (home also has the behaviour category)")
    fit.add_argument("--episodes", type=_positive_int, default=16, help="logged episodes to fit on (default 16)")
    fit.add_argument("--held-out", type=_positive_int, default=5, help="episodes to evaluate on (default 5)")
    fit.add_argument("--seed", type=_non_negative_int, default=0, help="seed of the first logged episode")
    fit.add_argument("--steps", type=_positive_int, default=None, help="steps per episode (default: the scenario's)")
    fit.add_argument("--epochs", type=_positive_int, default=100, help="training epochs of the likelihood network")
    fit.add_argument("--particles", type=_positive_int, default=128, help="particles at the start (50-200)")
    fit.add_argument("--beta", type=float, default=None, help="resample when ESS < beta * M (default 0.5)")
    fit.add_argument("--out", default=None, help="file to write (default belief-SCENARIO.pt)")
    fit.set_defaults(func=_cmd_belief_fit)

    train = commands.add_parser("train", help="train an intent-aware PPO or SAC agent in the co-simulation")
    train.add_argument("scenario", nargs="?", choices=names, default=None)
    train.add_argument("--algo", choices=["ppo", "sac"], default="ppo", help="ppo (any scenario) or sac (reaching)")
    train.add_argument("--no-intent", action="store_true", help="the same agent without the intent belief")
    train.add_argument("--steps", type=_positive_int, default=None, help="training steps (default 100000)")
    train.add_argument("--seed", type=_non_negative_int, default=0)
    train.add_argument("--out", default=None, help="folder to write (default runs/SCENARIO-ALGO[-no-intent])")
    train.add_argument("--envs", type=_positive_int, default=None,
                       help="environments stepped together (default 8; with --env-processes one per core)")
    train.add_argument("--env-processes", action="store_true",
                       help="step the environments in worker processes (SubprocVecEnv), not all in this one")
    train.add_argument("--train-freq", type=_positive_int, default=None,
                       help="SAC: env steps per environment between updates (default 1)")
    train.add_argument("--gradient-steps", type=_gradient_steps, default=None,
                       help="SAC: gradient steps per update (default -1: one per env step collected, the study's "
                            "update-to-data ratio of 1)")
    train.add_argument("--net", type=_positive_int, nargs="+", default=None, metavar="UNITS",
                       help="hidden layer sizes of the policy and value networks (default: the scenario's; the "
                            "Reacher study's are --net 512 512 512)")
    train.add_argument("--learning-rate", type=_positive_float, default=None, metavar="RATE",
                       help="the optimisers' step size (default: the scenario's, 3e-4)")
    train.add_argument("--resume", default=None, metavar="DIR", help="continue the agent in DIR")
    train.add_argument("--config", default=None, help="scenario configuration file")
    train.add_argument("--belief", default=None, help="use this belief model (twin belief fit) instead of fitting one")
    train.add_argument("--belief-episodes", type=_positive_int, default=8, help="FMU episodes to fit the belief on")
    train.add_argument("--safe-kl", type=_positive_float, default=None, metavar="LAMBDA",
                       help="PPO: KL penalty towards a cloned safe policy, weight lambda_delta (eqs. 7-9)")
    train.add_argument("--safe-from", default="demonstrations", metavar="demonstrations|clone",
                       help="the KL penalty's safe policy: an MLP cloned from the scripted demonstrations (the "
                            "study's, default), or the agent itself as --warm-start and --dagger-rounds left it, "
                            "frozen")
    train.add_argument("--warm-start", action="store_true", help="clone the scripted policy into the agent before it "
                                                                  "learns (learning from demonstration)")
    train.add_argument("--demo-episodes", type=_positive_int, default=4, help="scripted episodes to clone "
                                                                               "(--safe-kl, --warm-start)")
    train.add_argument("--dagger-rounds", type=_non_negative_int, default=0, metavar="ROUNDS",
                       help="after --warm-start's clone, ROUNDS rounds of --demo-episodes episodes that the clone "
                            "drives while the scripted policy labels each state, the clone refitted to all labels "
                            "(DAgger; home); 0: none")
    train.add_argument("--no-masking", action="store_true", help="do not mask unsafe actions")
    train.add_argument("--constant-entropy", action="store_true",
                       help="PPO: a constant entropy coefficient, not eq. 17")
    train.add_argument("--constant-discount", action="store_true", help="PPO: a constant discount, not modulated by "
                                                                        "the belief's consistency")
    train.add_argument("--gamma-min", type=_probability, default=0.9, help="PPO: the discount at zero consistency")
    train.add_argument("--history", type=_non_negative_int, default=0, metavar="STATES",
                       help="encode the last STATES states with a GRU into the agent's features (the study's "
                            "interaction history, section 3.1: 10); 0: none")
    train.add_argument("--history-of", choices=("ticks", "decisions"), default="ticks",
                       help="what --history's states are: one a control step (default), or the state at each of "
                            "the agent's last decisions (the study's window of interactions)")
    train.add_argument("--long-term", type=_non_negative_int, default=0, metavar="SEGMENTS",
                       help="PPO: the multi-timescale value V_short + W_r e_long + b_r, e_long a BiGRU with attention "
                            "over the last SEGMENTS sub-trajectories of 10 states (eqs. 10-13); 0: none")
    train.add_argument("--automaton", action="store_true",
                       help="PPO, one discrete decision: a counterexample automaton learnt from the policy's failures "
                            "masks the transitions that fail and shapes the reward (section 3.4)")
    train.add_argument("--automaton-every", type=_positive_int, default=50, metavar="UPDATES",
                       help="policy updates between the automaton's rebuilds (default 50, the study's)")
    train.add_argument("--action-embedding", action="store_true",
                       help="give the agent its previous decision, embedded by a learnt W_a (eq. 1; discrete actions)")
    train.add_argument("--soft-update", type=_unit_interval, default=None, metavar="TAU",
                       help="PPO: train an online copy and move the acting network TAU of the way to it after each "
                            "update (the study's soft update, section 3.5; 1 is plain PPO)")
    train.add_argument("--critic-warmup", type=_non_negative_int, default=0, metavar="DECISIONS",
                       help="PPO: the updates of the first DECISIONS decisions train the value alone, the policy held "
                            "still (for a cloned policy, whose value knows the demonstrator's returns; default 0)")
    train.add_argument("--eval-every", type=_non_negative_int, default=0, help="steps between evaluations (default: "
                                                                              "a tenth of the run)")
    train.add_argument("--eval-episodes", type=_non_negative_int, default=2,
                       help="episodes per periodic evaluation (0: none)")
    train.add_argument("--checkpoint-every", type=_non_negative_int, default=0, help="steps between checkpoints "
                                                                                    "(default: a fifth of the run)")
    train.set_defaults(func=_cmd_train, train_options={  # dest -> (default, how it is given), for --resume
        a.dest: (a.default, a.option_strings[0] if a.option_strings else a.dest.upper())
        for a in train._actions if a.dest != "help"})

    evaluate = commands.add_parser("eval", help="a trained agent's scenario metrics over episodes, as a table and JSON")
    evaluate.add_argument("folder", nargs="?", default=None, help="the agent's folder (twin train --out)")
    evaluate.add_argument("--scenario", choices=names, default=None,
                          help="without a folder: evaluate --policy in this scenario")
    evaluate.add_argument("--config", default=None, help="without a folder: the scenario configuration file")
    evaluate.add_argument("--sparsity", choices=["light", "moderate", "heavy"], default=None,
                          help="home: the feedback sparsity (default: the configuration's)")
    evaluate.add_argument("--episodes", type=_positive_int, default=5)
    evaluate.add_argument("--seed", type=_non_negative_int, default=1000, help="seed of the first episode")
    evaluate.add_argument("--policy", type=_policy, default=None,
                          help="run this policy in the agent's place, for comparison (e.g. random)")
    evaluate.add_argument("--json", default=None, help="file for the JSON (default DIR/eval.json, or "
                                                       "eval-SCENARIO-POLICY.json without a folder)")
    evaluate.set_defaults(func=_cmd_eval)

    policy = commands.add_parser("policy", help="serve trained agents over Zenoh")
    policy_commands = policy.add_subparsers(dest="policy_command", required=True, parser_class=_Parser)
    serve = policy_commands.add_parser("serve", help="answer any number of twins (twin run --policy service:NAME)")
    serve.add_argument("folder", help="the agent's folder (twin train --out)")
    serve.add_argument("--name", type=_key_chunk, default=None,
                       help="the service's name in keys (default: the folder's name)")
    serve.add_argument("--listen", default=None,
                       help=f"Zenoh endpoint to listen on (default {DEFAULT_SERVICE_ENDPOINT}; with a --zenoh-config "
                            f"that connects to a router, nowhere)")
    serve.add_argument("--config", default=None,
                       help="where to keep the Zenoh configuration twins join with (mode 0600; default "
                            "~/.cache/twin/services/NAME/zenoh-client.json5)")
    serve.add_argument("--zenoh-config", type=_readable_file, default=None,
                       help="your own Zenoh configuration (TLS, user/password, access control) instead")
    serve.add_argument("--window-ms", type=_positive_float, default=2.0,
                       help="ms to wait for other twins' queries of the same tick, to batch them (default 2)")
    serve.add_argument("--duration", type=_positive_float, default=None, help="stop after this many s (default: "
                                                                              "run until interrupted)")
    serve.set_defaults(func=_cmd_policy_serve)

    report = commands.add_parser("report", help="train the runs of docs/results/report.md (three experiment plans, "
                                                "run as twin experiment runs them), evaluate and write them up")
    report.add_argument("--plan", choices=["full", "quick"], default="full",
                        help="full: the results' budgets (about an hour on 2 cores); quick: tiny, to check the "
                             "pipeline")
    report.add_argument("--runs", default="runs", help="folder of the runs, an experiment folder per scenario in it "
                                                       "(finished runs kept, stopped ones continued; default runs)")
    report.add_argument("--out", default="docs/results/report.md",
                        help="the Markdown to write (figures in the folder beside it)")
    report.add_argument("--jobs", type=_positive_int, default=2, help="CPUs of the local Ray the jobs run on "
                                                                      "(default 2)")
    report.add_argument("--address", default=None, help="run the jobs on this Ray cluster (HOST:PORT) instead")
    report.add_argument("--render-only", action="store_true", help="write the Markdown and figures again from "
                                                                   "RUNS/report.json, running nothing")
    report.set_defaults(func=_cmd_report)

    experiment = commands.add_parser("experiment", help="run an experiment plan (configs/experiments/) on Ray")
    experiment_commands = experiment.add_subparsers(dest="experiment_command", required=True)
    run_plan = experiment_commands.add_parser("run", help="train every run of a plan, then analyse and write it up")
    run_plan.add_argument("plan", help="the plan file (TOML)")
    run_plan.add_argument("--out", default=None, help="folder of the experiment (default experiments/NAME)")
    run_plan.add_argument("--address", default=None, help="an existing Ray cluster's head (HOST:PORT); default: a "
                                                          "local Ray on 127.0.0.1")
    run_plan.add_argument("--jobs", type=_positive_int, default=None, help="CPUs of the local Ray the runs share "
                                                                           "(default: every CPU of this machine)")
    run_plan.add_argument("--resume", action="store_true", help="continue the experiment in --out, keeping its "
                                                                "finished runs")
    run_plan.add_argument("--dry-run", action="store_true", help="print the run count and the core-hours at this "
                                                                 "machine's measured training speed; run nothing")
    run_plan.add_argument("--rate", type=_rate, action="append", metavar="ALGO=STEPS_PER_S",
                          help="with --dry-run: a run's steps/s to assume instead of measuring it (repeatable)")
    run_plan.set_defaults(func=_cmd_experiment_run)
    render = experiment_commands.add_parser("render", help="write an experiment's analysis and figures again")
    render.add_argument("folder", help="the experiment's folder")
    render.add_argument("--plan", default=None, help="the plan's file to describe it with (its design must be the "
                                                     "one the folder ran; default: FOLDER/plan.toml)")
    render.add_argument("--out", default=None, metavar="FILE.md",
                        help="write the Markdown here, results.json and the figures in the folder beside it named "
                             "after it (docs/results.md: docs/results/); default: the experiment's folder")

    render.set_defaults(func=_cmd_experiment_render)

    keys = commands.add_parser("keys", help="a CA, certificates, credentials and Zenoh configurations for TLS with "
                                            "mutual authentication, user/password and access control")
    keys.add_argument("folder", help="an empty folder to write them to")
    keys.add_argument("--endpoint", default="tls/localhost:7447",
                      help="where the twin's master listens (a tls/ endpoint; default tls/localhost:7447)")
    keys.add_argument("--host", action="append", default=None,
                      help="a name or address the certificates are for (repeat; default localhost and 127.0.0.1)")
    keys.add_argument("--days", type=_positive_int, default=365, help="how long the certificates are valid")
    keys.add_argument("--router", action="store_true",
                      help="the endpoint is a Zenoh router's (twin router): write router.json5 too, and configurations "
                           "that only connect to it, for a deployment across machines")
    keys.set_defaults(func=_cmd_keys)

    router = commands.add_parser("router", help="a Zenoh router joining a deployment's machines (docs/deployment.md)")
    router.add_argument("--listen", action="append", default=None,
                        help="an endpoint to listen on, e.g. tcp/10.0.0.1:7447 (repeat; default: where --zenoh-config "
                             "says)")
    router.add_argument("--zenoh-config", type=_readable_file, default=None,
                        help="the router's Zenoh configuration (twin keys DIR --router writes router.json5)")
    router.set_defaults(func=_cmd_router)

    host = commands.add_parser("host", help="serve a participant of twins on this machine (twin run --hosted NAME)")
    host.add_argument("name", choices=["user", "policy"], help="the participant: user (the FMU) or policy")
    host.add_argument("--zenoh-config", type=_readable_file, required=True,
                      help="the Zenoh configuration it joins with (twin keys DIR --router writes twin.json5)")
    host.add_argument("--twin-id", type=_key_chunk, default="0", help="the twin's id (default 0)")
    host.add_argument("--connect", action="append", default=None,
                      help="a Zenoh endpoint to connect to (default: as the configuration says)")
    host.add_argument("--fmu", type=_readable_file, default=None,
                      help="user: this machine's copy of the master's FMU (default: the master's path; refused if "
                           "its sha256 is not the master's)")
    host.add_argument("--runs", type=_positive_int, default=None, help="serve this many runs, then exit (default: "
                                                                       "until interrupted)")
    host.set_defaults(func=_cmd_host)

    replay = commands.add_parser("replay", help="rebuild a recorded run's summary from its MCAP recording "
                                                "(twin run --record) and check its trajectory hash")
    replay.add_argument("recording", help="the FILE.mcap")
    replay.add_argument("--summary-json", default=None, help="write the rebuilt summary (with --policy: the "
                                                              "agreement) as JSON to FILE")
    replay.add_argument("--html", default=None, help="also write the run's self-contained Meshcat replay to FILE, "
                                                     "from the recording alone")
    replay.add_argument("--policy", default=None, metavar="DIR|scripted|random",
                        help="re-score: how often this policy's decisions on the recorded observations agree with "
                             "the recorded ones (reaching, hallway; docs/protocol.md)")
    replay.set_defaults(func=_cmd_replay)

    protocol = commands.add_parser("protocol", help="the Zenoh protocol's machine-readable definitions")
    protocol_commands = protocol.add_subparsers(dest="protocol_command", required=True)
    schema = protocol_commands.add_parser("schema", help="the JSON Schemas of its messages: list them, print one "
                                                         "(NAME) or write them all (--out)")
    schema.add_argument("name", nargs="?", default=None, help="a schema to print, e.g. reaching/policy-step")
    schema.add_argument("--out", default=None, help="write every schema to this folder (NAME.schema.json)")
    schema.set_defaults(func=_cmd_protocol_schema)
    conformance = protocol_commands.add_parser(
        "check", help="play a mock master at an external policy (any language) and say which protocol rules it "
                      "keeps: twin protocol check SCENARIO -- COMMAND ({config}: its Zenoh configuration)")
    conformance.add_argument("scenario", choices=names)
    conformance.add_argument("--steps", type=_positive_int, default=20, help="ordinary steps to send (default 20)")
    conformance.add_argument("--timeout", type=_positive_float, default=30.0,
                             help="s to wait for the client to join and to answer init (default 30)")
    conformance.set_defaults(func=_cmd_protocol_check, command=[])  # the client's command: after --
    model = protocol_commands.add_parser("model", help="the robots' physical model (joints, axes, links, masses, "
                                                       "limits) as Markdown, from their URDFs")
    model.add_argument("--out", default=None, help="write it to this file (docs/robots.md) instead of printing it")
    model.set_defaults(func=_cmd_protocol_model)

    ros2 = commands.add_parser("ros2", help="ROS 2 interop over rmw_zenoh (docs/ros2.md)")
    ros2_commands = ros2.add_subparsers(dest="ros2_command", required=True, parser_class=_Parser)
    bridge = ros2_commands.add_parser(
        "bridge", help="join a `twin run SCENARIO --policy external` as its policy and give it a ROS 2 node on "
                       "rmw_zenoh: state on ROS topics every step, commands from /cmd_vel and others")
    bridge.add_argument("scenario", choices=names)
    bridge.add_argument("--client-config", required=True, metavar="FILE",
                        help="the Zenoh client configuration the twin writes (twin run ... --client-config FILE)")
    bridge.add_argument("--domain", type=_domain, default=None, metavar="N",
                        help="ROS domain id (default: ROS_DOMAIN_ID, else 0)")
    bridge.add_argument("--namespace", type=_ros_namespace, default="/", metavar="/NS",
                        help="the node's namespace; its topics go under it, /clock excepted (default /)")
    bridge.add_argument("--node-name", type=_ros_name, default="twin_bridge", metavar="NAME",
                        help="the ROS node's name (default twin_bridge)")
    bridge.add_argument("--ros-listen", action="append", default=[], metavar="ENDPOINT",
                        help="where the ROS side listens (repeatable; default tcp/127.0.0.1:0, for the router's "
                             "peers). Alone, without --ros-connect: ROS nodes connect here, no router")
    bridge.add_argument("--ros-connect", action="append", default=[], metavar="ENDPOINT",
                        help="where the ROS side connects (repeatable; default rmw_zenohd's tcp/127.0.0.1:7447)")
    bridge.add_argument("--ros-config", type=_readable_file, default=None, metavar="FILE",
                        help="the ROS side's own Zenoh configuration (e.g. rmw_zenoh's session configuration), "
                             "instead of --ros-listen and --ros-connect")
    bridge.add_argument("--twin-id", type=_key_chunk, default="0", metavar="ID", help="the twin's id (default 0)")
    bridge.add_argument("--connect-timeout", type=_positive_float, default=60.0, metavar="S",
                        help="s to wait for the client configuration and then for the twin's init (default 60)")
    bridge.add_argument("--summary-json", default=None, metavar="FILE",
                        help="write what the bridge did as JSON to FILE")
    bridge.set_defaults(func=_cmd_ros2_bridge)

    bench = commands.add_parser("bench", help="measure control steps per second")
    bench.add_argument("scenario", choices=names)
    bench.add_argument("--steps", type=_positive_int, default=2000, help="steps per measurement (default 2000)")
    bench.add_argument("--seed", type=_non_negative_int, default=0)
    bench.add_argument("--profile", action="store_true",
                       help="profile the env row (cProfile, by own time; its rate is then slowed down)")
    bench.add_argument("--train", action="append", choices=["ppo", "sac"], default=[],
                       help="also measure this algorithm learning (repeatable): env steps/s with 1 env and with "
                            "twin train's default")
    bench.set_defaults(func=_cmd_bench)
    return parser


# Exit codes: 0 done; 1 an error (one line on stderr); 2 a usage mistake; 3 a participant in another process
# was lost; 130 interrupted (SIGINT or SIGTERM). A run writes its --summary-json whichever way it ends.
EXIT_PARTICIPANT_LOST = 3


def _interrupt(signum, frame) -> None:
    """SIGTERM unwinds like Ctrl-C, so host processes and sessions are closed on the way out."""
    raise KeyboardInterrupt


def set_threads(count: int) -> None:
    """torch's thread count in this process and every process it starts (hosts, environment workers)."""
    os.environ["OMP_NUM_THREADS"] = str(count)
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(count)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    # `twin protocol check SCENARIO -- COMMAND ...`: the client's command line is not ours to parse
    # (argparse mistakes its options for twin's under subcommands).
    cut = argv.index("--") if "--" in argv and {"protocol", "check"} <= set(argv[:argv.index("--")]) else len(argv)
    args = build_parser().parse_args(argv[:cut])
    if args.func is _cmd_protocol_check:
        args.command = argv[cut + 1:]
    set_threads(args.threads)
    signal.signal(signal.SIGTERM, _interrupt)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="twin: %(message)s")
    try:
        return args.func(args)
    except ParticipantLost as error:
        print(f"twin: error: {one_line(error)}", file=sys.stderr)
        return EXIT_PARTICIPANT_LOST
    except TwinError as error:
        print(f"twin: error: {one_line(error)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("twin: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of our output went away (`twin run ... | head`): nothing to tell it
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
