"""`twin bench`: control steps per second of a scenario in-process, distributed, and as a Gymnasium env.

Every measurement runs in this process, one after the other, so their ratios
compare like with like on the same machine and load. The baseline is the
co-simulation with every participant in the master's process.
"""

from __future__ import annotations

import time

from twin.run import RunOptions, run_scenario
from twin.transport.session import free_port

# Envs whose step is one control step (HomeAssistant-v0 steps one whole action, so it has no rate here).
ENVS = {"reaching": "twin/Reaching-v0", "hallway": "twin/Hallway-v0"}
BASELINE = "co-simulation in-process"
DISTRIBUTED = "co-simulation, FMU and policy processes"


def _env_rate(env_id: str, steps: int, seed: int) -> float:
    import gymnasium

    import twin.envs  # noqa: F401  (registers the envs)

    env = gymnasium.make(env_id, steps=steps + 1)
    try:
        env.reset(seed=seed)
        env.action_space.seed(seed)
        actions = [env.action_space.sample() for _ in range(steps)]
        started = time.perf_counter()
        for action in actions:
            env.step(action)
        return steps / (time.perf_counter() - started)
    finally:
        env.close()


def bench(scenario: str, steps: int, seed: int = 0) -> dict[str, float]:
    rates = {}
    for label, fmu_process, policy_process in ((BASELINE, False, False), (DISTRIBUTED, True, True)):
        summary = run_scenario(RunOptions(scenario=scenario, steps=steps, seed=seed, fmu_process=fmu_process,
                                          policy_process=policy_process, zenoh_port=free_port()), quiet=True)
        rates[label] = summary["steps_per_second"]
    if scenario in ENVS:
        rates[f"{ENVS[scenario]} (random actions)"] = _env_rate(ENVS[scenario], steps, seed)
    width = max(map(len, rates))
    print(f"twin bench {scenario}: {steps} control steps each; ratio to the {BASELINE}")
    for label, rate in rates.items():
        print(f"  {label:<{width}}  {rate:8.1f} steps/s  {rate / rates[BASELINE]:5.2f}")
    return rates
