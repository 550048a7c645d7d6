"""An agent's folder: everything needed to run, evaluate, serve or resume it (its record, agent.json,
without torch: policies.agents.info).

    agent.json        what was trained: scenario, algorithm, options, hyperparameters, steps, wall time
    config.toml       the scenario configuration it was trained with
    model.zip         the Stable-Baselines3 model (its own format)
    belief.pt         the intent belief (unless --no-intent)
    safe_policy.pt    π_safe of the KL penalty (with --safe-kl; --safe-from clone: the clone's weights)
    checkpoints/      model_<steps>_steps.zip, every --checkpoint-every steps
    monitor/          per-episode returns and lengths (Stable-Baselines3 Monitor CSV)
    measures.csv      the scenario's moments of interest through training (reaching: the hand at each ISI end)
    progress.json     steps done and the recent mean return, rewritten every few seconds while it trains
    eval/             periodic evaluations (evaluations.npz)
    tb/               TensorBoard logs
    learning_curve.png
"""

from __future__ import annotations

from pathlib import Path

import torch

from policies.agents.common.automaton import CounterexampleAutomaton
from policies.agents.common.context import AgentContext, View
from policies.agents.common.safety import ClonedSafePolicy, SafePolicy
from policies.agents.common.view import make_context
from policies.agents.info import AUTOMATON_FILE, BELIEF_FILE, AgentInfo, check_learner
from policies.agents.ppo.ppo import IntentPPO
from policies.agents.sac.sac import IntentSAC
from twin.errors import TwinError


def belief_file(folder: Path, info: AgentInfo) -> Path | None:
    """The agent's belief model, None for a --no-intent agent."""
    return Path(folder) / BELIEF_FILE if info.intent else None


def agent_context(folder: Path, info: AgentInfo, config, belief=None) -> AgentContext:
    """The context the trained agent in `folder` decides in; belief: its belief model if already loaded."""
    automaton = CounterexampleAutomaton.load(Path(folder) / AUTOMATON_FILE) if info.automaton else None
    return make_context(info.scenario, config, belief or belief_file(folder, info), info.kl_weight, view_of(info),
                        automaton)


def view_of(info: AgentInfo) -> View:
    """How the agent saw its scenario in training."""
    return View(info.masking, info.intent_in_state, info.history, info.previous_action, info.long_term,
                info.history_of)


def algorithm(name: str):
    """The learner class of `twin train`'s agents (a `twin dqn` agent is served by twin run and twin eval only)."""
    check_learner(name)
    return {"ppo": IntentPPO, "sac": IntentSAC}[name]


def save_safe_policy(policy: SafePolicy | ClonedSafePolicy, folder: Path) -> None:
    if isinstance(policy, ClonedSafePolicy):
        saved = {"kind": "clone", "weights": policy.policy.state_dict()}
    else:
        saved = {"state_size": policy.net[0].in_features, "hidden": policy.net[0].out_features, "std": policy.std,
                 "weights": policy.state_dict()}
    torch.save(saved, Path(folder) / "safe_policy.pt")


def load_safe_policy(folder: Path, model) -> SafePolicy | ClonedSafePolicy:
    """π_safe of the agent in `folder`, whose loaded model is `model` (a cloned π_safe is a copy of its
    policy's structure with the saved weights)."""
    saved = torch.load(Path(folder) / "safe_policy.pt", weights_only=True)
    if saved.get("kind") == "clone":
        policy = ClonedSafePolicy(model.policy)
        policy.policy.load_state_dict(saved["weights"])
        return policy
    policy = SafePolicy(saved["state_size"], model.action_space, saved["hidden"], saved["std"])
    policy.load_state_dict(saved["weights"])
    policy.eval()
    return policy


def load_model(folder: Path, info: AgentInfo, env=None, space=None):
    """The Stable-Baselines3 model of an agent folder, for acting (π_safe, which only training uses, is
    attached by a resumed run: load_safe_policy). space: the observation space it will be given (its
    AgentContext's); a model trained on another is refused."""
    folder = Path(folder)
    model = algorithm(info.algo).load(folder / "model.zip", env=env, device="cpu")
    if space is not None and model.observation_space != space:
        raise TwinError(f"{folder}: the agent's observation space does not match this version of twin "
                        f"or its agent.json")
    return model
