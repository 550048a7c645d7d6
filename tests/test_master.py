"""The master: integer clock, Gauss-Seidel lockstep, misses and failures."""

import pytest

from tests.participants import Counter
from twin.clock import Clock
from twin.errors import TwinError
from twin.master import Master, Observer, connect
from twin.participant import ParticipantError


def two(**kwargs):
    a, b = Counter("a"), Counter("b", **kwargs)
    master = Master([a, b], connect([("b.count", "a.x"), ("a.count", "b.x")]), Clock.from_seconds(0.1))
    return master, a, b


def test_time_is_ticks_times_step_without_drift():
    clock = Clock.from_seconds(0.1)
    assert clock.step_ns == 100_000_000
    accumulated = 0.0
    for _ in range(10_000_000 // 1000):
        accumulated += 0.1
    assert clock.time(10_000) == 1000.0
    assert accumulated != 1000.0  # what a running float sum would have given
    with pytest.raises(ValueError):
        clock.ticks_in(0.25)
    assert clock.ticks_in(2.5) == 25


def test_gauss_seidel_order():
    master, a, b = two()
    master.initialize()
    master.run(3)
    # a steps first and sees b's count of the previous tick; b sees a's count of this tick.
    assert a.seen == [0, 1, 2]
    assert b.seen == [1, 2, 3]
    assert master.tick == 3 and master.time == pytest.approx(0.3)


def test_advance_until_stops_before_a_participant():
    master, a, b = two()
    master.initialize()
    master.advance(until="b")
    assert (len(a.seen), len(b.seen), master.tick) == (1, 0, 0)
    master.advance(until="b")
    assert (len(a.seen), len(b.seen), master.tick) == (2, 1, 1)
    assert master.inputs_for("b") == {"x": 2}


def test_a_missed_step_applies_safe_outputs_and_is_counted():
    master, a, b = two(timeout_ticks={1, 2})
    master.initialize()
    master.run(4)
    assert master.misses == {"a": 0, "b": 2}
    assert a.seen == [0, 1, -1, -1]  # b's safe output, then its real one again
    assert master.outputs["b"]["count"] == 4


def test_a_failure_names_the_participant_and_time():
    master, a, b = two(fail_tick=2)
    master.initialize()
    with pytest.raises(ParticipantError, match=r"participant 'b' failed in step at t=0.2 s: boom"):
        master.run(5)
    master.terminate()
    assert a.terminated and b.terminated


def test_observers_see_every_tick():
    class Ticks(Observer):
        def __init__(self):
            self.ticks = []

        def on_tick(self, master, tick):
            self.ticks.append((tick, master.outputs["a"]["count"]))

    master, _, _ = two()
    ticks = Ticks()
    master.observers.append(ticks)
    master.initialize()
    master.run(3)
    assert ticks.ticks == [(1, 1), (2, 2), (3, 3)]


def test_bad_wiring_is_refused():
    with pytest.raises(TwinError, match="unknown participant 'c'"):
        Master([Counter("a")], connect([("c.count", "a.x")]), Clock.from_seconds(0.1))
    master = Master([Counter("a")], connect([("a.missing", "a.x")]), Clock.from_seconds(0.1))
    master.initialize()
    with pytest.raises(ParticipantError, match="has no output 'missing'"):
        master.run(1)
