"""`twin protocol check SCENARIO -- COMMAND`: a conformance kit for external policies in any language.

It starts COMMAND (`{config}` in it, and the environment variable TWIN_CLIENT_CONFIG, name the Zenoh client
configuration it writes: endpoint and credentials, as `twin run --policy external` writes them) and plays a
mock master at it, over the real protocol (docs/protocol.md), one rule after another:

    joins          the client declares twin/<id>/participant/policy/alive
    init           init gets outputs, tick 0, naming the run
    steps          step n gets outputs, tick n + 1, naming the run, a decision valid under the scenario's
                   schema (twin protocol schema SCENARIO/policy-step-reply)
    gap            after a gap in the ticks (the master gave up on some, or the client rejoined), steps go on
                   without a fresh init
    newest         a step answered late (after its timeout) does not hold up the next one
    foreign        a query of another run gets no outputs naming that run
    malformed      a step that is not valid (no inputs; not JSON) gets an error reply or none, and the client
                   still answers the next step
    terminate      terminate gets a report naming the run
    exits          the client ends by itself after terminate, with exit code 0

Each rule prints PASS or FAIL with what was seen; the exit code is the number of rules failed (0: conformant).
The inputs sent are observation vectors the scenario's observation space allows (seeded), not a live twin's.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import jsonschema
import numpy as np
import zenoh

from twin import scenarios
from twin.errors import TwinError
from twin.policy.external import description
from twin.scenarios.schemas import external_policy_schemas
from twin.transport import protocol
from twin.transport.session import Credentials, Gate, client_config, endpoint, free_port, open_session, write_private

TWIN_ID = "0"
NAME = "policy"
STEP_NS = 20_000_000


@dataclass
class Verdict:
    rule: str
    passed: bool
    detail: str

    def line(self) -> str:
        return f"{'PASS' if self.passed else 'FAIL'}  {self.rule:10} {self.detail}"


class MockMaster:
    """The master's side of the protocol, at one participant, able to send what a real master would not."""

    def __init__(self, session: zenoh.Session, scenario: str, seed: int = 0) -> None:
        cls = scenarios.get(scenario)
        self.controller = cls.controller(cls.configure(None))
        self.session, self.scenario, self.run = session, scenario, f"conformance-{os.getpid()}"
        self.schemas = external_policy_schemas(scenario)
        self.random = np.random.default_rng(seed)

    def query(self, operation: str, payload: bytes, timeout: float) -> list[tuple[str, object]]:
        """Every reply within `timeout`: ("ok", message or the raw text) or ("err", text)."""
        got = []
        for reply in self.session.get(protocol.participant_key(TWIN_ID, NAME, operation), payload=payload,
                                      encoding=protocol.ENCODING, timeout=timeout,
                                      target=zenoh.QueryTarget.ALL, consolidation=zenoh.ConsolidationMode.NONE):
            kind, sample = ("ok", reply.ok) if reply.ok is not None else ("err", reply.err)
            raw = sample.payload.to_bytes()
            try:
                got.append((kind, json.loads(raw)))
            except ValueError:
                got.append((kind, raw.decode("utf-8", "replace")))
        return [g for g in got if not (g[0] == "err" and g[1] == "Timeout")]

    def init(self, timeout: float) -> list:
        spec = {"kind": "external-policy", "name": NAME, "config": description(self.scenario, self.controller)}
        return self.query("init", protocol.encode("init", twin=TWIN_ID, run=self.run, step_ns=STEP_NS, spec=spec),
                          timeout)

    def inputs(self) -> dict:
        space = self.controller.observation_space
        low, high = np.maximum(space.low, -10.0), np.minimum(space.high, 10.0)
        joints = len(self.controller.joints)
        return {"observation": [float(x) for x in self.random.uniform(low, high).ravel()],
                "joint_position": [float(x) for x in self.random.uniform(-0.5, 0.5, joints)],
                "joint_velocity": [0.0] * joints}

    def step(self, tick: int, timeout: float, run: str | None = None, inputs: dict | None = None) -> list:
        h = STEP_NS / 1e9
        return self.query("step", protocol.encode("step", run=run or self.run, tick=tick, time=tick * h, step=h,
                                                  inputs=self.inputs() if inputs is None else inputs), timeout)

    def answer(self, replies: list, tick: int | None, kind: str = "step") -> str | None:
        """None if the replies hold exactly what the protocol asks of this reply; else what is wrong."""
        mine = [m for k, m in replies if k == "ok" and isinstance(m, dict) and m.get("run") == self.run]
        if not mine:
            errors = [m for k, m in replies if k == "err"]
            return f"an error reply: {errors[0]!r}" if errors else \
                f"no reply naming the run{' (replies: %r)' % replies if replies else ''}"
        message = mine[0]
        schema = self.schemas["step-reply"] if kind == "step" else None
        try:
            if schema is not None:
                jsonschema.validate(message, schema)
            elif message.get("v") != protocol.VERSION or message.get("type") != ("report" if kind == "terminate"
                                                                                else "outputs"):
                return f"not a version-{protocol.VERSION} {kind} reply: {message!r}"
        except jsonschema.ValidationError as error:
            return f"not valid under {self.scenario}/policy-step-reply: {error.message}"
        if tick is not None and message.get("tick") != tick:
            return f"tick {message.get('tick')!r}, expected {tick}"
        return None


def check(scenario: str, command: list[str], steps: int = 20, timeout: float = 30.0, step_timeout: float = 2.0,
          out=print) -> list[Verdict]:
    """Plays the mock master at COMMAND; prints and returns a verdict per rule."""
    if not command:
        raise TwinError("give the client's command after --, e.g. twin protocol check reaching -- python client.py "
                        "--zenoh-config {config}")
    verdicts: list[Verdict] = []

    def judge(rule: str, problem: str | None, fine: str) -> bool:
        verdicts.append(Verdict(rule, problem is None, fine if problem is None else problem))
        out(verdicts[-1].line())
        return problem is None

    gate = Gate(Credentials.new())
    where = endpoint(free_port())
    folder = Path(tempfile.mkdtemp(prefix="twin-check-"))
    config = write_private(folder / "client.json5", json.dumps(client_config([where], gate.credentials)) + "\n")
    argv = [part.replace("{config}", str(config)) for part in command]
    log = folder / "client.log"
    with open_session(listen=[where], gate=gate) as session, open(log, "w") as client_log:
        present = []
        alive = session.liveliness().declare_subscriber(protocol.participant_key(TWIN_ID, NAME, "alive"),
                                                        lambda sample: present.append(sample.kind), history=True)
        try:
            client = subprocess.Popen(argv, env={**os.environ, "TWIN_CLIENT_CONFIG": str(config)},
                                      stdout=client_log, stderr=subprocess.STDOUT)
        except OSError as error:
            raise TwinError(f"cannot start {argv[0]}: {error.strerror}") from None
        try:
            master = MockMaster(session, scenario)
            deadline = time.monotonic() + timeout
            while not present and time.monotonic() < deadline and client.poll() is None:
                time.sleep(0.05)
            if not judge("joins", None if present else f"no {protocol.participant_key(TWIN_ID, NAME, 'alive')} "
                         f"within {timeout:g} s" + (f" (the client exited {client.returncode})"
                                                    if client.poll() is not None else ""),
                         f"{protocol.participant_key(TWIN_ID, NAME, 'alive')} declared"):
                return verdicts
            judge("init", master.answer(master.init(timeout), 0, "init"), "outputs for tick 0, naming the run")
            problems = [(n, p) for n in range(steps) if (p := master.answer(master.step(n, step_timeout), n + 1))]
            judge("steps", f"step {problems[0][0]}: {problems[0][1]} ({len(problems)} of {steps} steps wrong)"
                  if problems else None, f"{steps} steps answered with tick n + 1 and a valid decision")
            tick = steps + 7
            judge("gap", master.answer(master.step(tick, step_timeout), tick + 1),
                  f"step {tick} after a gap answered, no init needed")
            master.step(tick + 1, 0.001)  # gives up at once: any reply to it comes late and is dropped
            judge("newest", master.answer(master.step(tick + 2, step_timeout), tick + 3),
                  "the step after a late one answered in time")
            other = master.step(tick + 3, 1.0, run="another-run")
            wrong = [m for k, m in other if k == "ok" and isinstance(m, dict) and m.get("run") == "another-run"]
            judge("foreign", f"answered another run's query: {wrong[0]!r}" if wrong else None,
                  "another run's query got no outputs naming that run")
            bad = master.step(tick + 4, 1.0, inputs={})
            bad += master.query("step", b"not json", 1.0)
            claimed = [m for k, m in bad if k == "ok" and isinstance(m, dict) and m.get("type") == "outputs"
                       and m.get("tick") == tick + 5]
            after = master.answer(master.step(tick + 5, step_timeout), tick + 6)
            judge("malformed", f"a step without inputs got outputs: {claimed[0]!r}" if claimed else
                  (f"the next step: {after}" if after else None),
                  "malformed steps got an error reply or none, and the next step was answered")
            judge("terminate", master.answer(master.query("terminate", protocol.encode("terminate", run=master.run),
                                                          timeout), None, "terminate"), "a report naming the run")
            try:
                code = client.wait(timeout=10)
                judge("exits", None if code == 0 else f"exit code {code}", "ended by itself, exit code 0")
            except subprocess.TimeoutExpired:
                judge("exits", "still running 10 s after terminate", "")
            return verdicts
        finally:
            alive.undeclare()
            if client.poll() is None:
                client.kill()
                client.wait()
            gate.close()
            if not all(v.passed for v in verdicts):
                tail = log.read_text(errors="replace").strip().splitlines()[-5:]
                if tail:
                    out("the client's last lines:\n  " + "\n  ".join(tail))
            shutil.rmtree(folder, ignore_errors=True)
