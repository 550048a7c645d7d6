"""Parameters of the reaching scenario and the study's coordinates.

The study works in Unity units with y up: the four targets sit at x = +-9,
y = 9, z = +-9 relative to the shoulder. The twin takes 1 study unit (su) as
0.04 m (targets 0.36 m off the shoulder on each axis, 0.62 m away: about a
human arm's reach) and maps study axes to the world's right-handed z-up
frame as x -> x (right), z -> y (forward), y -> z (up).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SU = 0.04  # metres per study unit
SHOULDER = (0.0, 0.0, 1.0)  # world position of the shoulder, m


def study_to_world(point_su) -> np.ndarray:
    """A point in study units relative to the shoulder -> world position in m."""
    x, y, z = point_su
    return np.asarray(SHOULDER) + SU * np.array([x, z, y])


def world_to_study(point_m) -> np.ndarray:
    """A world position in m -> study units relative to the shoulder."""
    dx, dy, dz = (np.asarray(point_m, dtype=float) - np.asarray(SHOULDER)) / SU
    return np.array([dx, dz, dy])


@dataclass(frozen=True)
class ReachingConfig:
    """One reaching run. Defaults are the study's.

    steps: control steps in an episode (the study's 4000).
    seed: seeds the person's target draws and the random policy.
    p_right: P(target at x = +9) in the episode's second half, 0.0 ... 1.0.
    control_step: seconds per control step (one study time step).
    physics_substeps: physics steps per control step (10 gives 500 Hz).
    max_target_steps: a target stays up at most this many steps.
    isi_steps: inter-stimulus interval in steps.
    target_radius: radius of a target sphere, m (1 su).
    watchdog_s: motor drivers stop after this long without a valid command.
    can_timeout_s: how long a CAN node waits for the frames of a tick that cross processes.
    """

    steps: int = 4000
    seed: int = 0
    p_right: float = 0.5
    control_step: float = 0.02
    physics_substeps: int = 10
    max_target_steps: int = 200
    isi_steps: int = 50
    target_radius: float = SU
    watchdog_s: float = 0.1
    can_timeout_s: float = 2.0

    def fmu_start_values(self) -> dict:
        """The UserBehaviour FMU's parameters for this run."""
        return {
            "scenario": 1,
            "seed": self.seed,
            "control_period": self.control_step,
            "reaching.episode_steps": self.steps,
            "reaching.p_right": self.p_right,
            "reaching.max_target_steps": self.max_target_steps,
            "reaching.isi_steps": self.isi_steps,
        }
