"""A scenario's co-simulation as a Gymnasium environment: the participants `twin run` builds, in-process,
with the agent in the policy's place.

One env per scenario (each scenario's env.py subclasses this one and says what the agent sees); the
reward is the scenario's metrics observer's, the action goes through the scenario's controller
(`Controller.from_action`). A learner's own view (its state, masks, intent belief) is a wrapper on top
(policies.agents.common.view).
"""

from __future__ import annotations

import uuid
from dataclasses import replace
from typing import Any, Callable, ClassVar

import gymnasium
import numpy as np

from twin import config as configuration
from twin import registry, scenarios
from twin.can.bus import bus_spec
from twin.clock import Clock
from twin.fmu.build import built_fmu
from twin.master import Master
from twin.policy.core import Observation, Policy
from twin.policy.participant import PolicyParticipant
from twin.scenarios.core import Metrics


class _Agent(Policy):
    """Hands the agent's decision to the policy participant, and every tick's observation to the listeners."""

    decision = None

    def __init__(self, listeners: list[Callable[[Observation], None]]) -> None:
        self.listeners = listeners

    def observe(self, observation: Observation) -> None:
        for listener in self.listeners:
            listener(observation)

    def act(self, observation: Observation):
        return self.decision


class CoSimEnv(gymnasium.Env):
    """config: the scenario's configuration (its defaults if None); fmu: the user model (default: the
    scenario's, built).

    After reset: master (the run), metrics (its scenario metrics), controller (the policy participant's),
    last_observation (the policy's Observation now). reset_listeners: callables told the run's seed before
    each episode starts. tick_listeners: callables told every tick's Observation, also those within one
    step of a long action (an agent's belief follows every tick).
    """

    metadata = {"render_modes": []}
    scenario_name: ClassVar[str]  # the Scenario plug-in this env runs

    def __init__(self, config=None, fmu=None) -> None:
        self.scenario = scenarios.get(self.scenario_name)
        self.config = config or self.scenario.config_class()
        self.fmu = fmu or built_fmu(self.scenario.fmu_model)
        self._channel = f"env-{uuid.uuid4().hex[:12]}"  # this env's own CAN bus in the process
        self.controller = self.scenario.controller(self.config)
        self.action_space = self.controller.action_space
        self.master: Master | None = None
        self.metrics: Metrics | None = None
        self.reset_listeners: list[Callable[[int], None]] = []
        self.tick_listeners: list[Callable[[Observation], None]] = []
        self._agent = _Agent(self.tick_listeners)
        self._policy: PolicyParticipant | None = None
        self.last_observation: Observation | None = None
        self.ticks_run = 0  # control steps run over the env's life, every episode (for throughput figures)

    def observation(self, observation: Observation):
        """What the agent sees of the policy's observation."""
        return observation.vector.astype(np.float32)

    def info(self) -> dict[str, Any]:
        """The step's info. A scenario adds `measure` (a dict of numbers) on the ticks its study measures
        something through training (reaching: the hand at each ISI end); `twin train` logs those."""
        return {"tick": self.master.tick}

    def reconfigure(self, **changes) -> None:
        """Changes configuration fields (checked like a file's) from the next episode on: a curriculum."""
        self.config = configuration.replace(self.config, **changes)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._close_master()
        # options["run_seed"]: the run's seed itself, as `twin run --seed` takes it
        run_seed = int((options or {}).get("run_seed", self.np_random.integers(0, 2**31 - 1)))
        for listener in self.reset_listeners:
            listener(run_seed)
        config = replace(self.config, seed=run_seed)
        scenario = self.scenario(config, self.fmu, "scripted")
        self.controller = scenario.controller(config)
        participants = []
        for spec in scenario.specs(bus_spec(self._channel, scenario.name)):
            if spec.name == "policy":
                self._policy = PolicyParticipant(spec.name, self.controller, self._agent, spec.config["can"], run_seed)
                participants.append(self._policy)
            else:
                participants.append(registry.build(spec))
        self.metrics = scenario.metrics()
        self.master = Master(participants, scenario.connections(), Clock.from_seconds(config.control_step),
                             [self.metrics])
        self.master.initialize()
        self.master.advance(until="policy")
        return self.observation(self._prepare()), self.info()

    def _prepare(self) -> Observation:
        self.last_observation = self._policy.prepare(self.master.tick, self.master.inputs_for("policy"))
        return self.last_observation

    def run_decision(self, decision) -> tuple[Observation, float, bool]:
        """Runs the controller's `decision` until the next one is due or the episode ends; returns the
        observation then, the summed reward and whether the episode was truncated."""
        self._agent.decision = decision
        reward, steps = 0.0, self.config.steps
        while True:
            self.master.advance(until="policy")
            self.ticks_run += 1
            reward += self.metrics.reward
            observation = self._prepare()
            if self.master.tick >= steps or self.controller.needs_decision():
                break
        return observation, reward, self.master.tick >= steps

    def step(self, action):
        observation, reward, truncated = self.run_decision(self.controller.from_action(action))
        return self.observation(observation), reward, False, truncated, self.info()

    def _close_master(self) -> None:
        if self.master is not None:
            self.master.terminate()
            self.master = None

    def close(self) -> None:
        self._close_master()
