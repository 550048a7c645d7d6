"""The co-simulation as a Gymnasium environment: the same participants `twin run` builds, in-process,
with the agent in the policy's place. Scenario envs say how actions become decisions and what the reward is."""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import replace

import gymnasium
import numpy as np

from policies.core import Observation, Policy
from policies.service import PolicyParticipant, controller_for
from twin import registry
from twin.can.bus import bus_spec
from twin.clock import Clock
from twin.fmu.build import built_fmu
from twin.master import Master

_instances = 0


class _Agent(Policy):
    """Hands the agent's decision to the policy service, and every tick's observation to the listeners."""

    decision = None

    def __init__(self) -> None:
        self.listeners: list = []

    def observe(self, observation: Observation) -> None:
        for listener in self.listeners:
            listener(observation)

    def act(self, observation: Observation):
        return self.decision


class CoSimEnv(gymnasium.Env):
    """scenario_class: the scenario; config: its configuration; fmu: the UserBehaviour FMU (default: built).

    tick_listeners: callables told every tick's policy Observation (an agent's belief follows every tick,
    also those within one step of a long action). last_observation: the latest one.
    """

    metadata = {"render_modes": []}
    scenario_class: type

    def __init__(self, config=None, fmu=None) -> None:
        global _instances
        self.config = config or self.scenario_class.config_class()
        self.fmu = fmu or built_fmu()
        _instances += 1
        self._twin_id = f"env{_instances}"  # one CAN channel per env in the process
        self.controller = controller_for(self.scenario_class.name, self._config_json(self.config))
        self.master: Master | None = None
        self._agent = _Agent()
        self.tick_listeners = self._agent.listeners
        self._policy: PolicyParticipant | None = None
        self.last_observation: Observation | None = None

    @staticmethod
    def _config_json(config):
        from dataclasses import asdict

        return asdict(config)

    @abstractmethod
    def decision(self, action):
        """The controller's decision for an agent's action."""

    @abstractmethod
    def reward(self, master: Master) -> float:
        """Reward of the tick that just ended."""

    def observation(self, observation: Observation):
        """What the agent sees of the policy's observation."""
        return observation.vector.astype(np.float32)

    def info(self, master: Master) -> dict:
        return {"tick": master.tick}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._close_master()
        # options["run_seed"]: the run's seed itself, as `twin run --seed` takes it
        run_seed = int((options or {}).get("run_seed", self.np_random.integers(0, 2**31 - 1)))
        config = replace(self.config, seed=run_seed)
        scenario = self.scenario_class(config, self.fmu, "scripted")
        specs = scenario.specs(bus_spec(self._twin_id, scenario.name, across_processes=False))
        controller = controller_for(scenario.name, self._config_json(config))
        participants = []
        for spec in specs:
            if spec.name == "policy":
                self._policy = PolicyParticipant(spec.name, controller, self._agent, spec.config["can"], run_seed)
                participants.append(self._policy)
            else:
                participants.append(registry.build(spec))
        self.master = Master(participants, scenario.connections(), Clock.from_seconds(config.control_step))
        self.master.initialize()
        self.master.advance(until="policy")
        return self.observation(self._prepare()), self.info(self.master)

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
            reward += self.reward(self.master)
            observation = self._prepare()
            if self.master.tick >= steps or self._policy.controller.needs_decision():
                break
        return observation, reward, self.master.tick >= steps

    def step(self, action):
        observation, reward, truncated = self.run_decision(self.decision(action))
        return self.observation(observation), reward, False, truncated, self.info(self.master)

    def _close_master(self) -> None:
        if self.master is not None:
            self.master.terminate()
            self.master = None

    def close(self) -> None:
        self._close_master()
