"""Wall-clock pacing, on a fake clock: the pacer waits for simulated time and measures the rolling factor."""

import pytest

from twin import pacing


class FakeTime:
    def __init__(self):
        self.now = 100.0
        self.slept = []

    def perf_counter(self):
        return self.now

    def sleep(self, seconds):
        self.slept.append(seconds)
        self.now += seconds


@pytest.fixture
def clock(monkeypatch):
    fake = FakeTime()
    monkeypatch.setattr(pacing, "time", fake)
    return fake


def test_waits_until_the_wall_clock_catches_up(clock):
    pacer = pacing.Realtime(speed=1.0)
    pacer.start()
    clock.now += 0.005  # the tick's work took 5 ms
    pacer.wait(0.02)
    assert clock.slept == [pytest.approx(0.015)]
    assert pacer.rolling_rtf == pytest.approx(1.0)


def test_speed_scales_simulated_time(clock):
    pacer = pacing.Realtime(speed=4.0)
    pacer.start()
    for tick in range(1, 11):
        pacer.wait(tick * 0.02)
    assert sum(clock.slept) == pytest.approx(0.05)
    assert pacer.rolling_rtf == pytest.approx(4.0)


def test_a_slow_tick_is_late_not_waited_for(clock):
    pacer = pacing.Realtime(speed=1.0, window_s=1.0)
    pacer.start()
    clock.now += 0.5  # half a second of work for a 20 ms tick
    pacer.wait(0.02)
    assert clock.slept == [] and pacer.late_ticks == 1
    assert pacer.rolling_rtf == pytest.approx(0.04)


def test_rolling_factor_forgets_old_ticks(clock):
    pacer = pacing.Realtime(speed=1.0, window_s=1.0)
    pacer.start()
    clock.now += 3.0  # a stall long ago, which the next ticks catch up on
    for tick in range(1, 400):
        clock.now += 0.001  # each tick's work
        pacer.wait(tick * 0.02)
    assert pacer.rolling_rtf == pytest.approx(1.0, rel=0.05)
