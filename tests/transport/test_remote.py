"""Participants behind Zenoh: same values as in-process, misses on timeouts, failures carried home."""

import threading
import time

import pytest

from tests.participants import Counter
from twin.clock import Clock
from twin.errors import TwinError
from twin.master import Master, connect
from twin.participant import ParticipantError, ParticipantSpec
from twin.transport import protocol
from twin.transport.remote import RemoteParticipant, serve
from twin.transport.session import endpoint, open_session

TWIN = "test"


@pytest.fixture
def sessions(port):
    master = open_session(listen=[endpoint(port)])
    token = master.liveliness().declare_token(protocol.master_alive_key(TWIN))
    host = open_session(connect=[endpoint(port)])
    yield master, host
    token.undeclare()
    host.close()
    master.close()


def host_thread(session, participant):
    thread = threading.Thread(target=serve, args=(session, TWIN, participant.name, lambda spec: participant),
                              daemon=True)
    thread.start()
    return thread


def remote(master_session, name, **kwargs):
    proxy = RemoteParticipant(name, master_session, TWIN, ParticipantSpec("test", name), safe={"count": -1}, **kwargs)
    proxy.wait_until_present(10.0)
    return proxy


def test_remote_outputs_equal_in_process_outputs(sessions):
    master_session, host_session = sessions
    local = Master([Counter("a"), Counter("b")], connect([("b.count", "a.x"), ("a.count", "b.x")]),
                   Clock.from_seconds(0.02))
    local.initialize()
    local.run(50)
    far = Counter("b")
    thread = host_thread(host_session, far)
    split = Master([Counter("a"), remote(master_session, "b")], connect([("b.count", "a.x"), ("a.count", "b.x")]),
                   Clock.from_seconds(0.02))
    split.initialize()
    split.run(50)
    assert split.outputs == local.outputs
    assert split.terminate()["b"] == {"steps": 50}
    thread.join(5.0)
    assert not thread.is_alive() and far.terminated


def test_a_slow_step_is_a_counted_miss_and_the_run_goes_on(sessions):
    master_session, host_session = sessions
    thread = host_thread(host_session, Counter("slow", slow_ticks={3}, sleep_s=1.0))
    slow = remote(master_session, "slow", step_timeout=0.3)
    master = Master([Counter("a"), slow], connect([("slow.count", "a.x")]), Clock.from_seconds(0.02))
    master.initialize()
    master.run(10)
    assert 1 <= master.misses["slow"] <= 4
    assert -1 in master.participant("a").seen  # the safe output reached the others
    assert master.outputs["slow"]["count"] == 10  # and it caught up
    master.terminate()
    thread.join(5.0)


def test_a_remote_failure_ends_the_run_with_its_message(sessions):
    master_session, host_session = sessions
    thread = host_thread(host_session, Counter("bad", fail_tick=2))
    master = Master([remote(master_session, "bad")], [], Clock.from_seconds(0.02))
    master.initialize()
    with pytest.raises(ParticipantError, match="participant 'bad' failed in step: RuntimeError: boom"):
        master.run(5)
    master.terminate()
    thread.join(5.0)


def test_a_participant_that_leaves_is_missed_at_once(sessions):
    master_session, host_session = sessions
    thread = host_thread(host_session, Counter("gone"))
    gone = remote(master_session, "gone", step_timeout=5.0)
    master = Master([gone], [], Clock.from_seconds(0.02))
    master.initialize()
    master.run(2)
    host_session.close()  # the host vanishes without terminating
    deadline = time.time() + 5
    while gone.present and time.time() < deadline:
        time.sleep(0.05)
    started = time.perf_counter()
    master.run(3)
    assert time.perf_counter() - started < 1.0  # no 5 s timeouts: its absence is known
    assert master.misses["gone"] == 3
    thread.join(5.0)


def test_nobody_there_is_a_clear_error(sessions):
    master_session, _ = sessions
    proxy = RemoteParticipant("nobody", master_session, TWIN, ParticipantSpec("test", "nobody"))
    with pytest.raises(TwinError, match="did not appear on twin/test/participant/nobody/\\* within 0.3 s"):
        proxy.wait_until_present(0.3)


def test_a_process_that_dies_answering_init_is_named_dead_though_its_token_is_still_seen(sessions):
    """Its socket closes (ending the query unanswered) a moment before its parent can reap it and before
    its liveliness token's end arrives: here its token stays and no queryable answers, and its death shows
    0.3 s after the query ended. Its death is the error, not a timeout of init."""
    master_session, host_session = sessions
    token = host_session.liveliness().declare_token(protocol.participant_key(TWIN, "dying", "alive"))
    ended: list[float] = []

    def death():
        ended[:] = ended or [time.monotonic()]
        return "SIGBUS while loading the binary" if time.monotonic() - ended[0] > 0.3 else None

    try:
        proxy = remote(master_session, "dying", init_timeout=30.0, death=death)
        started = time.monotonic()
        with pytest.raises(ParticipantError, match="^participant 'dying' died in init: SIGBUS while loading the "
                                                   "binary$"):
            proxy.initialize(Clock(100_000_000))
        assert time.monotonic() - started < 10.0  # not init's 30 s
    finally:
        token.undeclare()


def test_an_init_query_that_ends_unanswered_early_says_so_not_that_init_timed_out(sessions):
    """A token seen but no queryable (a host on another machine that left): the query ends at once."""
    master_session, host_session = sessions
    token = host_session.liveliness().declare_token(protocol.participant_key(TWIN, "gone", "alive"))
    try:
        proxy = remote(master_session, "gone", init_timeout=30.0, death=lambda: None)
        started = time.monotonic()
        with pytest.raises(TwinError, match=r"^participant 'gone' ended init unanswered after 0\.\d s: nothing on "
                                            r"twin/test/participant/gone/init answered it \(a host that left, or "
                                            r"one serving another run\)$"):
            proxy.initialize(Clock(100_000_000))
        assert time.monotonic() - started < 10.0  # not init's 30 s
    finally:
        token.undeclare()


def test_protocol_rejects_other_versions_and_non_json():
    with pytest.raises(protocol.ProtocolError, match="unsupported protocol version 2"):
        protocol.decode(b'{"v": 2, "type": "step"}', "step")
    with pytest.raises(protocol.ProtocolError, match="not JSON"):
        protocol.decode(b"\xff", "step")
    with pytest.raises(protocol.ProtocolError, match="expected a step message"):
        protocol.decode(b'{"v": 1, "type": "init"}', "step")
    with pytest.raises(protocol.ProtocolError, match="cannot encode"):
        protocol.encode("outputs", outputs={"x": float("nan")})


def test_the_host_refuses_bad_messages(sessions):
    master_session, host_session = sessions
    thread = host_thread(host_session, Counter("strict"))
    remote(master_session, "strict")
    replies = list(master_session.get(protocol.participant_key(TWIN, "strict", "step"), payload=b'{"v": 9}',
                                      timeout=5.0))
    assert replies and replies[0].err is not None
    assert "unsupported protocol version 9" in replies[0].err.payload.to_bytes().decode()
    list(master_session.get(protocol.participant_key(TWIN, "strict", "terminate"), payload=protocol.encode("terminate"),
                            timeout=5.0))
    thread.join(5.0)
