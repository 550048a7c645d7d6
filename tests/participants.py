"""Small participants for testing the master and the transports."""

from __future__ import annotations

import time

from twin.clock import Clock
from twin.participant import Participant, StepTimeout


class Counter(Participant):
    """Outputs count = ticks stepped and echo = its input `x` (what it last saw)."""

    def __init__(self, name: str, slow_ticks=(), fail_tick=None, sleep_s: float = 0.0, timeout_ticks=()) -> None:
        self.name, self.slow_ticks, self.fail_tick, self.sleep_s = name, set(slow_ticks), fail_tick, sleep_s
        self.timeout_ticks = set(timeout_ticks)
        self.seen: list = []
        self.terminated = False

    def initialize(self, clock: Clock):
        self.clock = clock
        return {"count": 0, "echo": None, "time": 0.0}

    def step(self, tick, inputs):
        if tick in self.timeout_ticks:
            raise StepTimeout(self.name)
        if tick in self.slow_ticks:
            time.sleep(self.sleep_s)
        if tick == self.fail_tick:
            raise RuntimeError("boom")
        self.seen.append(inputs.get("x"))
        return {"count": tick + 1, "echo": inputs.get("x"), "time": self.clock.time(tick + 1)}

    def safe_outputs(self, last):
        return {**last, "count": -1}

    def terminate(self):
        self.terminated = True
        return {"steps": len(self.seen)}
