"""`twin bench`: control steps per second of the in-process env and of the distributed co-simulation.

Both measurements run in this process, one after the other, so their ratio
compares like with like on the same machine and load.
"""

from __future__ import annotations

import time

import numpy as np

from twin.errors import TwinError
from twin.run import RunOptions, run_scenario
from twin.transport.session import free_port


def _env_rate(steps: int, seed: int) -> float:
    import gymnasium

    import twin.envs  # noqa: F401  (registers the envs)

    env = gymnasium.make("twin/Reaching-v0", steps=steps + 1)
    try:
        env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        actions = rng.uniform(-1.0, 1.0, (steps, env.action_space.shape[0])).astype(np.float32)
        started = time.perf_counter()
        for action in actions:
            env.step(action)
        return steps / (time.perf_counter() - started)
    finally:
        env.close()


def bench(scenario: str, steps: int, seed: int = 0) -> dict[str, float]:
    if scenario != "reaching":
        raise TwinError(f"no benchmark for scenario '{scenario}'")
    rates = {"env in-process": _env_rate(steps, seed)}
    for label, fmu_process, policy_process in (("co-simulation in-process", False, False),
                                               ("co-simulation, FMU and policy processes", True, True)):
        summary = run_scenario(RunOptions(scenario=scenario, steps=steps, seed=seed, fmu_process=fmu_process,
                                          policy_process=policy_process, zenoh_port=free_port()), quiet=True)
        rates[label] = summary["steps_per_second"]
    width = max(map(len, rates))
    print(f"twin bench {scenario}: {steps} control steps each")
    for label, rate in rates.items():
        print(f"  {label:<{width}}  {rate:8.1f} steps/s")
    ratio = rates["env in-process"] / rates["co-simulation, FMU and policy processes"]
    print(f"  ratio env in-process / distributed co-simulation: {ratio:.2f}")
    return rates
