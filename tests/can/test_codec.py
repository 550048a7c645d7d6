"""The compiled codecs give frame for frame what cantools gives, for every message of every DBC twin ships."""

import random

import pytest

import robots
from twin.can import database
from twin.can.codec import codec

MESSAGES = [(dbc, message.name) for dbc in ("arm.dbc", "mobile_base.dbc")
            for message in database.load(robots.path(dbc)).messages]


def _message(dbc, name):
    return database.load(robots.path(dbc)).get_message_by_name(name)


def _random_value(signal, rng):
    """A physical value whose raw value fits the signal: on the grid, between grid points, or at its ends."""
    raw_min, raw_max = (-(1 << (signal.length - 1)), (1 << (signal.length - 1)) - 1) if signal.is_signed \
        else (0, (1 << signal.length) - 1)
    raw = rng.choice([raw_min, raw_max, 0, rng.randint(raw_min, raw_max)])
    value = signal.conversion.raw_to_scaled(raw, False)
    if rng.random() < 0.5 and raw_min < raw < raw_max:
        value += signal.scale * rng.uniform(-0.49, 0.49)  # cantools rounds this back to `raw`
    return value


@pytest.mark.parametrize("dbc, name", MESSAGES)
def test_encoding_matches_cantools(dbc, name):
    message, rng = _message(dbc, name), random.Random(name)
    fast = codec(message)
    assert fast is not None  # every shipped message is on the fast path
    for _ in range(2000):
        signals = {s.name: _random_value(s, rng) for s in message.signals}
        assert fast.encode(signals) == message.encode(signals, scaling=True, strict=False), signals


@pytest.mark.parametrize("dbc, name", MESSAGES)
def test_decoding_matches_cantools(dbc, name):
    message, rng = _message(dbc, name), random.Random(name)
    fast = codec(message)
    for _ in range(2000):
        data = bytes(rng.choice([0, 0xFF, rng.randrange(256)]) for _ in range(message.length))
        expected = message.decode(data, decode_choices=False, scaling=True)
        decoded = fast.decode(data)
        assert decoded == expected and [type(v) for v in decoded.values()] == [type(v) for v in expected.values()]


def test_values_it_cannot_pack_are_left_to_cantools():
    message = _message("arm.dbc", "TorqueCommand_Shoulder1")
    signals = {"Torque": 1e9, "Counter": 0, "Enable": 1}  # far beyond the signal's 16 bits
    with pytest.raises(Exception) as fast_error:
        codec(message).encode(signals)
    with pytest.raises(Exception) as cantools_error:
        message.encode(signals, scaling=True, strict=False)
    assert type(fast_error.value) is type(cantools_error.value)
    with pytest.raises(KeyError):
        codec(message).encode({"Torque": 1.0})
