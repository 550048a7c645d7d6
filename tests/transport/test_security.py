"""Nobody else can steer a twin: every session a run opens admits only the run's own credentials. A stranger
on the machine, connected to the master's port, gets no message in or out, and the run is the same as
without it."""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import time

from tests.helpers import REPO, run_summary
from twin.transport.session import Credentials, endpoint, open_session, read_client_config


def test_a_stranger_on_the_port_sees_and_changes_nothing(tmp_path, port, user_fmu):
    alone = run_summary(tmp_path, "reaching", "--steps", "300", "--fmu-process", "--policy-process")
    summary = tmp_path / "with-stranger.json"
    twin = subprocess.Popen([sys.executable, "-m", "twin_cli", "run", "reaching", "--steps", "300",
                             "--fmu-process", "--policy-process", "--zenoh-port", str(port), "--summary-json",
                             str(summary)], cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen, asked, stop = [], [], threading.Event()
    strangers = []

    def stranger(credentials):
        # Connects while the run starts: one session listens to everything and answers the policy's queries
        # with nonsense, another forges frames on the CAN bus over Zenoh.
        listener = open_session(connect=[endpoint(port)], credentials=credentials)
        forger = open_session(connect=[endpoint(port)], credentials=credentials)
        strangers.extend([listener, forger])
        listener.declare_subscriber("twin/**", lambda sample: seen.append(str(sample.key_expr)))
        listener.declare_queryable("twin/0/participant/policy/*",
                                   lambda query: (asked.append(1), query.reply(query.key_expr, b"{}")))
        forger.liveliness().declare_token("twin/0/participant/policy/alive")  # a stranger posing as the policy
        while not stop.is_set():
            for key in ("twin/0/can/reaching", "twin/0/clock", "twin/0/world/state", "twin/0/master/alive"):
                forger.put(key, bytes(16))
            list(forger.get("twin/0/participant/user/step", payload=b"{}", timeout=0.01))
            time.sleep(0.01)

    threads = [threading.Thread(target=stranger, args=(c,), daemon=True)
               for c in (None, Credentials("twin", "guessed"))]
    for thread in threads:
        thread.start()
    try:
        out, err = twin.communicate(timeout=120)
    finally:
        stop.set()
        twin.kill()
        for thread in threads:
            thread.join(timeout=5)
        for session in strangers:
            session.close()
    assert twin.returncode == 0, err
    result = json.loads(summary.read_text())
    assert result["trajectory_sha256"] == alone["trajectory_sha256"]
    assert result["can_frames_rejected"] == 0
    assert seen == [] and asked == []


def test_an_external_client_joins_with_a_file_only_its_user_can_read(tmp_path, port, user_fmu):
    config = tmp_path / "client.json5"
    twin = subprocess.Popen([sys.executable, "-m", "twin_cli", "run", "reaching", "--policy", "external",
                             "--zenoh-port", str(port), "--client-config", str(config), "--connect-timeout", "3",
                             "--steps", "10"], cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(300):
            if config.exists():
                break
            time.sleep(0.1)
        assert config.stat().st_mode & 0o777 == 0o600
        endpoints, credentials = read_client_config(config)
        assert endpoints == [endpoint(port)] and len(credentials.password) >= 32
        # With the file's credentials a session is admitted (it sees the master); without, it is not.
        admitted, refused = (open_session(connect=endpoints, credentials=c) for c in (credentials, None))
        try:
            def master_seen(session):
                return list(session.liveliness().get("twin/0/master/alive", timeout=2))

            assert len(master_seen(admitted)) == 1 and master_seen(refused) == []
        finally:
            admitted.close()
            refused.close()
        _, err = twin.communicate(timeout=60)
    finally:
        twin.kill()
    assert f"with the Zenoh configuration in {config}" in err
    assert not config.exists()  # gone with the run: the credentials were the run's alone


def test_host_processes_get_the_credentials_off_the_command_line(tmp_path, user_fmu):
    from twin.deploy import Deployment
    from twin.participant import ParticipantSpec
    from twin.transport.session import free_port

    with Deployment("7", free_port(), remote={"user"}) as deployment:
        deployment.participant(ParticipantSpec("fmu", "user", {"path": str(user_fmu)}))
        deployment.wait_until_ready()
        host = deployment.hosts["user"].process
        command_line = open(f"/proc/{host.pid}/cmdline", "rb").read().decode()
        password = deployment._gate.credentials.password
        assert password not in command_line and "--twin-id" in command_line
