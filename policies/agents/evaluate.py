"""`twin eval DIR`: a trained agent in the real co-simulation, episode after episode, summed up; `twin eval
--scenario S --policy P`: any policy (scripted, random, an agent, a service) the same way.

Each episode is `twin run SCENARIO --config DIR/config.toml --policy DIR --seed S`; the table and the JSON
give the mean over the episodes of every figure of the run summary (per key for the per-event and
per-task figures; counts are summed where a rate is their ratio; lists, such as every latency, are
joined) and, for every number that varies, the
half-width of its 95 % confidence interval over the episodes (Student's t).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from policies.agents.info import AgentInfo
from twin.scenarios.run import RunOptions, run_scenario

SKIP = {"trajectory_sha256", "participant_misses", "wall_time_s", "real_time_factor", "steps_per_second"}


def _mean(values: list) -> Any:
    present = [v for v in values if v is not None]
    if not present:
        return None
    if isinstance(present[0], dict):
        return {key: _mean([v.get(key) for v in present]) for key in present[0]}
    if isinstance(present[0], list):  # every episode's values (latencies, scores): all of them, in order
        return [x for v in present for x in v]
    if isinstance(present[0], (int, float)) and not isinstance(present[0], bool):
        return float(np.mean(present))
    return present[0]


def _interval(values: list) -> Any:
    """The 95 % confidence half-width of the mean (t distribution), per key for dicts; None for one value."""
    present = [v for v in values if v is not None]
    if not present:
        return None
    if isinstance(present[0], dict):
        return {key: _interval([v.get(key) for v in present]) for key in present[0]}
    if len(present) < 2 or not isinstance(present[0], (int, float)) or isinstance(present[0], bool):
        return None
    from scipy import stats

    return float(stats.t.ppf(0.975, len(present) - 1) * np.std(present, ddof=1) / np.sqrt(len(present)))


def aggregate(summaries: list[dict]) -> dict[str, Any]:
    means = {key: _mean([s.get(key) for s in summaries]) for key in summaries[0] if key not in SKIP}
    if "tasks_requested" in means:  # home: completion over all episodes' requests, not the mean of ratios
        requested = {t: sum(s["tasks_requested"][t] for s in summaries) for t in summaries[0]["tasks_requested"]}
        done = {t: sum(s["tasks_completed"][t] for s in summaries) for t in requested}
        means["completion_rate"] = {t: (done[t] / requested[t] if requested[t] else None) for t in requested}
    return means


def episodes_of(scenario: str, policy: str, config: str | None, episodes: int, seed: int,
                overrides: dict[str, Any] | None = None, progress: bool = True) -> list[dict]:
    """The run summaries of `policy` on seeds seed, seed+1, … (config: a configuration file, None: the
    scenario's defaults; overrides: run flags such as sparsity)."""
    runs = []
    for n in tqdm(range(episodes), desc=f"evaluating {Path(policy).name}", unit="episode", leave=False,
                  disable=not progress):
        options = RunOptions(scenario=scenario, config=config, seed=seed + n, policy=policy, **(overrides or {}))
        runs.append(run_scenario(options, quiet=True))
    return runs


def evaluate(folder: Path | None, episodes: int = 5, seed: int = 1000, policy: str | None = None,
             overrides: dict[str, Any] | None = None, progress: bool = True, scenario: str | None = None,
             config: str | None = None) -> dict[str, Any]:
    """Runs the agent in `folder` (or `policy` in its place, for comparison) on seeds seed, seed+1, …; with
    no folder, `policy` in `scenario` (with `config`, a configuration file, or the scenario's defaults).

    overrides: run flags in place of the configuration's (p_right, sparsity, pedestrians).
    """
    if folder is not None:
        folder = Path(folder)
        info = AgentInfo.load(folder)
        scenario, config, algo, intent = info.scenario, str(folder / "config.toml"), info.algo, info.intent
    else:
        algo, intent = None, None
    runs = episodes_of(scenario, policy or str(folder.resolve()), config, episodes, seed, overrides, progress)
    return {"agent": str(folder) if folder else None, "scenario": scenario, "algo": algo, "intent": intent,
            "policy": policy or "agent", "config": config, "overrides": overrides or {}, "episodes": episodes,
            "seeds": [seed + n for n in range(episodes)],
            "mean": aggregate(runs), "ci95": _interval([{k: v for k, v in r.items() if k not in SKIP} for r in runs]),
            "runs": runs}


def table(result: dict[str, Any]) -> str:
    """The mean figures, one per line."""
    who = (f"{result['algo'].upper()}{'' if result['intent'] else ' (no intent)'}, " if result.get("algo") else "")
    lines = [f"{result['scenario']} {who}policy {result['policy']}: mean over {result['episodes']} episodes "
             f"(± the 95 % interval's half-width)"]

    def rows(prefix: str, value, interval) -> None:
        if isinstance(value, dict):
            for key, inner in value.items():
                rows(f"{prefix}.{key}" if prefix else key, inner,
                     interval.get(key) if isinstance(interval, dict) else None)
        elif isinstance(value, float):
            spread = f" ± {interval:.4f}" if isinstance(interval, float) else ""
            lines.append(f"  {prefix:<36} {value:12.4f}{spread}")
        elif value is not None:
            lines.append(f"  {prefix:<36} {value!s:>12}")

    rows("", result["mean"], result.get("ci95") or {})
    return "\n".join(lines)


def write(result: dict[str, Any], path: Path) -> None:
    Path(path).write_text(json.dumps(result, indent=2) + "\n")
