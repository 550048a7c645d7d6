"""How often Table 1's rules make a home decision a counterexample, for the scripted and the random robot
at each sparsity (interruptible actions, home-interruptible.toml). Prints one line per cell.

    python docs/results/home/counterexamples.py [--episodes 5]

Each robot plays --episodes episodes (run seeds 50,000 on) in an agent's env with a counterexample
automaton that is never rebuilt (so it masks and shapes nothing); a decision counts once the automaton
keeps it as a sample (Table 1 drops those with less than half of the person's modalities present), and
is a counterexample when its sample is marked failed. Run on an older checkout it measures that
checkout's rules: it reads only the samples the automaton keeps.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from policies.agents.common.automaton import CounterexampleAutomaton
from policies.agents.common.view import agent_env
from policies.scripted import baseline
from twin import scenarios

CONFIG = Path(__file__).resolve().parent / "home-interruptible.toml"


def rate(robot: str, sparsity: str, episodes: int) -> tuple[int, int]:
    """(counterexamples, decisions kept) over the episodes."""
    config = dataclasses.replace(scenarios.get("home").configure(str(CONFIG), seed=0), sparsity=sparsity)
    automaton = CounterexampleAutomaton(int(scenarios.get("home").make_task(config).action_space.n),
                                        window=10**6)  # keeps every sample
    env = agent_env("home", config, automaton=automaton)
    scripted, rng = baseline("home", config), np.random.default_rng(0)
    failed = kept = 0
    try:
        for episode in range(episodes):
            scripted.reset(50_000 + episode)
            obs, _ = env.reset(options={"run_seed": 50_000 + episode})
            done = False
            while not done:
                if robot == "scripted":
                    action = env.unwrapped.controller.to_action(scripted.act(env.unwrapped.last_observation))
                else:
                    action = rng.choice(np.flatnonzero(obs["action_mask"]))
                before = len(automaton.samples)
                obs, _, terminated, truncated, _ = env.step(int(np.ravel(action)[0]))
                if len(automaton.samples) > before:
                    kept += 1
                    failed += automaton.samples[-1].failure
                done = terminated or truncated
    finally:
        env.close()
    return failed, kept


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--episodes", type=int, default=5)
    args = parser.parse_args()
    for robot in ("scripted", "random"):
        for sparsity in ("light", "moderate", "heavy"):
            failed, kept = rate(robot, sparsity, args.episodes)
            print(f"{robot}, {sparsity}: {failed} of {kept} decisions kept are counterexamples "
                  f"({100 * failed / kept:.1f} %)", flush=True)


if __name__ == "__main__":
    main()
