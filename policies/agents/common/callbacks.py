"""The Stable-Baselines3 callbacks every trainer here shares (twin train's PPO and SAC, twin dqn): a
progress bar, the progress file an experiment's display reads, and the stop file its driver writes."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm


class ProgressBar(BaseCallback):
    """A progress bar over the run's steps with the mean return of the last episodes and steps per second."""

    def __init__(self, total: int, done: int = 0) -> None:
        super().__init__()
        self.total, self.done = total, done

    def _on_training_start(self) -> None:
        self.bar = tqdm(total=self.total, initial=self.done, unit="step", desc="training", dynamic_ncols=True)
        self._started, self._start_steps = time.perf_counter(), self.num_timesteps

    def _on_step(self) -> bool:
        self.bar.update(self.training_env.num_envs)
        if self.n_calls % 20 == 0:
            episodes = self.model.ep_info_buffer
            rate = (self.num_timesteps - self._start_steps) / max(time.perf_counter() - self._started, 1e-9)
            postfix = {"steps/s": f"{rate:.0f}"}
            if episodes:
                postfix["mean return"] = f"{np.mean([e['r'] for e in episodes]):.2f}"
            self.bar.set_postfix(postfix, refresh=False)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


def write_phase(path: Path, total: int, phase: str) -> None:
    """progress.json before learning starts, saying what the run does meanwhile (fitting its belief,
    recording demonstrations, cloning them: minutes, for the full home method)."""
    path.write_text(json.dumps({"steps": 0, "target": total, "phase": phase}))


class ProgressFile(BaseCallback):
    """Rewrites progress.json (steps, target, mean return of the last episodes) every few seconds, for an
    experiment's progress display to read from wherever the run is."""

    def __init__(self, path: Path, total: int, every_s: float = 2.0) -> None:
        super().__init__()
        self.path, self.total, self.every_s, self._last = path, total, every_s, 0.0

    def _write(self) -> None:
        episodes = self.model.ep_info_buffer
        mean = float(np.mean([e["r"] for e in episodes])) if episodes else None
        self.path.write_text(json.dumps({"steps": int(self.num_timesteps), "target": self.total,
                                         "mean_return": mean}))
        self._last = time.monotonic()

    def _on_step(self) -> bool:
        if time.monotonic() - self._last > self.every_s:
            self._write()
        return True

    def _on_training_end(self) -> None:
        self._write()


class StopFile(BaseCallback):
    """Ends learning at the next step once `path` exists; the run then saves itself as at its end. An
    experiment's driver stops its runs this way, wherever they run (a signal cannot cross nodes and Ray's
    cancel can be lost in a race); the file is removed as the stop is taken."""

    def __init__(self, path: Path, every_s: float = 0.5) -> None:
        super().__init__()
        self.path, self.every_s, self._next = path, every_s, 0.0

    def _on_step(self) -> bool:
        now = time.monotonic()
        if now < self._next:
            return True
        self._next = now + self.every_s
        if not self.path.exists():
            return True
        self.path.unlink(missing_ok=True)
        return False
