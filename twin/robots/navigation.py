"""Driving a differential-drive robot along a planned path: pure pursuit of a carrot on the path,
turning in place first when the path lies well to the side."""

from __future__ import annotations

import math


def _closest(path, position) -> tuple[int, float]:
    """Segment index and parameter of the point of the polyline closest to position."""
    best = (math.inf, 0, 0.0)
    for i in range(len(path) - 1):
        (ax, ay), (bx, by) = path[i], path[i + 1]
        dx, dy = bx - ax, by - ay
        length2 = dx * dx + dy * dy
        t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((position[0] - ax) * dx + (position[1] - ay) * dy) / length2))
        d = math.dist(position, (ax + t * dx, ay + t * dy))
        if d < best[0]:
            best = (d, i, t)
    return best[1], best[2]


def carrot(path, position, lookahead: float) -> tuple[float, float]:
    """The point `lookahead` further along the path than the robot's projection onto it."""
    if len(path) == 1:
        return path[0]
    i, t = _closest(path, position)
    (ax, ay), (bx, by) = path[i], path[i + 1]
    at = (ax + t * (bx - ax), ay + t * (by - ay))
    left = lookahead
    while True:
        end = path[i + 1]
        step = math.dist(at, end)
        if step >= left:
            f = left / step
            return (at[0] + f * (end[0] - at[0]), at[1] + f * (end[1] - at[1]))
        left -= step
        i += 1
        if i >= len(path) - 1:
            return path[-1]
        at = end


def follow(path: list[tuple[float, float]], pose, speed: float, lookahead: float = 0.35,
           arrive: float = 0.12) -> tuple[float, float, bool]:
    """(forward speed, turn rate, arrived) to follow `path` from `pose` (x, y, yaw)."""
    x, y, yaw = pose
    remaining = math.dist((x, y), path[-1])
    if remaining < arrive:
        return 0.0, 0.0, True
    target = carrot(path, (x, y), lookahead)
    heading = math.atan2(target[1] - y, target[0] - x)
    error = math.atan2(math.sin(heading - yaw), math.cos(heading - yaw))
    if abs(error) > math.radians(40):  # face the path first
        return 0.0, math.copysign(min(1.5, 2.0 * abs(error)), error), False
    v = speed * min(1.0, remaining / 0.6) * math.cos(error)
    distance = max(math.dist((x, y), target), 1e-6)
    return v, 2.0 * v * math.sin(error) / distance + 0.8 * error, False
