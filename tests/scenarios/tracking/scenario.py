"""The tracking scenario: what it is made of, how it is wired, what a run reports."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium
import numpy as np

import robots
from twin import config as configuration
from twin.can.joints import TORQUE
from twin.clock import Clock
from twin.config import setting
from twin.master import connect
from twin.physics.pybullet import Physics
from twin.policy.controller import Controller
from twin.policy.core import Observation, Policy
from twin.robots.arm import CAN_JOINTS, REST_POSE, TORQUE_LIMITS, ReachingArm
from twin.scenarios.core import Metrics, Scenario
from twin.scenarios.env import CoSimEnv
from twin.scenarios.physics_twin import PhysicsTwin
from twin.scenarios.task import Intents, Task

LIMITS = np.asarray(TORQUE_LIMITS)


@dataclass(frozen=True)
class TrackingConfig:
    steps: int = setting(300, "run", "control steps in an episode", minimum=1)
    seed: int = setting(0, "run", "seed of random policies", minimum=0)
    control_step: float = setting(0.02, "run", "seconds per control step", minimum=1e-3)
    amplitude: float = setting(0.5, "user", "the oscillator's initial displacement: the angle to track, rad",
                               minimum=0.0, maximum=1.5)
    watchdog_s: float = setting(0.1, "can", "drivers stop after this long without a command, s", minimum=0.0)
    can_timeout_s: float = setting(2.0, "can", "wait for a tick's frames from another process, s", minimum=0.001)

    def fmu_start_values(self) -> dict:
        return {"x0": self.amplitude, "stiffness": 4.0, "damping": 0.1}


class observation:  # noqa: N801  (the layout a scenario names; a module elsewhere, a namespace here)
    TARGET, Q, QD, SIZE = 0, slice(1, 5), slice(5, 9), 9


class TrackingWorld(PhysicsTwin):
    """The arm on its torque drivers. Outputs: q (joint angles), joint_frames, torque."""

    def initialize(self, clock: Clock):
        self._clock = clock
        self.physics = Physics(clock.step / 10)
        self.arm = ReachingArm(self.physics)
        self.arm.reset(REST_POSE)
        self.drivers = self._join_bus(robots.path("arm.dbc"), CAN_JOINTS, TORQUE_LIMITS, TORQUE)
        return self._outputs(0, np.zeros(4))

    def step(self, tick, inputs):
        torque = self._receive_commands(tick, inputs)
        for _ in range(10):
            self.arm.apply_torques(torque)
            self.physics.step()
        return self._outputs(tick + 1, torque)

    def _outputs(self, tick, torque):
        q, qd = self.arm.joint_state()
        frames = self.drivers.send_state(tick, self._clock.time(tick), q, qd)
        return {"q": [float(x) for x in q], "joint_frames": frames, "torque": [float(t) for t in torque]}


class TrackingController(Controller):
    dbc, joints, messages = robots.path("arm.dbc"), CAN_JOINTS, TORQUE

    def __init__(self, config) -> None:
        super().__init__(config)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (observation.SIZE,), np.float64)
        self.decision_space = gymnasium.spaces.Box(-LIMITS, LIMITS, dtype=np.float64)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (4,), np.float32)
        self.torque = np.zeros(4)

    def observe(self, tick, inputs, positions, velocities):
        return Observation(tick, np.concatenate([[inputs["target"]], positions, velocities]), positions, velocities)

    def decide(self, decision):
        self.torque = np.asarray(decision, dtype=float)

    def command(self, tick, obs):
        return list(self.torque), {"torque": [float(t) for t in self.torque]}

    def idle_outputs(self):
        return {"torque": [0.0] * 4}

    def from_action(self, action):
        return np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0) * LIMITS

    def to_action(self, decision):
        return (np.asarray(decision) / LIMITS).astype(np.float32)

    @property
    def safe_action(self):
        return np.zeros(4, dtype=np.float32)

    def external_decision(self, outputs):
        return np.asarray(outputs["torque"], dtype=float)


class TrackingMetrics(Metrics):
    """Mean absolute tracking error of the first joint; reward: minus the error, each step."""

    def __init__(self, config) -> None:
        self.errors: list[float] = []

    def step_reward(self, master) -> float:
        return -abs(master.outputs["world"]["q"][0] - master.outputs["user"]["x"])

    def on_tick(self, master, tick):
        self.errors.append(abs(master.outputs["world"]["q"][0] - master.outputs["user"]["x"]))

    def summary(self, master):
        return {"episode_return": self.episode_return, "mean_tracking_error": float(np.mean(self.errors))}


class TrackingIntents(Intents):
    names, size = ("left", "right"), 1

    def truth(self, user):
        return int(user["x"] > 0)

    def features(self, vector):
        return np.array([vector[observation.TARGET]])


class TrackingTask(Task):
    scenario, algorithms, state_size = "tracking", ("ppo", "sac"), observation.SIZE
    defaults = {"ppo": {"n_steps": 64, "batch_size": 32, "policy_kwargs": {"net_arch": [16]}},
                "sac": {"learning_starts": 10, "policy_kwargs": {"net_arch": [16]}}}

    def state(self, vector):
        return np.asarray(vector, dtype=np.float32)

    def intents(self, target="intent"):
        return TrackingIntents()


class TrackingEnv(CoSimEnv):
    scenario_name = "tracking"

    def __init__(self, steps: int = 300, config=None, fmu=None) -> None:
        super().__init__(config or configuration.replace(TrackingConfig(), steps=steps), fmu)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (observation.SIZE,), np.float32)


class TrackingBaseline(Policy):
    """A PD controller on the first joint; the others held at the rest pose."""

    def __init__(self, config) -> None:
        pass

    def act(self, obs):
        v = obs.vector
        goal = np.array([v[observation.TARGET], *REST_POSE[1:]])
        return np.clip(30.0 * (goal - v[observation.Q]) - 2.0 * v[observation.QD], -LIMITS, LIMITS)


class TrackingScenario(Scenario):
    name, title = "tracking", "The arm's first joint tracks an oscillator (a plug-in scenario from the tests)"
    config_class, fmu_model = TrackingConfig, "Oscillator"
    world, controller, observation = TrackingWorld, TrackingController, observation
    metrics_class, task = TrackingMetrics, TrackingTask
    env, env_id = TrackingEnv, "twin-tests/Tracking-v0"
    flags = {"steps": "steps", "seed": "seed"}

    def connections(self):
        return connect([("user.x", "policy.target"), ("world.joint_frames", "policy.joint_frames"),
                        ("policy.can_frames", "world.command_frames"), ("policy.safe", "world.safe_torque_off")])

    def summary_lines(self, s):
        return [f"  mean tracking error {s['mean_tracking_error']:.3f} rad, return {s['episode_return']:.2f}"]
