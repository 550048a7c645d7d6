"""`twin bench`: control steps per second of a scenario in-process, distributed, as a Gymnasium env, and learning.

Every measurement runs in this process, one after the other, so their ratios
compare like with like on the same machine and load. The baseline is the
co-simulation with every participant in the master's process.
"""

from __future__ import annotations

import cProfile
import pstats
import tempfile
import time
from pathlib import Path

from twin import scenarios
from twin.errors import TwinError
from twin.scenarios.run import RunOptions, run_scenario

BASELINE = "co-simulation in-process"
DISTRIBUTED = "co-simulation, FMU and policy processes"
RECORDING = "co-simulation in-process, --record to MCAP"


def _env_rate(scenario: str, steps: int, seed: int, profile: bool = False) -> tuple[float, int]:
    """Control steps per second of the scenario's env on random actions, and how many actions it took (an
    action of twin/HomeAssistant-v0 lasts many control steps). profile: also print where the time went
    (cProfile, which slows the loop down about twofold; the rate is then not comparable)."""
    env = scenarios.get(scenario).env(steps=steps + 1)
    profiler = cProfile.Profile() if profile else None
    try:
        env.reset(seed=seed)
        env.action_space.seed(seed)
        decisions, started = 0, time.perf_counter()
        if profiler:
            profiler.enable()
        while env.master.tick < steps:
            env.step(env.action_space.sample())
            decisions += 1
        rate = env.master.tick / (time.perf_counter() - started)
    finally:
        if profiler:
            profiler.disable()
        env.close()
    if profiler:
        print(f"where {steps} steps of {scenarios.get(scenario).env_id} went (cProfile, by own time):")
        pstats.Stats(profiler).sort_stats("tottime").print_stats(20)
    return rate, decisions


def bench(scenario: str, steps: int, seed: int = 0, train: list[str] | tuple = (),
          profile: bool = False) -> dict[str, float]:
    """The rows: the co-simulation in-process (the baseline), distributed and recorded, the env on random actions,
    and for each algorithm in `train` its env steps/s while it learns, with one env and with `twin
    train`'s default number. profile: print a profile of the env row (and report its slowed rate)."""
    learnable = scenarios.get(scenario).task.algorithms
    for algo in train:
        if algo not in learnable:
            raise TwinError(f"--train {algo}: the {scenario} scenario learns with {' or '.join(learnable)}")
    rates = {BASELINE: run_scenario(RunOptions(scenario=scenario, steps=steps, seed=seed),
                                    quiet=True)["steps_per_second"]}
    with tempfile.TemporaryDirectory(prefix="twin-bench-") as folder:  # the baseline, recorded (twin.recording)
        recorded = RunOptions(scenario=scenario, steps=steps, seed=seed, record=str(Path(folder) / "run.mcap"))
        summary = run_scenario(recorded, quiet=True)
        rates[RECORDING] = summary["steps_per_second"]
        cost = summary.get("recording", {})
    # Last of the co-simulations: its host processes may still be exiting while the next row runs.
    rates[DISTRIBUTED] = run_scenario(RunOptions(scenario=scenario, steps=steps, seed=seed, fmu_process=True,
                                                 policy_process=True), quiet=True)["steps_per_second"]
    env_rate, decisions = _env_rate(scenario, steps, seed, profile)
    decisions_differ = decisions != steps  # an action lasts many control steps (home)
    rates[f"{scenarios.get(scenario).env_id} (random actions, {decisions} decisions"
          + (f", {env_rate * decisions / steps:.1f} decisions/s)" if decisions_differ else ")")] = env_rate
    if train:
        from policies.agents.options import default_envs
        from policies.agents.train import training_rate

        for algo in train:
            for envs in sorted({1, default_envs()}):
                agent_steps, control_steps = training_rate(scenario, algo, steps, envs, seed)
                decisions = f", {agent_steps:.1f} decisions/s" if decisions_differ else ""
                rates[f"{algo.upper()} learning, {envs} env{'s' if envs > 1 else ''}{decisions}"] = control_steps
    width = max(map(len, rates))
    print(f"twin bench {scenario}: {steps} control steps each (learning: {steps} agent steps); "
          f"control steps per second and the ratio to the {BASELINE}")
    for label, rate in rates.items():
        print(f"  {label:<{width}}  {rate:8.1f} steps/s  {rate / rates[BASELINE]:5.2f}")
    if cost.get("recorder_cpu_share") is not None:  # the recorded row's ratio, without the machine's other load
        print(f"  recording, within its run: the recorder took {cost['recorder_cpu_us_per_step']:.0f} µs of CPU a "
              f"step, {100 * cost['recorder_cpu_share']:.1f} % of the stepping thread's (a ratio of "
              f"{1 - cost['recorder_cpu_share']:.2f})")
    return rates
