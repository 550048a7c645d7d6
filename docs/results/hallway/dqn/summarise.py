"""The table of docs/results.md's "DQN on the learned reward" from `twin eval --json` files (and the
demonstrator's, policies.agents.dqn.reference): python docs/results/hallway/dqn/summarise.py FILE.json ..."""

import json
import sys

import numpy as np
from scipy import stats


def interval(values):
    values = [v for v in values if v is not None]
    if len(values) < 2:
        return (float(np.mean(values)) if values else None), None
    return float(np.mean(values)), float(stats.t.ppf(0.975, len(values) - 1) * np.std(values, ddof=1)
                                         / np.sqrt(len(values)))


def macro(run, key):
    values = [v for v in run[key].values() if v is not None]
    return float(np.mean(values)) if values else None


for path in sys.argv[1:]:
    result = json.load(open(path))
    runs = result["runs"]
    figures = {f"handled.{e}": interval([r["events_handled"][e] / max(r["events_presented"][e], 1) for r in runs])
               for e in ("block", "guide", "greet")}
    figures["macro_precision"] = interval([macro(r, "sound_precision") for r in runs])
    figures["macro_recall"] = interval([macro(r, "sound_recall") for r in runs])
    figures["collisions"] = interval([r["collisions"] for r in runs])
    figures["goal_reached"] = interval([float(r["time_to_goal_s"] is not None) for r in runs])
    figures["time_to_goal_s"] = interval([r["time_to_goal_s"] for r in runs])
    figures["return"] = interval([r["episode_return"] for r in runs])
    print(path, "seeds", result["seeds"][0], "-", result["seeds"][-1], "episodes", len(runs))
    for name, (mean, half) in figures.items():
        print(f"  {name:18s} {mean if mean is None else round(mean, 3)} ± {half if half is None else round(half, 3)}")
