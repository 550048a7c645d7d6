"""Which of an agent's inputs let a clone of the scripted home robot do its tasks? Prints the table of
docs/results.md ("What the learners see") and writes clones.json beside this script.

    python docs/results/home/clones.py [--train 48] [--held-out 12] [--play 25]

It records --train + --held-out episodes of the scripted robot at moderate sparsity with interruptible
actions (home-interruptible.toml; run seeds 50,000 on, as twin train's demonstrations) as an agent sees
them: at each decision the state, the intent belief (fitted as twin train fits it: 8 episodes, seed 0),
the previous decision, and the states of the last 10 decisions. For each set of inputs it fits the agents'
network (three layers of 128, tanh) by maximum likelihood to the scripted decisions of the first --train
episodes, illegal actions masked as the agents' are; reports the share of held-out decisions it repeats
(all of them, and those other than `continue`); and lets the clone play --play episodes on the evaluation
seeds of the home plans (100,000 on), scored as they are: tasks completed over requested per episode,
mean and 95 % t interval. Pure cloning, no reinforcement learning: it asks whether the inputs carry what
the scripted robot acts on, which its memory of the request otherwise holds. About 10 minutes on one core.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from policies.agents.common.context import View
from policies.agents.common.view import agent_env
from policies.belief.fit import fit_belief
from policies.experiments.analysis import mean_ci
from policies.scripted import baseline
from twin import scenarios
from twin.scenarios.home import observation as o
from twin.scenarios.home.actions import CONTINUE
from twin.scenarios.user_behaviour import TASKS

HERE = Path(__file__).resolve().parent
CONFIG = HERE / "home-interruptible.toml"
WINDOW = 10  # decisions of history, the study's window length
INTENT_AXES = slice(o.SEMANTIC.start + o.EMBEDDING_INTENTS.start, o.SEMANTIC.start + o.EMBEDDING_INTENTS.stop)
# name: (the intent axes left in the states, the inputs besides the state)
INPUTS = {
    "state without intent (no intent, plain PPO)": (False, ()),
    "state without intent, previous decision, last 10 decisions' states": (False, ("previous", "decisions")),
    "state": (True, ()),
    "state, belief, previous decision (the full method's but its history)": (True, ("belief", "previous")),
    "state, belief, previous decision, last 10 decisions' states": (True, ("belief", "previous", "decisions")),
}


def features(obs: dict, decisions: list[np.ndarray], intent: bool, extra: tuple[str, ...]) -> np.ndarray:
    """One input set's vector at a decision; decisions: the states at the episode's earlier decisions."""
    window = np.zeros((WINDOW, o.SIZE), np.float32)
    if decisions:
        window[-len(decisions[-WINDOW:]):] = decisions[-WINDOW:]
    state = obs["state"].copy()
    if not intent:
        state[INTENT_AXES] = 0.0
        window[:, INTENT_AXES] = 0.0
    parts = [state] + [{"belief": obs.get("belief"), "previous": obs.get("previous_action"),
                        "decisions": window.ravel()}[name] for name in extra]
    return np.concatenate(parts).astype(np.float32)


def record(env, config, episodes: int) -> list[list[tuple[dict, int]]]:
    """The scripted robot's episodes on run seeds 50,000 on: (observation, decision) at each decision."""
    scripted, recorded = baseline("home", config), []
    for episode in tqdm(range(episodes), desc="scripted episodes", unit="episode", leave=False):
        scripted.reset(50_000 + episode)
        obs, _ = env.reset(options={"run_seed": 50_000 + episode})
        steps, done = [], False
        while not done:
            action = int(np.ravel(env.unwrapped.controller.to_action(scripted.act(env.unwrapped.last_observation)))[0])
            steps.append((obs, action))
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
        recorded.append(steps)
    return recorded


def table(episodes: list[list[tuple[dict, int]]], intent: bool, extra: tuple[str, ...]):
    """Inputs, decisions and masks of every decision of the episodes."""
    x, y, masks = [], [], []
    for steps in episodes:
        states = []
        for obs, action in steps:
            x.append(features(obs, states, intent, extra))
            y.append(action)
            masks.append(obs["action_mask"])
            states.append(obs["state"])
    return torch.tensor(np.array(x)), torch.tensor(y), torch.tensor(np.array(masks))


def clone(x: torch.Tensor, y: torch.Tensor, masks: torch.Tensor, epochs: int = 100) -> nn.Module:
    torch.manual_seed(0)
    net = nn.Sequential(nn.Linear(x.shape[1], 128), nn.Tanh(), nn.Linear(128, 128), nn.Tanh(),
                        nn.Linear(128, 128), nn.Tanh(), nn.Linear(128, masks.shape[1]))
    optimiser = torch.optim.Adam(net.parameters(), lr=1e-3)
    for _ in range(epochs):
        for batch in torch.randperm(len(y)).split(256):
            loss = nn.functional.cross_entropy(decide(net, x[batch], masks[batch]), y[batch])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
    return net


def decide(net: nn.Module, x: torch.Tensor, masks: torch.Tensor) -> torch.Tensor:
    return net(x).masked_fill(masks < 0.5, -1e8)


def play(net: nn.Module, env, intent: bool, extra: tuple[str, ...], episodes: int) -> list[float]:
    """Tasks completed over requested in each episode the clone plays (run seeds 100,000 on)."""
    rates = []
    for episode in tqdm(range(episodes), desc="clone playing", unit="episode", leave=False):
        obs, _ = env.reset(options={"run_seed": 100_000 + episode})
        states, done = [], False
        while not done:
            with torch.no_grad():
                action = int(decide(net, torch.tensor(features(obs, states, intent, extra))[None],
                                    torch.tensor(obs["action_mask"])[None]).argmax())
            states.append(obs["state"])
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
        user = env.unwrapped.master.outputs["user"]
        requested = sum(user[f"home.tasks_requested_{t}"] for t in TASKS)
        if requested:
            rates.append(sum(user[f"home.tasks_completed_{t}"] for t in TASKS) / requested)
    return rates


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--train", type=int, default=48, help="scripted episodes cloned")
    parser.add_argument("--held-out", type=int, default=12, help="scripted episodes the accuracy is measured on")
    parser.add_argument("--play", type=int, default=25, help="episodes each clone plays")
    args = parser.parse_args()
    config = scenarios.get("home").configure(str(CONFIG), seed=0)
    with tempfile.TemporaryDirectory() as folder:
        belief = Path(folder) / "belief.npz"
        fit_belief("home", episodes=8, held_out=2, seed=0, config=str(CONFIG)).save(belief)
        env = agent_env("home", config, belief, None, View(history=WINDOW, previous_action=True))
        try:
            episodes = record(env, config, args.train + args.held_out)
            results = {}
            for name, (intent, extra) in INPUTS.items():
                net = clone(*table(episodes[:args.train], intent, extra))
                x, y, masks = table(episodes[args.train:], intent, extra)
                with torch.no_grad():
                    right = (decide(net, x, masks).argmax(1) == y).numpy()
                acting = (y != CONTINUE).numpy()
                results[name] = {"accuracy": float(right.mean()), "accuracy_not_continue": float(right[acting].mean()),
                                 "completion": mean_ci(play(net, env, intent, extra, args.play))}
                print(f"{name}: {results[name]}", file=sys.stderr)
        finally:
            env.close()
    (HERE / "clones.json").write_text(json.dumps({"train": args.train, "held_out": args.held_out, "play": args.play,
                                                  "clones": results}, indent=1))
    print(f"| inputs (clone of {args.train} scripted episodes) | held-out decisions repeated | "
          f"other than continue | task completion, {args.play} episodes |\n|---|---|---|---|")
    for name, r in results.items():
        c = r["completion"]
        print(f"| {name} | {r['accuracy']:.3f} | {r['accuracy_not_continue']:.3f} | {100 * c['mean']:.1f} % "
              f"[{100 * c['ci'][0]:.1f}, {100 * c['ci'][1]:.1f}] |")


if __name__ == "__main__":
    main()
