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

from twin.config import setting
from twin.scenarios.user_behaviour import Scenario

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
    """One reaching run; defaults are the study's (Method/Setup, Table A1)."""

    steps: int = setting(4000, "run", "control steps in an episode (the study's 4000)", minimum=1,
                       maximum=100_000_000)
    seed: int = setting(0, "run", "seed of the person's target draws and of random policies",
                      minimum=0, maximum=2**31 - 1)
    control_step: float = setting(0.02, "run", "seconds per control step (one study time step)", minimum=1e-4,
                                  maximum=10.0)
    physics_substeps: int = setting(10, "run", "physics steps per control step (10 gives 500 Hz)", minimum=1,
                                  maximum=1000)
    p_right: float = setting(0.5, "targets", "P(target at x = +9) once the skew starts (see skew)", 0.0, 1.0)
    skew: str = setting("second_half", "targets", "when targets follow p_right: 'second_half' of each episode "
                        "(both axes 50-50 before) or the 'whole' episode (the study's curriculum over training "
                        "halves, as `twin experiment` plans run it)", choices=("second_half", "whole"))
    max_target_steps: int = setting(200, "targets", "a target stays up at most this many steps", minimum=1,
                                  maximum=1_000_000)
    isi_steps: int = setting(50, "targets", "inter-stimulus interval, steps", minimum=1, maximum=1_000_000)
    target_radius: float = setting(SU, "targets", "radius of a target sphere, m (1 su)", minimum=0.001)
    watchdog_s: float = setting(0.1, "can", "motor drivers stop after this long without a valid command, s",
                                minimum=0.0)
    can_timeout_s: float = setting(2.0, "can", "how long a CAN node waits for a tick's frames from another "
                                               "process, s", minimum=0.001)

    def fmu_start_values(self) -> dict:
        """The UserBehaviour FMU's parameters for this run."""
        return {
            "scenario": int(Scenario.REACHING),
            "seed": self.seed,
            "control_period": self.control_step,
            "reaching.episode_steps": self.steps,
            "reaching.p_right": self.p_right,
            "reaching.skew_from_step": -1 if self.skew == "second_half" else 0,  # -1: halfway
            "reaching.max_target_steps": self.max_target_steps,
            "reaching.isi_steps": self.isi_steps,
        }
