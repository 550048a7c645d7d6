"""Fit the learned home person on recorded home episodes and save its weights (weights.npz) and its fit on
held-out episodes (fit.json).

    twin run home --seed S --record data/home-S.mcap        # for S in 0..11: what the person did, tick by tick
    python fit.py data/home-*.mcap --held-out 4             # the last 4 recordings (by name) are held out

What it learns: one step of the person, from its own previous outputs and what the robot did (encoding.py).
What it is measured on: the held-out episodes, one step ahead (the recorded previous step given), against
two baselines that need no learning: persistence (this step = the previous one) and, for the signals, the
training mean. Needs twin (to read the recordings) and torch.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch
from encoding import (
    CATEGORIES,
    COUNTERS,
    FLAGS,
    GATE,
    GATE_OPEN,
    INTENTS,
    N_FEATURES,
    N_HEADS,
    REALS,
    P,
    features,
    split_heads,
)

from twin.errors import TwinError
from twin.recording import read_recording

HERE = Path(__file__).resolve().parent


def peers(contract: dict) -> dict[str, str]:
    """Each contract input -> the participant output that feeds it (world.room, policy.action_kind, ...)."""
    return {v["name"]: v["peers"][0] for v in contract["inputs"]}


def episode(path: Path, feeds: dict[str, str]) -> dict[str, np.ndarray]:
    """A recording as arrays: the features of every step t >= 1 and what the person output then."""
    outputs = read_recording(path).outputs
    ticks = sorted(outputs)
    user = [outputs[t]["user"] for t in ticks]
    x, reals, flags, intent, category, went_up, gate = [], [], [], [], [], [], []
    increments = {c: 0 for c in COUNTERS}
    for i in range(1, len(ticks)):
        # the person steps first in a tick: it sees what the robot's participants output the tick before
        before = outputs[ticks[i - 1]]
        inputs = {name: before[peer.split(".", 1)[0]][peer.split(".", 1)[1]] for name, peer in feeds.items()}
        x.append(features(user[i - 1], increments, inputs, np.zeros(len(REALS)), np.ones(len(REALS))))
        now = user[i]
        increments = {c: int(now[P + c] > user[i - 1][P + c]) for c in COUNTERS}
        reals.append([now[P + r] for r in REALS])
        flags.append([float(now[P + f]) for f in FLAGS])
        intent.append(now[P + "intent"])
        category.append(now[P + "category"])
        went_up.append([increments[c] for c in COUNTERS])
        gate.append([bool(now[P + GATE[r]]) == GATE_OPEN.get(GATE[r], False) for r in REALS])
    first = user[0]
    return {"x": np.array(x), "reals": np.array(reals), "flags": np.array(flags), "intent": np.array(intent),
            "category": np.array(category), "went_up": np.array(went_up, dtype=float),
            "present": np.array(gate),
            "initial": np.array([first[P + r] for r in REALS] + [float(first[P + f]) for f in FLAGS]
                                + [first[P + "intent"], first[P + "category"]] + [first[P + c] for c in COUNTERS])}


def stack(episodes: list[dict]) -> dict[str, np.ndarray]:
    return {k: np.concatenate([e[k] for e in episodes]) for k in episodes[0] if k != "initial"}


def standardise(data: dict, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """The features with the previous step's reals standardised (they are the first len(REALS) columns)."""
    x = data["x"].copy()
    x[:, :len(REALS)] = (x[:, :len(REALS)] - mean) / std
    return x


class Net(torch.nn.Module):
    def __init__(self, hidden: int) -> None:
        super().__init__()
        self.layers = torch.nn.Sequential(torch.nn.Linear(N_FEATURES, hidden), torch.nn.Tanh(),
                                          torch.nn.Linear(hidden, hidden), torch.nn.Tanh(),
                                          torch.nn.Linear(hidden, N_HEADS))

    def forward(self, x):
        return self.layers(x)


def losses(out, batch, mean_t, std_t):
    edges = [len(REALS), len(FLAGS), INTENTS, CATEGORIES, len(COUNTERS)]
    reals, flags, intent, category, went_up = torch.split(out, edges, dim=-1)
    target = (batch["reals"] - mean_t) / std_t
    present = batch["present"]
    mse = (((reals - target) ** 2) * present).sum() / present.sum().clamp(min=1)
    bce = torch.nn.functional.binary_cross_entropy_with_logits
    ce = torch.nn.functional.cross_entropy
    return (mse + bce(flags, batch["flags"]) + ce(intent, batch["intent"]) + ce(category, batch["category"])
            + bce(went_up, batch["went_up"]))


def log_loss(p: np.ndarray, y: np.ndarray) -> float:
    p = np.clip(p, 1e-7, 1 - 1e-7)
    return float(-np.mean(y * np.log(p) + (1 - y) * np.log(1 - p)))


def evaluate(weights_forward, data: dict, mean, std, train_rates) -> dict:
    """One-step-ahead fit on `data` against persistence and the training mean / base rate."""
    out = weights_forward(standardise(data, mean, std))
    reals, flags, intent, category, went_up = split_heads(out)
    predicted = reals * std + mean
    present = data["present"]
    previous_reals = data["x"][:, :len(REALS)]  # unstandardised in data["x"]
    result = {}
    nrmse = {"network": [], "persistence": [], "training_mean": []}
    for j in range(len(REALS)):
        mask = present[:, j]
        if mask.sum() < 10:
            continue
        truth = data["reals"][mask, j]

        def rmse(guess, truth=truth):
            return float(np.sqrt(np.mean((guess - truth) ** 2)))

        scale = float(np.std(truth)) or 1.0
        nrmse["network"].append(rmse(predicted[mask, j]) / scale)
        nrmse["persistence"].append(rmse(previous_reals[mask, j]) / scale)
        nrmse["training_mean"].append(rmse(np.full(mask.sum(), mean[j])) / scale)
    result["signals_rmse_over_sd"] = {k: round(float(np.mean(v)), 4) for k, v in nrmse.items()}
    p_flags = 1 / (1 + np.exp(-flags))
    previous_flags = data["x"][:, len(REALS):len(REALS) + len(FLAGS)]
    result["flags"] = {
        f: {"accuracy": round(float(np.mean((p_flags[:, j] > 0.5) == (data["flags"][:, j] > 0.5))), 4),
            "persistence_accuracy": round(float(np.mean(previous_flags[:, j] == data["flags"][:, j])), 4),
            "log_loss": round(log_loss(p_flags[:, j], data["flags"][:, j]), 4),
            "base_rate_log_loss": round(log_loss(np.full(len(p_flags), train_rates["flags"][j]),
                                                 data["flags"][:, j]), 4)}
        for j, f in enumerate(FLAGS)}
    start = len(REALS) + len(FLAGS)
    for name, logits, truth, width in (("intent", intent, data["intent"], INTENTS),
                                       ("category", category, data["category"], CATEGORIES)):
        previous = data["x"][:, start:start + width].argmax(axis=1)
        result[name] = {"accuracy": round(float(np.mean(logits.argmax(axis=1) == truth)), 4),
                        "persistence_accuracy": round(float(np.mean(previous == truth)), 4)}
        start += width
    p_up = 1 / (1 + np.exp(-went_up))
    result["counter_increments"] = {
        "log_loss": round(float(np.mean([log_loss(p_up[:, j], data["went_up"][:, j]) for j in range(len(COUNTERS))])),
                          6),
        "base_rate_log_loss": round(float(np.mean([log_loss(np.full(len(p_up), train_rates["went_up"][j]),
                                                            data["went_up"][:, j]) for j in range(len(COUNTERS))])),
                                    6)}
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("recordings", nargs="+", type=Path, help="twin run home --record files")
    parser.add_argument("--held-out", type=int, default=4, help="recordings held out for the fit (the last ones)")
    parser.add_argument("--hidden", type=int, default=64)
    parser.add_argument("--epochs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--contract", type=Path, default=HERE / "home-contract.json")
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    try:
        recordings = sorted(args.recordings, key=lambda p: (len(p.name), p.name))
        if not 0 < args.held_out < len(recordings):
            raise TwinError(f"--held-out {args.held_out} must leave at least one of {len(recordings)} recordings "
                            f"to train on and hold out at least one")
        feeds = peers(json.loads(args.contract.read_text()))
        episodes = [episode(path, feeds) for path in recordings]
    except (TwinError, OSError, ValueError, KeyError) as error:
        print(f"fit.py: {error}", file=sys.stderr)
        return 1
    train, held = episodes[:-args.held_out], episodes[-args.held_out:]
    data, test = stack(train), stack(held)
    present = data["present"]
    mean = np.array([data["reals"][present[:, j], j].mean() if present[:, j].any() else 0.0
                     for j in range(len(REALS))])
    std = np.array([data["reals"][present[:, j], j].std() if present[:, j].sum() > 1 else 1.0
                    for j in range(len(REALS))])
    std[std < 1e-6] = 1.0
    missing = np.array([np.median(data["reals"][~present[:, j], j]) if (~present[:, j]).any() else 0.0
                        for j in range(len(REALS))])

    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    net = Net(args.hidden)
    tensors = {"x": torch.tensor(standardise(data, mean, std), dtype=torch.float32),
               "reals": torch.tensor(data["reals"], dtype=torch.float32),
               "present": torch.tensor(data["present"], dtype=torch.float32),
               "flags": torch.tensor(data["flags"], dtype=torch.float32),
               "intent": torch.tensor(data["intent"], dtype=torch.long),
               "category": torch.tensor(data["category"], dtype=torch.long),
               "went_up": torch.tensor(data["went_up"], dtype=torch.float32)}
    mean_t, std_t = torch.tensor(mean, dtype=torch.float32), torch.tensor(std, dtype=torch.float32)
    optimiser = torch.optim.Adam(net.parameters(), lr=2e-3)
    n = len(tensors["x"])
    generator = torch.Generator().manual_seed(args.seed)
    for _ in range(args.epochs):
        order = torch.randperm(n, generator=generator)
        for start in range(0, n, 256):
            index = order[start:start + 256]
            batch = {k: v[index] for k, v in tensors.items()}
            optimiser.zero_grad()
            loss = losses(net(batch["x"]), batch, mean_t, std_t)
            loss.backward()
            optimiser.step()

    linear = [m for m in net.layers if isinstance(m, torch.nn.Linear)]
    weights = {}
    for i, layer in enumerate(linear):
        weights[f"w{i}"] = layer.weight.detach().numpy().T.astype(np.float64)
        weights[f"b{i}"] = layer.bias.detach().numpy().astype(np.float64)

    from encoding import forward

    train_out = split_heads(forward(weights, standardise(data, mean, std)))[0]
    residual = (data["reals"] - (train_out * std + mean)) / std
    resid_sd = np.array([residual[present[:, j], j].std() if present[:, j].sum() > 1 else 0.0
                         for j in range(len(REALS))])
    rates = {"flags": data["flags"].mean(axis=0), "went_up": data["went_up"].mean(axis=0)}
    fit = {"recordings": {"train": [p.name for p in recordings[:-args.held_out]],
                          "held_out": [p.name for p in recordings[-args.held_out:]]},
           "steps": {"train": int(n), "held_out": int(len(test["x"]))},
           "network": {"features": N_FEATURES, "hidden": [args.hidden, args.hidden], "heads": N_HEADS,
                       "parameters": int(sum(p.numel() for p in net.parameters())), "epochs": args.epochs,
                       "seed": args.seed, "final_training_loss": round(float(loss.detach()), 4)},
           "held_out": evaluate(lambda x: forward(weights, x), test, mean, std, rates)}
    args.out.mkdir(parents=True, exist_ok=True)
    np.savez(args.out / "weights.npz", **weights, mean=mean, std=std, resid_sd=resid_sd, missing_value=missing,
             initial=np.array([e["initial"] for e in train]))
    (args.out / "fit.json").write_text(json.dumps(fit, indent=1) + "\n")
    print(json.dumps(fit["held_out"], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
