"""Observers shared by every scenario: trajectory hash, CSV recorder, progress bar."""

from __future__ import annotations

import csv
import hashlib
import json
import logging
import sys
import time
from pathlib import Path
from typing import Callable, Sequence

from tqdm import tqdm

from twin.master import Master, Observer

log = logging.getLogger(__name__)

_CANONICAL = json.JSONEncoder(sort_keys=True, separators=(",", ":"))  # json.dumps' own, with these settings


def outputs_text(outputs: dict[str, dict]) -> dict[str, str]:
    """Each participant's outputs as the canonical JSON the trajectory hash covers."""
    encode = _CANONICAL.encode
    return {name: encode(values) for name, values in outputs.items()}


class TrajectoryHash(Observer):
    """SHA-256 over every participant output at every tick.

    Values are hashed as canonical JSON (sorted keys, shortest round-trip
    floats), the same text whichever process produced them, so equal hashes
    mean bit-identical trajectories.

    names: the name a participant's outputs are hashed under, where it is not its own. The scenarios hash
    their world participant as "robot", its name when their hashes were first published, so that a hash
    still names the same trajectory after the rename.
    """

    def __init__(self, names: dict[str, str] | None = None) -> None:
        self._digest = hashlib.sha256()
        self.names = dict(names or {})
        self.tick = -1  # the tick last hashed, and each participant's outputs as hashed then (texts)
        self.texts: dict[str, str] = {}

    def on_start(self, master: Master) -> None:
        self._add(0, master)

    def on_tick(self, master: Master, tick: int) -> None:
        self._add(tick, master)

    def _add(self, tick: int, master: Master) -> None:
        # json.dumps([tick, outputs], sort_keys=True, separators=(",", ":")), byte for byte, made of each
        # participant's outputs as canonical JSON on its own: a recorder of the same tick writes those texts
        # (twin.recording) instead of encoding the outputs a second time.
        self.texts = texts = outputs_text(master.outputs)
        names = self.names
        body = ",".join(f'"{name}":{text}' for name, text in
                        sorted((names.get(name, name), text) for name, text in texts.items()))
        self._digest.update(f"[{tick},{{{body}}}]".encode())
        self.tick = tick

    @property
    def hexdigest(self) -> str:
        return self._digest.hexdigest()


class CsvRecorder(Observer):
    """Writes time and the named outputs of one participant as CSV, one row per tick."""

    def __init__(self, path: Path, participant: str, columns: Sequence[str]) -> None:
        self.path, self.participant, self.columns = Path(path), participant, list(columns)
        self._file = None
        self._writer = None

    def on_start(self, master: Master) -> None:
        self._file = self.path.open("w", newline="")
        self._writer = csv.writer(self._file)
        self._writer.writerow(["time", *self.columns])
        self._row(master)

    def on_tick(self, master: Master, tick: int) -> None:
        self._row(master)

    def on_stop(self, master: Master) -> None:
        if self._file:
            self._file.close()

    def _row(self, master: Master) -> None:
        values = master.outputs[self.participant]
        self._writer.writerow([repr(master.time), *(_csv_value(values[c]) for c in self.columns)])


def _csv_value(value):
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, bytes):
        return value.hex()  # a Binary, as FMI 3.0 writes one
    return value


class Progress(Observer):
    """A progress bar over the ticks of a run, with the rolling real-time factor when a pacer reports one.

    Without a terminal there is no bar; a paced run then logs the rolling
    real-time factor every `log_every_s` wall-clock seconds instead, and with
    `twin -v` (logging at INFO) every run logs its first step and then where it
    is, every `log_every_s` seconds (a CI log, a supervisor watching a run).
    """

    def __init__(self, total: int, description: str, rtf: Callable[[], float | None] | None = None,
                 enabled: bool | None = None, log_every_s: float = 5.0) -> None:
        self.total, self.description, self.rtf = total, description, rtf
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.log_every_s = log_every_s
        self._bar = None
        self._next_log = self._next_step_log = 0.0

    def on_start(self, master: Master) -> None:
        self._bar = tqdm(total=self.total, desc=self.description, unit="step", disable=not self.enabled,
                         mininterval=0.5, dynamic_ncols=True, leave=False)
        self._next_log = self._next_step_log = time.perf_counter() + self.log_every_s

    def on_tick(self, master: Master, tick: int) -> None:
        self._bar.update(1)
        if not self.enabled and (tick == 1 or time.perf_counter() >= self._next_step_log) \
                and log.isEnabledFor(logging.INFO):
            self._next_step_log = time.perf_counter() + self.log_every_s
            log.info("%s: step %d of %d (t=%.1f s)", self.description, tick, self.total, master.time)
        if self.rtf and tick % 25 == 0:
            value = self.rtf()
            if value is None:
                return
            if self.enabled:
                self._bar.set_postfix_str(f"RTF {value:.2f}", refresh=False)
            elif time.perf_counter() >= self._next_log:
                self._next_log += self.log_every_s
                print(f"twin: t={master.time:.1f} s, rolling real-time factor {value:.2f}", file=sys.stderr, flush=True)

    def on_stop(self, master: Master) -> None:
        if self._bar:
            self._bar.close()
