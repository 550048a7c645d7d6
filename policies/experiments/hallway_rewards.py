"""Where a hallway plan keeps its rewards and the datasets each is fitted on, and the DQN trained on one:
shared by the hallway analysis (DAgger's rounds, policies.experiments.hallway) and the engine (the plan's
DQN runs), which import it and not each other."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from policies.experiments.plan import step_reward


def demonstrations(out: Path) -> Path:
    """The plan's demonstrations (the Minari dataset `twin record` wrote)."""
    from policies.record import DATASET_ID

    return Path(out) / "demonstrations" / DATASET_ID


def round_dataset(out: Path, k: int) -> Path:
    """DAgger's round k: the states its learner visited, labelled by the demonstrator."""
    from policies.record import DATASET_ID

    return Path(out) / "dagger" / f"round-{k}" / DATASET_ID


def round_reward(study: dict[str, Any], out: Path, k: int) -> Path:
    """The reward fitted on the demonstrations and DAgger's rounds 1..k (study: Plan.study); the last round's
    is the runs' reward/."""
    return Path(out) / ("reward" if k == study["dagger"]["rounds"] else f"dagger/reward-{k}")


def reward_datasets(out: Path, k: int) -> list[Path]:
    """What reward-k is fitted on: the demonstrations and DAgger's rounds 1..k."""
    return [demonstrations(out)] + [round_dataset(out, j) for j in range(1, k + 1)]


def train_dqn(study: dict[str, Any], out: Path, k: int, agent: Path, steps: int, seed: int, config: Path) -> None:
    """A DQN on reward-k (the runs' reward/ when k is the last round) into `agent`, with the plan's step
    reward, warm-started (with [reward] warm_start) on the datasets that reward was fitted on, and held to
    that fit while it learns with [reward] supervised. One of
    `steps` there already is kept; it has no saves to continue from, so a stopped one trains again."""
    from policies.agents.dqn.sound import train
    from policies.agents.info import AgentInfo, is_agent

    if is_agent(agent) and AgentInfo.load(agent).steps >= steps:
        return
    shutil.rmtree(agent, ignore_errors=True)
    warm = reward_datasets(out, k) if study["reward"]["warm_start"] else ()
    train(str(round_reward(study, out, k)), str(agent), steps, seed=seed, config=str(config), progress=False,
          step_reward=step_reward(study["reward"]), warm_start_from=warm, supervised=study["reward"]["supervised"])
