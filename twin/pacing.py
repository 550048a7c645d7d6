"""Pacing: as fast as possible (no pacer) or wall-clock paced with a rolling real-time factor."""

from __future__ import annotations

import collections
import time


class Realtime:
    """Holds each tick until the wall clock catches up with simulated time.

    speed: simulated seconds per wall-clock second (1.0 is real time).
    window_s: wall-clock span over which the rolling real-time factor is measured.
    """

    def __init__(self, speed: float = 1.0, window_s: float = 1.0) -> None:
        if speed <= 0:
            raise ValueError("speed must be positive")
        self.speed, self.window_s = speed, window_s
        self._start = 0.0
        self._samples: collections.deque[tuple[float, float]] = collections.deque()
        self.late_ticks = 0

    def start(self) -> None:
        self._start = time.perf_counter()
        self._samples.clear()
        self._samples.append((self._start, 0.0))

    def wait(self, sim_time: float) -> None:
        due = self._start + sim_time / self.speed
        now = time.perf_counter()
        if now < due:
            time.sleep(due - now)
            now = time.perf_counter()
        elif now - due > 0.05:
            self.late_ticks += 1
        self._samples.append((now, sim_time))
        while len(self._samples) > 2 and now - self._samples[0][0] > self.window_s:
            self._samples.popleft()

    @property
    def rolling_rtf(self) -> float | None:
        """Simulated over wall-clock seconds across the last window, or None before two samples."""
        if len(self._samples) < 2:
            return None
        (w0, s0), (w1, s1) = self._samples[0], self._samples[-1]
        return (s1 - s0) / (w1 - w0) if w1 > w0 else None
