"""Across machines: where each process listens and connects, hosts started elsewhere, and the master, the
FMU host, the policy service and an external client each in a network namespace of its own, joined through
a Zenoh router in a fifth over veth pairs (TLS, user/password and access control from `twin keys --router`),
playing a reaching and a home episode to the same trajectory as in one process."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.helpers import REPO, run_summary, run_twin
from twin.transport.session import free_port

CLIENT = REPO / "examples" / "external_policy.py"
SUBNET = "10.231.{}.{}"
HOSTS = ("master", "fmu", "policy", "client")  # 10.231.x.2-5, the router 10.231.x.1

needs_namespaces = pytest.mark.skipif(os.geteuid() != 0 or shutil.which("ip") is None,
                                      reason="network namespaces need root and iproute2")


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, timeout=30)


@pytest.fixture
def machines():
    """Five namespaces named NAME-PID: a router's with a bridge, and four hosts, each on a veth pair to the
    bridge. Yields (namespace of a host, its address); removes them all after."""
    pid, block = os.getpid(), os.getpid() % 200 + 20
    names = {name: f"tw{name[:3]}{pid}" for name in ("router", *HOSTS)}
    addresses = {name: SUBNET.format(block, i) for i, name in enumerate(("router", *HOSTS), start=1)}
    try:
        for name in names.values():
            _ip("netns", "add", name)
            _ip("-n", name, "link", "set", "lo", "up")
        hub = names["router"]
        _ip("-n", hub, "link", "add", "br0", "type", "bridge")
        _ip("-n", hub, "addr", "add", f"{addresses['router']}/24", "dev", "br0")
        _ip("-n", hub, "link", "set", "br0", "up")
        for i, host in enumerate(HOSTS):
            _ip("-n", hub, "link", "add", f"to{i}", "type", "veth", "peer", "name", "eth0", "netns", names[host])
            _ip("-n", hub, "link", "set", f"to{i}", "master", "br0")
            _ip("-n", hub, "link", "set", f"to{i}", "up")
            _ip("-n", names[host], "addr", "add", f"{addresses[host]}/24", "dev", "eth0")
            _ip("-n", names[host], "link", "set", "eth0", "up")
        yield names, addresses
    finally:
        for name in names.values():
            subprocess.run(["ip", "netns", "del", name], capture_output=True, timeout=30)


class _On:
    """Processes started in the namespaces, their output in files; all stopped at the end."""

    def __init__(self, folder: Path, names: dict[str, str]) -> None:
        self.folder, self.names, self.processes = folder, names, []

    def start(self, machine: str, label: str, *command: str) -> subprocess.Popen:
        out = (self.folder / f"{label}.log").open("w")
        process = subprocess.Popen(["ip", "netns", "exec", self.names[machine], *command], cwd=REPO, stdout=out,
                                   stderr=subprocess.STDOUT, text=True)
        self.processes.append((label, process))
        return process

    def twin(self, machine: str, label: str, *args: str) -> subprocess.Popen:
        return self.start(machine, label, sys.executable, "-m", "twin_cli", *args)

    def wait_for(self, label: str, text: str, timeout: float = 60) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if text in self.log(label):
                return
            time.sleep(0.1)
        raise AssertionError(f"{label} never said {text!r}:\n{self.log(label)}")

    def log(self, label: str) -> str:
        return (self.folder / f"{label}.log").read_text()

    def stop(self) -> None:
        for _, process in self.processes:
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
        for _, process in self.processes:
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def _listening(namespace: str) -> list[str]:
    """The TCP addresses something listens on in the namespace."""
    out = subprocess.run(["ip", "netns", "exec", namespace, "ss", "-Hltn"], capture_output=True, text=True,
                         check=True, timeout=30).stdout
    return sorted(line.split()[3] for line in out.splitlines() if line.strip())


def _episode_with_local_client(tmp_path: Path, run: list[str]) -> dict:
    """The episode in one process, the example client beside it on loopback."""
    summary, config, port = tmp_path / "local.json", tmp_path / "local-client.json5", free_port()
    twin = subprocess.Popen([sys.executable, "-m", "twin_cli", "run", *run, "--policy",
                             "external", "--zenoh-port", str(port), "--client-config", str(config), "--summary-json",
                             str(summary)], cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    client = subprocess.Popen([sys.executable, "-I", str(CLIENT), "--zenoh-config", str(config)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        assert twin.wait(timeout=120) == 0, twin.stderr.read()
        assert client.wait(timeout=30) == 0, client.stderr.read()
    finally:
        twin.kill()
        client.kill()
    return json.loads(summary.read_text())


@needs_namespaces
@pytest.mark.slow
def test_master_fmu_host_policy_service_and_client_on_four_machines_run_as_in_one_process(
        tmp_path, machines, user_fmu):
    names, addresses = machines
    router = f"tls/{addresses['router']}:7447"
    keys = tmp_path / "keys"
    run_twin("keys", str(keys), "--router", "--endpoint", router, "--host", addresses["router"], check=True)
    agent = tmp_path / "home-agent"
    run_twin("train", "home", "--no-intent", "--steps", "32", "--envs", "1", "--eval-every", "100000", "--out",
             str(agent), check=True, timeout=300)
    twin_config, client_config = str(keys / "twin.json5"), str(keys / "client.json5")
    reaching, home = ["reaching", "--steps", "400", "--seed", "3"], ["home", "--steps", "300", "--seed", "4"]
    local_reaching = _episode_with_local_client(tmp_path, reaching)
    local_home = run_summary(tmp_path, *home, "--policy", str(agent))

    on = _On(tmp_path, names)
    try:
        on.twin("router", "router", "router", "--zenoh-config", str(keys / "router.json5"))
        on.wait_for("router", "Zenoh router on")
        on.twin("fmu", "fmu", "host", "user", "--zenoh-config", twin_config, "--runs", "2")
        on.twin("policy", "service", "policy", "serve", str(agent), "--name", "home", "--zenoh-config", twin_config)
        on.wait_for("fmu", "waiting for a master")
        on.wait_for("service", "serving")
        listening = {machine: _listening(names[machine]) for machine in ("router", "fmu", "policy")}
        client = on.start("client", "client", sys.executable, "-I", str(CLIENT), "--zenoh-config", client_config)
        master = on.twin("master", "master-reaching", "run", *reaching, "--hosted", "user", "--policy", "external",
                         "--zenoh-config", twin_config, "--summary-json", str(tmp_path / "reaching.json"))
        on.wait_for("master-reaching", "waiting for an external policy")
        listening["master"] = _listening(names["master"])
        assert master.wait(timeout=180) == 0, on.log("master-reaching")
        assert client.wait(timeout=30) == 0, on.log("client")
        master = on.twin("master", "master-home", "run", *home, "--hosted", "user", "--policy", "service:home",
                         "--zenoh-config", twin_config, "--summary-json", str(tmp_path / "home.json"))
        assert master.wait(timeout=180) == 0, on.log("master-home")
        on.wait_for("fmu", "served 2 run(s)")
    finally:
        on.stop()
    # Only the router listens, and only where its configuration says; the others connect to it.
    assert listening == {"router": [f"{addresses['router']}:7447"], "fmu": [], "policy": [], "master": []}
    apart_reaching = json.loads((tmp_path / "reaching.json").read_text())
    apart_home = json.loads((tmp_path / "home.json").read_text())
    assert apart_reaching["trajectory_sha256"] == local_reaching["trajectory_sha256"]
    assert apart_home["trajectory_sha256"] == local_home["trajectory_sha256"]
    assert apart_reaching["policy_timeouts"] == apart_home["policy_timeouts"] == 0
    assert apart_home["policy_service_misses"] == 0
    assert apart_reaching["participant_misses"] == apart_home["participant_misses"] == {"user": 0, "policy": 0,
                                                                                         "world": 0}
    assert f"served {apart_home['policy_decisions']} decisions" in on.log("service")
    assert apart_home["policy_decisions"] == local_home["policy_decisions"] > 0


def _config(tmp_path: Path, **fields) -> str:
    path = tmp_path / "zenoh.json5"
    path.write_text(json.dumps({"mode": "client", "scouting": {"multicast": {"enabled": False}}, **fields}))
    return str(path)


def test_a_process_listens_where_its_configuration_says_and_nowhere_behind_a_router(tmp_path):
    from twin.transport.session import placement

    assert placement(None, "tcp/127.0.0.1:1") == (["tcp/127.0.0.1:1"], [])
    assert placement(_config(tmp_path), "tcp/127.0.0.1:1") == (["tcp/127.0.0.1:1"], [])
    assert placement(_config(tmp_path, listen={"endpoints": ["tcp/127.0.0.1:2"]}), "tcp/127.0.0.1:1") == \
        (["tcp/127.0.0.1:2"], [])
    assert placement(_config(tmp_path, connect={"endpoints": ["tcp/10.0.0.1:7447"]}), "tcp/127.0.0.1:1") == \
        ([], ["tcp/10.0.0.1:7447"])


def test_a_hosted_participant_needs_a_shared_configuration_and_a_host_that_comes(tmp_path, user_fmu):
    no_config = run_twin("run", "reaching", "--steps", "5", "--hosted", "user")
    assert no_config.returncode == 1 and "Traceback" not in no_config.stderr
    assert "hosted elsewhere needs a Zenoh configuration its host shares (--zenoh-config" in no_config.stderr
    config = _config(tmp_path, mode="peer", listen={"endpoints": [f"tcp/127.0.0.1:{free_port()}"]})
    nobody = run_twin("run", "reaching", "--steps", "5", "--hosted", "user", "--zenoh-config", config,
                      "--connect-timeout", "1")
    assert nobody.returncode == 1 and "Traceback" not in nobody.stderr
    assert "participant 'user' is hosted elsewhere but no host served it within 1 s: start twin host user" \
        in nobody.stderr


def test_a_host_refuses_an_fmu_that_is_not_the_masters(tmp_path, user_fmu, oscillator_fmu):
    from twin.errors import TwinError
    from twin.fmu.build import fmu_sha256
    from twin.participant import ParticipantSpec
    from twin.transport.host import local_spec

    spec = ParticipantSpec("fmu", "user", {"path": "/elsewhere/UserBehaviour.fmu", "sha256": fmu_sha256(user_fmu)})
    assert local_spec(spec, user_fmu).config["path"] == str(user_fmu)
    with pytest.raises(TwinError, match="is not the master's FMU \\(its sha256 differs\\)"):
        local_spec(spec, oscillator_fmu)
    with pytest.raises(TwinError, match="is not on this host; give twin host --fmu FILE"):
        local_spec(spec)


def test_a_router_needs_a_router_configuration_and_somewhere_to_listen(tmp_path):
    wrong = run_twin("router", "--zenoh-config", _config(tmp_path))
    assert wrong.returncode == 1 and "is not a router configuration (its mode is client, not router)" in wrong.stderr
    nowhere = run_twin("router")
    assert nowhere.returncode == 1 and "a router needs an endpoint to listen on (--listen" in nowhere.stderr
