"""A person's body in PyBullet: a capsule that LiDAR beams, camera rays and the robot's bumper meet,
drawn with a head and arms; the right arm rises to wave."""

from __future__ import annotations

import math

from twin.physics.pybullet import Physics, pybullet

SKIN = (0.93, 0.78, 0.66, 1.0)


class PersonBody:
    """radius: of the body's collision capsule, m. rgba: clothes colour. height: m."""

    def __init__(self, physics: Physics, radius: float = 0.25, height: float = 1.70, rgba=(0.2, 0.4, 0.8, 1.0)) -> None:
        self.client = physics.client
        c = self.client
        trunk = height - 0.25  # the capsule reaches from the floor to the neck
        collision = c.createCollisionShape(pybullet.GEOM_CAPSULE, radius=radius, height=trunk - 2 * radius,
                                           collisionFramePosition=[0, 0, trunk / 2])
        visual = c.createVisualShapeArray(
            shapeTypes=[pybullet.GEOM_CAPSULE, pybullet.GEOM_SPHERE, pybullet.GEOM_CAPSULE],
            radii=[radius * 0.8, 0.11, 0.05], lengths=[trunk - 1.6 * radius, 0.0, 0.55],
            rgbaColors=[list(rgba), list(SKIN), list(rgba)],
            visualFramePositions=[[0, 0, trunk / 2], [0, 0, height - 0.1], [0, 0.22, trunk - 0.45]])
        arm = c.createVisualShape(pybullet.GEOM_CAPSULE, radius=0.05, length=0.55, rgbaColor=list(rgba),
                                  visualFramePosition=[0, 0, -0.3])
        self.shoulder_height = trunk - 0.1
        self.body = c.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=collision, baseVisualShapeIndex=visual, basePosition=[0, 0, -10],
            linkMasses=[0.0], linkCollisionShapeIndices=[-1], linkVisualShapeIndices=[arm],
            linkPositions=[[0, -0.22, self.shoulder_height]], linkOrientations=[[0, 0, 0, 1]],
            linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
            linkParentIndices=[0], linkJointTypes=[pybullet.JOINT_REVOLUTE], linkJointAxis=[[1, 0, 0]])

    def place(self, x: float, y: float, heading: float, present: bool = True, waving: bool = False) -> None:
        """Puts the body at (x, y) facing `heading`; an absent person waits under the floor."""
        position = [x, y, 0.0] if present else [x, y, -10.0]
        self.client.resetBasePositionAndOrientation(self.body, position,
                                                    self.client.getQuaternionFromEuler([0, 0, heading]))
        self.client.resetJointState(self.body, 0, -2.6 if waving else 0.0)

    @staticmethod
    def colour(index: int) -> tuple[float, float, float, float]:
        """Distinct clothes for up to a handful of people."""
        hue = (0.61 + 0.23 * index) % 1.0
        r, g, b = (abs(math.sin(math.pi * (hue + k / 3))) for k in range(3))
        return (0.25 + 0.6 * r, 0.25 + 0.6 * g, 0.25 + 0.6 * b, 1.0)
