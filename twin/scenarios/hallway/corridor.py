"""The hospital hallway in PyBullet: floor, two long walls with doors, end walls.

Corridor frame = world frame: x along the corridor from 0 to length, y
across it (0 on the centre line), z up. Doors are recesses drawn on the
walls every door_spacing metres, staggered between the two sides.
"""

from __future__ import annotations

from dataclasses import dataclass

from twin.physics.pybullet import Physics, pybullet

WALL = (0.88, 0.9, 0.86, 1.0)
DOOR = (0.55, 0.38, 0.22, 1.0)
FLOOR = (0.78, 0.8, 0.82, 1.0)
THICKNESS = 0.1


def _box(physics: Physics, half_extents, position, rgba, collides: bool = True) -> int:
    c = physics.client
    shape = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=list(half_extents)) if collides else -1
    visual = c.createVisualShape(pybullet.GEOM_BOX, halfExtents=list(half_extents), rgbaColor=list(rgba))
    return c.createMultiBody(0.0, shape, visual, list(position))


@dataclass
class Hallway:
    floor: int
    walls: list[int]  # what the robot must not run into
    doors: list[int]

    def bodies(self) -> dict[str, int]:
        return {"floor": self.floor, **{f"wall{i}": b for i, b in enumerate(self.walls)},
                **{f"door{i}": b for i, b in enumerate(self.doors)}}


def build(physics: Physics, config) -> Hallway:
    """Builds the hallway in the physics world."""
    length, width, height = config.length, config.width, config.wall_height
    floor = physics.add_plane(half_size=(length / 2 + 0.5, width / 2 + 0.5), rgba=FLOOR, center=(length / 2, 0.0))
    walls, doors = [], []
    for side in (-1, 1):
        y = side * (width / 2 + THICKNESS / 2)
        walls.append(_box(physics, (length / 2, THICKNESS / 2, height / 2), (length / 2, y, height / 2), WALL))
    for x in (-THICKNESS / 2, length + THICKNESS / 2):
        walls.append(_box(physics, (THICKNESS / 2, width / 2 + THICKNESS, height / 2), (x, 0.0, height / 2), WALL))
    offset = 0.0
    for side in (-1, 1):
        x = config.door_spacing / 2 + offset
        while x < length - config.door_width:
            y = side * (width / 2 - 0.005)
            doors.append(_box(physics, (config.door_width / 2, 0.01, 1.05), (x, y, 1.05), DOOR, collides=False))
            x += config.door_spacing
        offset = config.door_spacing / 2  # stagger the doors of the two walls
    return Hallway(floor, walls, doors)
