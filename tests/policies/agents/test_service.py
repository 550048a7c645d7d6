"""A trained agent reproduces its actions exactly when saved, loaded, run in another process or served
over Zenoh, serves several twins at once, and a twin outlives its policy service."""

import json
import signal
import subprocess
import sys
import time

import gymnasium
import numpy as np
import pytest

from tests.helpers import REPO, run_summary, run_twin
from twin.transport.session import endpoint, free_port

RUN = ["hallway", "--seed", "5", "--pedestrians", "2", "--steps", "300"]


def serve(folder, listen, name="agent", *extra):
    """`twin policy serve` in the background; returns once the service is up."""
    process = subprocess.Popen([sys.executable, "-m", "twin_cli", "policy", "serve", str(folder), "--name", name,
                                "--listen", listen, *extra], cwd=REPO, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    line = process.stdout.readline()
    assert "serving" in line, process.stderr.read()
    return process


def stop(process) -> str:
    process.send_signal(signal.SIGTERM)
    out, _ = process.communicate(timeout=30)
    return out


def test_saved_and_loaded_model_acts_the_same(tmp_path):
    from policies.agents.common.features import IntentFeatures
    from policies.agents.common.inference import act
    from policies.agents.ppo.ppo import IntentPPO
    from tests.policies.agents.test_mechanisms import _Env

    model = IntentPPO(env=_Env(gymnasium.spaces.Discrete(5)), n_steps=64, batch_size=32, seed=0, device="cpu",
                      policy_kwargs={"features_extractor_class": IntentFeatures})
    model.learn(128)
    model.save(tmp_path / "model.zip")
    loaded = IntentPPO.load(tmp_path / "model.zip", device="cpu")
    rng = np.random.default_rng(0)
    observations = [{"state": rng.normal(size=6).astype(np.float32), "action_mask": np.ones(5, np.float32)}
                    for _ in range(40)]
    before, after = act(model, observations), act(loaded, observations)
    assert [int(a) for a in before] == [int(a) for a in after]
    probe = {k: v[None] for k, v in observations[0].items()}
    np.testing.assert_array_equal(model.policy.obs_to_tensor(probe)[0]["state"].numpy(),
                                  loaded.policy.obs_to_tensor(probe)[0]["state"].numpy())
    for a, b in zip(model.policy.state_dict().values(), loaded.policy.state_dict().values()):
        assert a.equal(b)


@pytest.mark.slow
def test_agent_in_process_in_its_own_process_and_served_runs_the_same_trajectory(tmp_path, hallway_agent):
    in_process = run_summary(tmp_path, *RUN, "--policy", str(hallway_agent))
    own_process = run_summary(tmp_path, *RUN, "--policy", str(hallway_agent), "--policy-process",
                              "--zenoh-port", str(free_port()))
    listen = endpoint(free_port())
    service = serve(hallway_agent, listen)
    try:
        served = run_summary(tmp_path, *RUN, "--policy", "service:agent", "--service-endpoint", listen)
        served_apart = run_summary(tmp_path, *RUN, "--policy", "service:agent", "--service-endpoint", listen,
                                   "--policy-process", "--zenoh-port", str(free_port()))
    finally:
        stats = stop(service)
    hashes = {s["trajectory_sha256"] for s in (in_process, own_process, served, served_apart)}
    assert len(hashes) == 1
    assert served["policy_service_misses"] == 0 and served_apart["policy_service_misses"] == 0
    assert in_process["policy_decisions"] == served["policy_decisions"] == 300
    assert "served 600 decisions" in stats and "to 2 twins" in stats
    # the agent is not the scripted baseline: a different trajectory on the same seed
    assert run_summary(tmp_path, *RUN)["trajectory_sha256"] not in hashes


@pytest.mark.slow
def test_one_service_serves_several_twins_at_once_in_batches(tmp_path, hallway_agent):
    listen = endpoint(free_port())
    service = serve(hallway_agent, listen, "shared", "--window-ms", "20")
    try:
        seeds = ["5", "6", "7"]
        runs = [subprocess.Popen([sys.executable, "-m", "twin_cli", "run", "hallway", "--seed", seed, "--pedestrians",
                                  "2", "--steps", "200", "--policy", "service:shared", "--service-endpoint", listen,
                                  "--summary-json", str(tmp_path / f"{seed}.json")], cwd=REPO,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for seed in seeds]
        for run in runs:
            assert run.wait(timeout=300) == 0, run.stderr.read()
    finally:
        stats = stop(service)
    served = int(stats.split("served ")[1].split()[0])
    batches = int(stats.split(" in ")[1].split()[0])
    assert served == 600 and "to 3 twins" in stats
    assert batches < served  # twins waiting on the same tick shared a forward pass
    for seed in seeds:  # each twin kept its own belief: the same trajectory as running alone
        together = json.loads((tmp_path / f"{seed}.json").read_text())
        alone = run_summary(tmp_path, "hallway", "--seed", seed, "--pedestrians", "2", "--steps", "200",
                            "--policy", str(hallway_agent))
        assert together["trajectory_sha256"] == alone["trajectory_sha256"]


@pytest.mark.slow
def test_a_twin_outlives_its_policy_service_and_picks_up_a_restarted_one(tmp_path, hallway_agent):
    listen = endpoint(free_port())
    service = serve(hallway_agent, listen, "flaky")
    summary = tmp_path / "summary.json"
    twin = subprocess.Popen([sys.executable, "-m", "twin_cli", "run", "hallway", "--seed", "5", "--realtime", "--speed",
                             "4", "--policy", "service:flaky", "--service-endpoint", listen, "--step-timeout", "1",
                             "--summary-json", str(summary)], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        first = twin.stderr.readline()  # the first progress line: the episode is under way
        assert "rolling real-time factor" in first, first
        service.kill()  # dies mid-episode, without a goodbye
        service.wait()
        time.sleep(2)
        service = serve(hallway_agent, listen, "flaky")
        out, err = twin.communicate(timeout=120)
    finally:
        stop(service)
        if twin.poll() is None:
            twin.kill()
    assert twin.returncode == 0, err
    assert "is not answering" in err and "answers again" in err and "Traceback" not in err
    result = json.loads(summary.read_text())
    assert result["steps"] == 900 and result["policy_decisions"] == 900
    assert 0 < result["policy_service_misses"] < 900
    assert "policy service misses" in out


def test_malformed_queries_are_rejected_counted_and_the_service_goes_on(tmp_path, hallway_agent):
    from policies.service import service_config
    from twin.transport import protocol
    from twin.transport.session import open_session, read_client_config

    listen = endpoint(free_port())
    service = serve(hallway_agent, listen, "strict")
    config = service_config("strict")
    assert config.stat().st_mode & 0o777 == 0o600  # the service's credentials: its user's alone
    stranger = open_session(connect=[listen])  # no credentials: refused at the handshake
    session = open_session(connect=[listen], credentials=read_client_config(config)[1])
    try:
        ask = protocol.encode("act", client="s", seed=0, tick=1, first=0, observations=[[0.0] * 508])
        assert list(stranger.get("twin/policy/strict/act", payload=ask, timeout=2)) == []
        bad = [b"not json", protocol.encode("act", client="c", seed=0, tick=1, first=0, observations=[]),
               protocol.encode("act", client="c", seed=0, tick=1, first=0, observations=[[1.0, 2.0]]),
               protocol.encode("act", seed=0, tick=1, observations=[[0.0] * 508])]
        for payload in bad:
            replies = list(session.get("twin/policy/strict/act", payload=payload, timeout=10))
            assert len(replies) == 1 and replies[0].ok is None
        ok = list(session.get("twin/policy/strict/act", timeout=10, payload=protocol.encode(
            "act", client="c", seed=0, tick=1, first=0, observations=[[0.0] * 508])))
        assert protocol.decode(ok[0].ok.payload.to_bytes(), "action")["tick"] == 1
    finally:
        session.close()
        stranger.close()
        stats = stop(service)
    assert "served 1 decisions" in stats and "rejected 4 queries" in stats


@pytest.mark.parametrize("placement", [[], ["--policy-process"]])
def test_no_service_is_a_clear_error(tmp_path, placement):
    if placement:
        placement = [*placement, "--zenoh-port", str(free_port())]
    result = run_twin("run", "hallway", "--steps", "10", "--policy", "service:nobody", "--service-endpoint",
                      endpoint(free_port()), "--connect-timeout", "1", *placement)
    assert result.returncode == 1 and "no policy service 'nobody'" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("args, message", [
    (["run", "hallway", "--policy", "service:two words"], "a service name is"),
    (["policy", "serve", "/nonexistent"], "is not a trained agent"),
    (["eval", "/nonexistent"], "is not a trained agent"),
    (["eval", "--policy", "scripted"], "give an agent's folder, or --scenario and --policy"),
])
def test_bad_policy_arguments_are_one_line_errors(args, message):
    result = run_twin(*args)
    assert result.returncode != 0 and message in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize("command", [["run", "hallway", "--steps", "10", "--policy"], ["policy", "serve"]])
def test_an_agent_whose_folder_disagrees_with_its_model_is_refused(tmp_path, hallway_agent, command):
    import shutil

    folder = tmp_path / "edited"
    shutil.copytree(hallway_agent, folder)
    info = json.loads((folder / "agent.json").read_text())
    (folder / "agent.json").write_text(json.dumps({**info, "intent": False}))  # the model still wants a belief
    result = run_twin(*command, str(folder), timeout=120)
    assert result.returncode == 1 and "observation space does not match" in result.stderr, result.stderr
    assert "Traceback" not in result.stderr


class _Recording:
    """A Zenoh session that keeps every query payload it sends and every reply payload it gets."""

    def __init__(self, session, into: list) -> None:
        self._session, self._into = session, into

    def get(self, key, payload, **options):
        self._into.append(("act", json.loads(payload)))
        replies = list(self._session.get(key, payload=payload, **options))
        self._into += [("action", json.loads(reply.ok.payload.to_bytes())) for reply in replies if reply.ok]
        return replies

    def __getattr__(self, name):
        return getattr(self._session, name)


def test_what_a_twin_asks_the_service_and_is_answered_is_valid_under_the_schemas(hallway_agent):
    """Real traffic, the twin's ServedPolicy against `twin policy serve`, validated against the schemas
    `twin protocol schema` writes (docs/protocol/schemas/hallway/service-*.schema.json)."""
    import jsonschema

    from policies.service import ServedPolicy
    from twin.policy.core import Observation
    from twin.scenarios.hallway import observation
    from twin.scenarios.hallway.config import HallwayConfig
    from twin.scenarios.hallway.controller import HallwayController
    from twin.scenarios.schemas import all_schemas

    listen = endpoint(free_port())
    service = serve(hallway_agent, listen, "schemas")
    traffic = []
    try:
        policy = ServedPolicy("schemas", HallwayController(HallwayConfig()), endpoint=listen, timeout=5.0)
        policy.reset(5)
        policy.session = _Recording(policy.session, traffic)
        rng = np.random.default_rng(0)
        for tick in range(5):
            seen = Observation(tick, rng.normal(size=observation.SIZE), np.zeros(2), np.zeros(2))
            policy.observe(seen)
            policy.act(seen)
        policy.close()
    finally:
        stop(service)
    schemas = all_schemas(["hallway"])
    for kind, message in traffic:
        jsonschema.validate(message, schemas[f"hallway/service-{kind}.schema.json"])
    assert [kind for kind, _ in traffic] == ["act", "action"] * 5
    wrong = dict(traffic[1][1], action=[7, 0])  # sound 7 of 0-6
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(wrong, schemas["hallway/service-action.schema.json"])
