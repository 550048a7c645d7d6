"""A PyBullet physics client in DIRECT mode, set up for deterministic stepping."""

from __future__ import annotations

import contextlib
import ctypes
import functools
import os


@contextlib.contextmanager
def _quiet_stdout():
    """PyBullet's C code prints its build time and URDF warnings straight to fds 1 and 2;
    keep them off twin's output."""
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:
        yield
        return
    with open(os.devnull, "w") as devnull:
        for fd in (1, 2):
            os.dup2(devnull.fileno(), fd)
        try:
            yield
        finally:
            ctypes.CDLL(None).fflush(None)  # C stdio buffers what it printed; flush it into devnull
            for fd, copy in zip((1, 2), saved):
                os.dup2(copy, fd)
                os.close(copy)


with _quiet_stdout():
    import pybullet
    from pybullet_utils.bullet_client import BulletClient


class _Client(BulletClient):
    """BulletClient that binds each PyBullet function to its physics server once: BulletClient builds a new
    functools.partial on every call, which cost more than a small arm's physics step."""

    def __getattr__(self, name):
        attribute = super().__getattr__(name)
        if name != "disconnect" and isinstance(attribute, functools.partial):
            self.__dict__[name] = attribute
        return attribute


class Physics:
    """One PyBullet world.

    timestep: physics step in seconds (1/240 s or finer for the twin's robots).
    gravity: world gravity, z up.
    """

    def __init__(self, timestep: float, gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)) -> None:
        self.timestep = timestep
        with _quiet_stdout():
            self.client = _Client(connection_mode=pybullet.DIRECT)
        # Deterministic broad phase: the same calls give the same contacts, run after run.
        self.client.setPhysicsEngineParameter(fixedTimeStep=timestep, numSubSteps=0, deterministicOverlappingPairs=1)
        self.client.setGravity(*gravity)

    def load_urdf(self, path, position=(0.0, 0.0, 0.0), fixed_base: bool = True) -> int:
        with _quiet_stdout():
            return self.client.loadURDF(str(path), basePosition=list(position), useFixedBase=fixed_base,
                                        flags=pybullet.URDF_USE_INERTIA_FROM_FILE)

    def add_plane(self, half_size=2.0, rgba=(0.85, 0.85, 0.82, 1.0), center=(0.0, 0.0)) -> int:
        """A static floor at z = 0, drawn as a rectangle of half_size (one number, or x and y) around center."""
        hx, hy = (half_size, half_size) if isinstance(half_size, (int, float)) else half_size
        shape = self.client.createCollisionShape(pybullet.GEOM_PLANE)
        visual = self.client.createVisualShape(pybullet.GEOM_BOX, halfExtents=[hx, hy, 0.001],
                                               rgbaColor=list(rgba), visualFramePosition=[center[0], center[1], 0.0])
        return self.client.createMultiBody(0.0, shape, visual, [0.0, 0.0, 0.0])

    def add_sphere(self, radius: float, rgba, position=(0.0, 0.0, 0.0)) -> int:
        """A static sphere."""
        shape = self.client.createCollisionShape(pybullet.GEOM_SPHERE, radius=radius)
        visual = self.client.createVisualShape(pybullet.GEOM_SPHERE, radius=radius, rgbaColor=list(rgba))
        return self.client.createMultiBody(0.0, shape, visual, list(position))

    def step(self, substeps: int = 1) -> None:
        for _ in range(substeps):
            self.client.stepSimulation()

    def close(self) -> None:
        try:
            self.client.disconnect()
        except pybullet.error:
            pass
