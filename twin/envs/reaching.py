"""twin/Reaching-v0: the reaching co-simulation in-process, the agent's action as joint torques.

The very participants of `twin run reaching` (UserBehaviour FMU, policy
service on the CAN bus, PyBullet arm on its motor drivers), stepped by the
same master; the agent takes the policy's place.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import gymnasium
import numpy as np

from policies.core import Observation, Policy
from policies.service import PolicyParticipant
from twin import registry
from twin.can.bus import bus_spec
from twin.clock import Clock
from twin.fmu.build import built_fmu
from twin.master import Master
from twin.robots.arm import TORQUE_LIMITS
from twin.scenarios.reaching import observation
from twin.scenarios.reaching.config import ReachingConfig
from twin.scenarios.reaching.scenario import ReachingScenario

_instances = 0


class _AgentTorques(Policy):
    """Hands the agent's last action to the policy service."""

    def __init__(self) -> None:
        self.torque = np.zeros(len(TORQUE_LIMITS))

    def act(self, observation: Observation) -> np.ndarray:
        return self.torque


class ReachingEnv(gymnasium.Env):
    """The study's serial-reaction-time reaching task.

    Observation: the study's 33 elements (arm kinematics, goal position, goal presence), float32.
    Action: 4 values in [-1, 1], each scaled to its motor driver's torque limit.
    Reward: the user-behaviour FMU's reward for the step: 1 - 0.001 k on a touch
        k steps after onset, minus 0.0001 per study unit the hand moved.
    Episodes are truncated after `steps` control steps (the study's 4000).

    p_right: P(target on the right) in the episode's second half.
    config: a full ReachingConfig (overrides steps and p_right).
    fmu: the UserBehaviour FMU (default: built from fmus/).
    """

    metadata = {"render_modes": []}

    def __init__(self, p_right: float = 0.5, steps: int = 4000, config: ReachingConfig | None = None,
                 fmu: str | Path | None = None) -> None:
        global _instances
        self.config = config or ReachingConfig(steps=steps, p_right=p_right)
        self.fmu = Path(fmu) if fmu else built_fmu()
        _instances += 1
        self._twin_id = f"env{_instances}"  # one CAN channel per env in the process
        self.limits = np.asarray(TORQUE_LIMITS, dtype=np.float64)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (observation.SIZE,), np.float32)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (len(TORQUE_LIMITS),), np.float32)
        self.master: Master | None = None
        self._agent = _AgentTorques()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._close_master()
        run_seed = int(self.np_random.integers(0, 2**31 - 1))
        config = replace(self.config, seed=run_seed)
        scenario = ReachingScenario(config, self.fmu, "scripted")
        specs = scenario.specs(bus_spec(self._twin_id, "arm", across_processes=False))
        participants = [PolicyParticipant(spec.name, self._agent, spec.config["can"], run_seed)
                        if spec.name == "policy" else registry.build(spec) for spec in specs]
        self.master = Master(participants, scenario.connections(), Clock.from_seconds(config.control_step))
        self._agent.torque = np.zeros(len(TORQUE_LIMITS))
        self.master.initialize()
        self.master.advance(until="policy")
        return self._observe(), self._info()

    def step(self, action):
        action = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        self._agent.torque = action * self.limits
        self.master.advance(until="policy")
        reward = float(self.master.outputs["user"]["reaching.reward"])
        truncated = self.master.tick >= self.config.steps
        return self._observe(), reward, False, truncated, self._info()

    def _observe(self) -> np.ndarray:
        return observation.observe(self.master.inputs_for("policy")).astype(np.float32)

    def _info(self) -> dict:
        user = self.master.outputs["user"]
        return {"tick": self.master.tick, "targets_presented": user["reaching.targets_presented"],
                "targets_touched": user["reaching.targets_touched"], "isi_end": user["reaching.isi_end"],
                "curriculum_phase": user["reaching.curriculum_phase"],
                "hand_x": self.master.outputs["robot"]["hand_x"]}

    def _close_master(self) -> None:
        if self.master is not None:
            self.master.terminate()
            self.master = None

    def close(self) -> None:
        self._close_master()
