"""The final agents of a cloned-first home plan, played as the plan evaluates them (25 episodes from seed
100,000 at the run's sparsity, policies.experiments.home.play) but with an automaton of no states in place
of the one training left them: what the automaton's masks cost at evaluation.

    python docs/results/home/automaton_off.py OUT INTO

OUT is the plan's folder after `twin experiment run`; the agents' copies and their summaries (INTO/RUN.json,
as the plan's own OUT/evaluations/RUN.json) go to INTO.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from warm import agent_copy  # beside this script (python puts the script's folder first on sys.path)

from policies.experiments import plan as plans
from policies.experiments.home import cell_of, evaluations_folder, percent, play, sparsity_of


def without_automaton(run: Path, into: Path) -> Path:
    """A copy of the agent in `run` whose automaton has no states (it masks nothing, shapes nothing)."""
    return agent_copy(run, into, run / "model.zip")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("out", type=Path, help="the plan's folder")
    parser.add_argument("into", type=Path, help="where the copies and their summaries go")
    args = parser.parse_args()
    plan = plans.load(args.out / "plan.toml")
    with ProcessPoolExecutor(2) as pool:
        jobs = {run.name: pool.submit(play, str(without_automaton(args.out / "runs" / run.name, args.into / run.name)),
                                      None, None, plan.evaluation["episodes"], sparsity_of(run),
                                      str(args.into / f"{run.name}.json"), run.steps) for run in plan.runs()}
    summaries = lambda path: [json.loads(Path(path).read_text())["summaries"]]  # noqa: E731
    for name, job in jobs.items():
        print(f"{name}: without its automaton {percent(cell_of(summaries(job.result()))['completion'])}, with it "
              f"{percent(cell_of(summaries(evaluations_folder(args.out) / f'{name}.json'))['completion'])}",
              file=sys.stderr)


if __name__ == "__main__":
    main()
