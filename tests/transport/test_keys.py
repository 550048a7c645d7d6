"""Deployments with the user's own Zenoh configuration, as `twin keys` makes one: TLS with mutual
authentication, user and password, access control. A run over it gives the same trajectory as in one
process; a peer without a certificate gets nothing in or out; a peer with a certificate of the deployment's
CA and a password, but no access rights, cannot put on twin/** keys."""

from __future__ import annotations

import json
import threading
import time

import pytest

from tests.helpers import run_summary, run_twin
from twin.transport.keys import issue
from twin.transport.session import free_port, open_session


@pytest.fixture
def keys(tmp_path):
    endpoint = f"tls/localhost:{free_port()}"
    result = run_twin("keys", str(tmp_path / "keys"), "--endpoint", endpoint, check=True)
    assert "twin.json5" in result.stdout
    return tmp_path / "keys", endpoint


def test_keys_are_private_and_certificates_public(keys):
    folder, _ = keys
    modes = {path.name: path.stat().st_mode & 0o777 for path in folder.iterdir()}
    assert folder.stat().st_mode & 0o777 == 0o700
    assert {name for name, mode in modes.items() if mode == 0o644} == {"ca.pem", "twin.pem", "client.pem"}
    assert all(mode == 0o600 for name, mode in modes.items() if not name.endswith(".pem") or "key" in name)
    again = run_twin("keys", str(folder))
    assert again.returncode == 1 and "is not empty" in again.stderr


def test_a_run_over_tls_is_the_same_run_and_strangers_get_nothing(tmp_path, keys, user_fmu):
    folder, endpoint = keys
    # Long enough (about 3 s across processes) for the strangers to have tried their sessions while it runs.
    alone = run_summary(tmp_path, "reaching", "--steps", "1500")
    seen, stop, connected = [], threading.Event(), []

    # A guest: a certificate of the deployment's CA and a password in its dictionary, but no access rights.
    issue(folder, "guest", "guest", ["localhost"])
    (folder / "credentials.txt").write_text((folder / "credentials.txt").read_text() + "guest:pw\n")
    config = json.loads((folder / "client.json5").read_text())
    tls = config["transport"]["link"]["tls"]
    for role in ("listen", "connect"):
        tls[f"{role}_certificate"] = str(folder / "guest.pem")
        tls[f"{role}_private_key"] = str(folder / "guest-key.pem")
    config["transport"]["auth"]["usrpwd"] = {"user": "guest", "password": "pw"}
    guest = folder / "guest.json5"
    guest.write_text(json.dumps(config))

    def strangers():
        port = endpoint.rsplit(":", 1)[1]
        kinds = [{"connect": [f"tcp/127.0.0.1:{port}"]},  # no TLS at all
                 {"connect": [endpoint], "config_file": guest}]
        sessions, deadline = [], time.monotonic() + 60
        while not stop.is_set() and time.monotonic() < deadline and len(sessions) < 2 * len(kinds):
            try:  # for each kind a session that listens and one that forges frames (none hears itself)
                kind = kinds[len(sessions) // 2]
                sessions.append(open_session(**kind))
            except Exception:
                time.sleep(0.2)
        for listener in sessions[0::2]:
            listener.declare_subscriber("twin/**", lambda sample: seen.append(str(sample.key_expr)))
        while not stop.is_set():
            # Which of them got through the handshake: the guest should (its certificate and password are
            # good), the plain-TCP stranger not; what the guest then may do is the access control's to say.
            now = [len(list(session.info.peers_zid())) > 0 for session in sessions]
            connected[:] = [a or b for a, b in zip(connected, now)] if connected else now
            for forger in sessions[1::2]:
                forger.put("twin/0/can/reaching", bytes(16))
            time.sleep(0.01)
        for session in sessions:
            session.close()

    thread = threading.Thread(target=strangers, daemon=True)
    thread.start()
    try:
        over_tls = run_summary(tmp_path, "reaching", "--steps", "1500", "--fmu-process", "--policy-process",
                               "--zenoh-config", str(folder / "twin.json5"))
    finally:
        stop.set()
        thread.join(timeout=10)
    assert over_tls["trajectory_sha256"] == alone["trajectory_sha256"]
    assert over_tls["can_frames_rejected"] == 0 and over_tls["status"] == "completed"
    assert seen == []
    assert connected == [False, False, True, True], connected  # tcp: refused; guest: admitted, yet denied


def test_the_client_configuration_admits_a_client_with_access_rights(keys):
    folder, endpoint = keys
    master = open_session(listen=[endpoint], config_file=folder / "twin.json5")
    received = []
    master.declare_subscriber("twin/**", lambda sample: received.append(bytes(sample.payload.to_bytes())))
    master.declare_subscriber("elsewhere/**", lambda sample: received.append(b"elsewhere"))
    client = open_session(connect=[endpoint], config_file=folder / "client.json5")
    try:
        time.sleep(1.0)
        client.put("twin/0/hello", b"client")
        client.put("elsewhere/x", b"denied")  # outside twin/**: no rule allows it
        time.sleep(0.5)
    finally:
        client.close()
        master.close()
    assert received == [b"client"]


def _run_beside(tmp_path, folder, peer, *flags, steps: int = 200) -> dict:
    """The summary of a reaching run over the deployment's configuration while `peer(stop)`, a client
    session's work, runs in a thread until `stop` is set."""
    stop = threading.Event()
    thread = threading.Thread(target=peer, args=(stop,), daemon=True)
    thread.start()
    try:
        time.sleep(0.5)
        return run_summary(tmp_path, "reaching", "--steps", str(steps), *flags, "--zenoh-config",
                           str(folder / "twin.json5"))
    finally:
        stop.set()
        thread.join(timeout=10)


def test_replies_of_another_run_are_counted_and_never_acted_on(tmp_path, keys, user_fmu):
    """A peer with access rights (the deployment's client) answers the user participant's queries in its
    place, as a participant of another run would: the master takes only its own run's replies."""
    folder, endpoint = keys
    # Long enough for the impostor's session to be up while it runs: 200 steps ended before it was, here
    alone = run_summary(tmp_path, "reaching", "--steps", "1500")
    answered = []

    def impostor(stop):
        session = open_session(connect=[endpoint], config_file=folder / "client.json5")

        def answer(query):
            answered.append(1)
            tick = json.loads(query.payload.to_bytes()).get("tick", -1)
            query.reply(query.key_expr, json.dumps({"v": 1, "type": "outputs", "run": "another run",
                                                    "tick": tick + 1, "outputs": {}}).encode())

        queryable = session.declare_queryable("twin/0/participant/user/*", answer)
        stop.wait(120)
        queryable.undeclare()
        session.close()

    shared = _run_beside(tmp_path, folder, impostor, "--fmu-process", steps=1500)
    assert shared["trajectory_sha256"] == alone["trajectory_sha256"]
    assert answered and shared["foreign_messages"]["user"] >= 1
    assert shared["counters"]["user"]["foreign_messages"] == shared["foreign_messages"]["user"]


def test_a_client_with_access_rights_watches_the_can_frames_but_cannot_inject_any(tmp_path, keys, user_fmu):
    """The policy's CAN frames ride in its step messages; the master also puts every frame on
    twin/<id>/can/<bus> for whoever may subscribe. What is put there by others never reaches the bus."""
    folder, endpoint = keys
    alone = run_summary(tmp_path, "reaching", "--steps", "200")
    frames = []

    def watcher(stop):
        session = open_session(connect=[endpoint], config_file=folder / "client.json5")
        subscriber = session.declare_subscriber("twin/0/can/reaching", lambda s: frames.append(s.payload.to_bytes()))
        while not stop.wait(0.01):
            session.put("twin/0/can/reaching", bytes(16))  # a forged frame, for a bus that does not listen
        subscriber.undeclare()
        session.close()

    watched = _run_beside(tmp_path, folder, watcher, "--policy-process")
    assert watched["trajectory_sha256"] == alone["trajectory_sha256"] and watched["can_frames_rejected"] == 0
    assert len(frames) > 100 and {len(frame) for frame in frames} == {16}
