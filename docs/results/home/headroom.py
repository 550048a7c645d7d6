"""How much better than the scripted robot a home policy can be: the scripted robot against variants of it
that a learner could become, on the plans' evaluation episodes (50 from seed 100,000, interruptible actions,
one sparsity level), paired episode by episode. Writes headroom/SPARSITY.json and headroom/SPARSITY.png
beside this script and prints the table docs/results.md ("How much room there is") quotes.

    python docs/results/home/headroom.py [--sparsity heavy] [--episodes 50]

Why: a request lives only until the person changes their mind (an intent change, about one in 1,000
control steps, or a change of behaviour category), so completion is bounded by how fast the robot gets
to a request's end, not only by whether it understands it. The variants:

- waits in ROOM (the living room, the person's, and the bathroom, in the middle of the flat): the scripted
  robot, which when asked nothing stays where its last action left it, goes to ROOM's service point
  instead and waits there (a placement a policy could learn: the reaching study's anticipatory
  "centering", in the flat);
- listens every tick: the scripted robot hears only when it is asked for a decision (every decision_period
  while an action runs, and when the person starts to speak), so its window of the last five utterances
  spans seconds; this one hears every control step, as the agents' belief does (Policy.observe);
- hears perfectly: the scripted robot with speech, semantic input and the semantic embedding free of
  dropout and noise (configuration, not policy: the bound of understanding better);
- listens every tick, hears perfectly: knows each request from the control step it is first said (the
  person speaks as a request begins), the bound of understanding faster and better together;
- listens every tick, waits in the living room: the two changes a policy could make, together.

Each variant's cells are kept in headroom/SPARSITY/ and only missing ones are played again.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import matplotlib
import numpy as np
from paired import points, rates  # beside this script (python puts the script's folder first on sys.path)

from policies.experiments.analysis import mean_ci
from policies.experiments.home import EVAL_SEED, SPARSITIES, episode_rates, percent
from policies.scripted.home import HomeBaseline
from twin import plugins
from twin.scenarios.home.actions import index
from twin.scenarios.user_behaviour import ROOMS, TASKS

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
CONFIG = HERE / "home-interruptible.toml"  # the plans' configuration: decision_period = 1.0, defaults otherwise
WAITING_ROOMS = ("living_room", "bathroom")  # the person's room, and the one in the middle of the flat
HEARING = {"speech_dropout": 0.0, "semantic_dropout": 0.0, "semantic_noise": 0.0}


class WaitingBaseline(HomeBaseline):
    """The scripted robot that, asked nothing and holding nothing, drives to `room` (its service point) when
    it is in another room, and waits (None: waits where it is, as the scripted robot does)."""

    def __init__(self, config, room: int | None) -> None:
        super().__init__(config)
        self.waiting_room = room

    def _plan(self, room: int, holding: int) -> tuple[int, str | None]:
        if (self.waiting_room is not None and self.request is None and not self.chatting and holding < 0
                and room != self.waiting_room):
            return index("navigate", self.waiting_room), None
        return super()._plan(room, holding)


class ListeningBaseline(WaitingBaseline):
    """The scripted robot that hears every control step, not only when it is asked for a decision (and, given
    a room, waits there)."""

    def observe(self, obs) -> None:
        self._clock = obs.tick * self.dt
        super()._listen(obs.vector)

    def _listen(self, v) -> None:
        """Heard in observe already."""


def _listening(argument: str, request) -> ListeningBaseline:
    return ListeningBaseline(request.config, ROOMS.index(argument) if argument else None)


def _waiting(argument: str, request) -> WaitingBaseline:
    return WaitingBaseline(request.config, ROOMS.index(argument))


def variants() -> dict[str, tuple[str, dict]]:
    """name -> (the --policy value, configuration keys in place of CONFIG's)."""
    return {"scripted": ("scripted", {}), "listens every tick": ("listening", {}),
            "hears perfectly": ("scripted", HEARING),
            **{f"waits in {room}": (f"waiting:{room}", {}) for room in WAITING_ROOMS},
            "listens every tick, hears perfectly": ("listening", HEARING),
            "listens every tick, waits in living_room": ("listening:living_room", {})}


def play(policy: str, keys: dict, sparsity: str, episodes: int, path: str) -> str:
    """One variant's episodes, in a worker process; writes their run summaries' counts to path."""
    import tomllib

    import torch

    from policies.agents.evaluate import episodes_of

    torch.set_num_threads(1)
    plugins.register("twin.policies", "waiting", _waiting)
    plugins.register("twin.policies", "listening", _listening)
    config = CONFIG
    if keys:  # the configuration with these keys changed, beside the cell
        text = CONFIG.read_text()
        for key, value in keys.items():
            lines = [f"{key} = {value}" if line.split("=")[0].strip() == key else line for line in text.splitlines()]
            if lines == text.splitlines():
                raise SystemExit(f"headroom.py: {key} is not in {CONFIG}")
            text = "\n".join(lines) + "\n"
        config = Path(path).with_suffix(".toml")
        config.write_text(text)
        tomllib.loads(text)  # still a configuration
    runs = episodes_of("home", policy, str(config), episodes, EVAL_SEED, {"sparsity": sparsity}, progress=False)
    keep = ("tasks_requested", "tasks_completed", "intent_change_latencies_s", "policy_decisions")
    Path(path).write_text(json.dumps({"policy": policy, "keys": keys, "sparsity": sparsity, "seed": EVAL_SEED,
                                      "summaries": [{k: r[k] for k in keep} for r in runs]}) + "\n")
    return path


def _current(path: Path, policy: str, keys: dict, args) -> bool:
    """Whether the cell at path was played as asked (policy, configuration keys, sparsity, episodes)."""
    if not path.is_file():
        return False
    cell = json.loads(path.read_text())
    return ((cell["policy"], cell["keys"], cell["sparsity"], len(cell["summaries"]))
            == (policy, keys, args.sparsity, args.episodes))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--sparsity", choices=SPARSITIES, default="heavy")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    if args.episodes < 2:
        raise SystemExit(f"headroom.py: --episodes must be at least 2 for an interval, got {args.episodes}")
    folder = HERE / "headroom" / args.sparsity
    folder.mkdir(parents=True, exist_ok=True)
    paths = {name: folder / f"{re.sub('[^a-z_]+', '-', name)}.json" for name in variants()}
    todo = {name: spec for name, spec in variants().items() if not _current(paths[name], *spec, args)}
    with ProcessPoolExecutor(args.workers) as pool:
        jobs = [pool.submit(play, policy, keys, args.sparsity, args.episodes, str(paths[name]))
                for name, (policy, keys) in todo.items()]
        for n, job in enumerate(jobs, 1):
            print(f"played {Path(job.result()).name} ({n} of {len(jobs)})", file=sys.stderr)

    cells = {name: json.loads(path.read_text()) for name, path in paths.items()}
    scripted = rates(paths["scripted"])
    table = {}
    for name, cell in cells.items():
        own = rates(paths[name])
        pairs = [100 * (a - s) for a, s in zip(own, scripted) if a is not None and s is not None]
        latencies = [x for s in cell["summaries"] for v in s["intent_change_latencies_s"].values() for x in v]
        table[name] = {"completion": mean_ci(own), "paired_points": mean_ci(pairs) if name != "scripted" else None,
                       "by_task": {t: mean_ci(episode_rates(cell["summaries"], t)) for t in TASKS},
                       "median_latency_s": float(np.median(latencies)) if latencies else None,
                       "decisions_per_episode": mean_ci([s["policy_decisions"] for s in cell["summaries"]])}
    (folder.parent / f"{args.sparsity}.json").write_text(json.dumps(
        {"sparsity": args.sparsity, "episodes": args.episodes, "seed": EVAL_SEED, "variants": table}, indent=2) + "\n")

    print(f"| robot ({args.sparsity} sparsity, {args.episodes} episodes) | completion (95 % CI) | "
          f"paired with scripted (points) | {' | '.join(TASKS)} | median intent-change latency | decisions an "
          f"episode |")
    print("|---|---|---|---|---|---|---|---|")
    for name, row in table.items():
        tasks = " | ".join(f"{100 * row['by_task'][t]['mean']:.1f} %" for t in TASKS)
        latency = "-" if row["median_latency_s"] is None else f"{row['median_latency_s']:.2f} s"
        paired = points(row["paired_points"]) if row["paired_points"] else "-"  # the scripted robot's own row
        print(f"| {name} | {percent(row['completion'])} | {paired} | {tasks} | {latency} | "
              f"{row['decisions_per_episode']['mean']:.0f} |")
    _plot(table, folder.parent / f"{args.sparsity}.png", args)


def _plot(table: dict, path: Path, args) -> None:
    """Each variant's paired difference from the scripted robot, with its 95 % interval."""
    names = [n for n in table if n != "scripted"]
    paired = [table[n]["paired_points"] for n in names]
    means = [p["mean"] for p in paired]
    halves = [(p["ci"][1] - p["ci"][0]) / 2 for p in paired]
    fig, ax = plt.subplots(figsize=(8, 0.45 * len(names) + 1.4))
    ax.barh(names, means, xerr=halves, color=["tab:blue" if m > 0 else "tab:red" for m in means], capsize=3)
    ax.axvline(0.0, color="0.3", linewidth=1)
    for y, name in enumerate(names):
        ax.annotate(f"{100 * table[name]['completion']['mean']:.1f} %", (max(means) + max(halves) + 0.5, y),
                    va="center", fontsize=8)
    ax.invert_yaxis()
    scripted = 100 * table["scripted"]["completion"]["mean"]
    ax.set_xlabel(f"points from the scripted robot's {scripted:.1f} % of tasks completed, same episodes, 95 % interval")
    ax.set_title(f"Variants of the scripted robot, {args.sparsity} sparsity, {args.episodes} episodes", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"wrote {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
