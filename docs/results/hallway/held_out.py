"""A hallway plan's policies on seeds it was never shaped on (docs/results.md, "held-out seeds").

    python docs/results/hallway/held_out.py PLAN OUT [--seed 2000] [--episodes 20] [--jobs 2]

PLAN, OUT: the plan and the folder `twin experiment run PLAN --out OUT` filled. Every run and the reward,
demonstrator and scripted robot play EPISODES episodes from SEED, as the plan's own evaluation plays its
seeds (1,000 on), and the same figures are printed (events handled, sound macro precision and recall,
95 % t intervals); OUT/held-out-SEED.json keeps them. The plans' recipes were changed after misses were
traced on seeds 1,000-1,009, so their own evaluation seeds are no longer a clean test; these are.
"""

import argparse
import dataclasses
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from policies.experiments import hallway
from policies.experiments import plan as plans

WHO = ("demonstrator", "scripted", "reward")


def play(plan_path: str, out: str, who: str, seed: int, episodes: int) -> list[dict]:
    plan = plans.load(plan_path)
    plan = dataclasses.replace(plan, evaluation={**plan.evaluation, "episodes": episodes})
    path = Path(out) / f".held-out-{seed}-{who}.json"
    hallway._play(plan, Path(out), who, str(path), seed)
    summaries = json.loads(path.read_text())["summaries"]
    path.unlink()
    return summaries


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("plan")
    parser.add_argument("out")
    parser.add_argument("--seed", type=int, default=2000)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    runs = [r.name for r in plans.load(args.plan).runs()]
    with ProcessPoolExecutor(args.jobs) as pool:
        played = dict(zip([*runs, *WHO], pool.map(play, *zip(*[(args.plan, args.out, who, args.seed, args.episodes)
                                                                for who in [*runs, *WHO]]))))
    algos = sorted({name.split("-seed")[0] for name in runs})
    for algo in algos:
        played[f"{algo} (all)"] = [s for name in runs if name.startswith(f"{algo}-seed") for s in played[name]]
    results = {who: hallway._closed_loop(summaries) for who, summaries in played.items()}
    for who, summaries in played.items():
        results[who]["missed"] = [[args.seed + i % args.episodes, event] for i, s in enumerate(summaries)
                                  for event, n in s["events_handled"].items() if n < s["events_presented"][event]]
    (Path(args.out) / f"held-out-{args.seed}.json").write_text(json.dumps(results, indent=1) + "\n")
    print(f"seeds {args.seed}-{args.seed + args.episodes - 1}, {args.episodes} episodes a policy")
    print("| policy | block | guide | greet | sound macro precision | macro recall | missed (seed, event) |")
    print("|---|---|---|---|---|---|---|")
    for who, r in results.items():
        cells = [f"{r['handled'][e]['mean']:.2f} [{r['handled'][e]['ci'][0]:.2f}, {r['handled'][e]['ci'][1]:.2f}]"
                 for e in ("block", "guide", "greet")]
        p = r["macro_precision"]
        print(f"| {who} | {' | '.join(cells)} | {p['mean']:.3f} [{p['ci'][0]:.3f}, {p['ci'][1]:.3f}] | "
              f"{r['macro_recall']['mean']:.3f} | {r['missed'] or 'none'} |")


if __name__ == "__main__":
    main()
