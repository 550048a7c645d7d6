"""`twin eval DIR`: a trained agent in the real co-simulation, episode after episode, summed up.

Each episode is `twin run SCENARIO --config DIR/config.toml --policy DIR --seed S`; the table and the JSON
give the mean over the episodes of every figure of the run summary (per key for the per-event and
per-task figures; counts are summed where a rate is their ratio).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from policies.agents.store import AgentInfo
from twin.scenarios.run import RunOptions, run_scenario

SKIP = {"trajectory_sha256", "participant_misses", "wall_time_s", "real_time_factor", "steps_per_second"}


def _mean(values: list) -> Any:
    present = [v for v in values if v is not None]
    if not present:
        return None
    if isinstance(present[0], dict):
        return {key: _mean([v.get(key) for v in present]) for key in present[0]}
    if isinstance(present[0], (int, float)) and not isinstance(present[0], bool):
        return float(np.mean(present))
    return present[0]


def aggregate(summaries: list[dict]) -> dict[str, Any]:
    means = {key: _mean([s.get(key) for s in summaries]) for key in summaries[0] if key not in SKIP}
    if "tasks_requested" in means:  # home: completion over all episodes' requests, not the mean of ratios
        requested = {t: sum(s["tasks_requested"][t] for s in summaries) for t in summaries[0]["tasks_requested"]}
        done = {t: sum(s["tasks_completed"][t] for s in summaries) for t in requested}
        means["completion_rate"] = {t: (done[t] / requested[t] if requested[t] else None) for t in requested}
    return means


def evaluate(folder: Path, episodes: int = 5, seed: int = 1000, policy: str | None = None,
             overrides: dict[str, Any] | None = None, progress: bool = True) -> dict[str, Any]:
    """Runs the agent (or `policy` in its place, for comparison) on seeds seed, seed+1, …

    overrides: run flags in place of the training configuration's (p_right, sparsity, pedestrians).
    """
    folder = Path(folder)
    info = AgentInfo.load(folder)
    runs = []
    for n in tqdm(range(episodes), desc=f"evaluating {folder.name}", unit="episode", leave=False,
                  disable=not progress):
        options = RunOptions(scenario=info.scenario, config=str(folder / "config.toml"), seed=seed + n,
                             policy=policy or str(folder.resolve()), **(overrides or {}))
        runs.append(run_scenario(options, quiet=True))
    return {"agent": str(folder), "scenario": info.scenario, "algo": info.algo, "intent": info.intent,
            "policy": policy or "agent", "overrides": overrides or {}, "episodes": episodes,
            "seeds": [seed + n for n in range(episodes)],
            "mean": aggregate(runs), "runs": runs}


def table(result: dict[str, Any]) -> str:
    """The mean figures, one per line."""
    lines = [f"{result['scenario']} {result['algo'].upper()}{'' if result['intent'] else ' (no intent)'}, "
             f"policy {result['policy']}: mean over {result['episodes']} episodes"]

    def rows(prefix: str, value) -> None:
        if isinstance(value, dict):
            for key, inner in value.items():
                rows(f"{prefix}.{key}" if prefix else key, inner)
        elif isinstance(value, float):
            lines.append(f"  {prefix:<36} {value:12.4f}")
        elif value is not None:
            lines.append(f"  {prefix:<36} {value!s:>12}")

    rows("", result["mean"])
    return "\n".join(lines)


def write(result: dict[str, Any], path: Path) -> None:
    Path(path).write_text(json.dumps(result, indent=2) + "\n")
