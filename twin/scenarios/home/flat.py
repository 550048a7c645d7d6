"""A small flat: five rooms, doors, furniture, four objects, where the person is, a map to plan on.

All geometry in metres, world frame, z up; the flat spans x 0-10 and y 0-8.
HomeMap is plain geometry, used by the physics twin to build the world and
by the robot's navigation to plan on an occupancy grid. The rooms, objects
and the objects' home rooms are the FMU's (twin.scenarios.user_behaviour
ROOMS, OBJECTS, OBJECT_ROOMS), in the same order.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Box:
    x0: float
    y0: float
    x1: float
    y1: float
    height: float
    rgba: tuple = (0.6, 0.5, 0.4, 1.0)

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        return self.x0 - margin <= x <= self.x1 + margin and self.y0 - margin <= y <= self.y1 + margin


WALL_RGBA = (0.9, 0.88, 0.84, 1.0)
_T = 0.05  # half a wall's thickness


def _wall(x0, y0, x1, y1, gaps=()) -> list[Box]:
    """An axis-aligned wall from (x0, y0) to (x1, y1) with door gaps (start, end) along it."""
    horizontal = y0 == y1
    start, end = (x0, x1) if horizontal else (y0, y1)
    pieces, at = [], start
    for gap_start, gap_end in sorted(gaps) + [(end, end)]:
        if gap_start > at:
            if horizontal:
                pieces.append(Box(at, y0 - _T, gap_start, y0 + _T, 2.4, WALL_RGBA))
            else:
                pieces.append(Box(x0 - _T, at, x0 + _T, gap_start, 2.4, WALL_RGBA))
        at = gap_end
    return pieces


@dataclass
class HomeMap:
    """The flat. Rooms are rectangles; objects sit on furniture at `spots` and are picked from `approach`."""

    rooms: tuple = ((0, 0, 5, 4), (5, 0, 10, 4), (0, 4, 4, 8), (4, 4, 6.5, 8), (6.5, 4, 10, 8))
    # where the robot goes when told to go to a room
    service_points: tuple = ((2.9, 1.45), (7.8, 3.2), (2.8, 5.5), (5.2, 5.3), (7.8, 5.6))
    spots: tuple = ((8.75, 1.5, 0.95), (9.1, 7.0, 0.8), (1.8, 2.35, 0.5), (4.55, 7.35, 0.95))
    approach: tuple = ((8.05, 1.5), (9.1, 6.3), (1.8, 3.15), (4.55, 6.65))
    walls: list = field(default_factory=lambda: (
        _wall(0, 0, 10, 0) + _wall(0, 8, 10, 8) + _wall(0, 0, 0, 8) + _wall(10, 0, 10, 8)
        + _wall(5, 0, 5, 4, gaps=[(1.4, 2.6)])
        + _wall(0, 4, 10, 4, gaps=[(1.4, 2.6), (5.3, 6.45), (7.9, 9.1)])
        + _wall(4, 4, 4, 8) + _wall(6.5, 4, 6.5, 8)))
    furniture: list = field(default_factory=lambda: [
        Box(0.3, 0.15, 2.6, 0.85, 0.8, (0.35, 0.45, 0.7, 1.0)),     # sofa
        Box(1.2, 2.0, 2.4, 2.7, 0.45, (0.55, 0.4, 0.25, 1.0)),      # coffee table
        Box(8.6, 0.15, 9.85, 3.0, 0.9, (0.8, 0.8, 0.78, 1.0)),      # kitchen counter
        Box(6.0, 1.2, 7.0, 2.2, 0.75, (0.6, 0.45, 0.3, 1.0)),       # kitchen table
        Box(0.15, 5.6, 2.1, 7.85, 0.5, (0.75, 0.7, 0.85, 1.0)),     # bed
        Box(3.0, 7.25, 3.9, 7.85, 1.9, (0.5, 0.35, 0.25, 1.0)),     # wardrobe
        Box(4.1, 7.45, 5.0, 7.9, 0.9, (0.85, 0.85, 0.9, 1.0)),      # bathroom cabinet
        Box(5.5, 6.1, 6.4, 7.9, 0.55, (0.95, 0.95, 0.97, 1.0)),     # bathtub
        Box(8.5, 7.15, 9.85, 7.85, 0.75, (0.55, 0.42, 0.3, 1.0)),   # desk
        Box(6.6, 7.5, 7.6, 7.9, 1.8, (0.5, 0.4, 0.3, 1.0)),         # shelf
    ])
    user: tuple = (1.5, 1.25)
    place_point: tuple = (2.9, 1.45)  # where the robot stands to hand things to the person
    start: tuple = (3.5, 2.6, 0.0)

    def room_of(self, x: float, y: float) -> int:
        for i, (x0, y0, x1, y1) in enumerate(self.rooms):
            if x0 <= x < x1 and y0 <= y < y1:
                return i
        return -1

    def obstacles(self) -> list[Box]:
        """Everything the robot must keep clear of, the person included."""
        x, y = self.user
        return self.walls + self.furniture + [Box(x - 0.25, y - 0.25, x + 0.25, y + 0.25, 1.7)]


class OccupancyGrid:
    """The map rasterised at `resolution`, obstacles grown by `inflation` (the robot's radius and a margin)."""

    def __init__(self, home: HomeMap, resolution: float = 0.1, inflation: float = 0.42) -> None:
        self.resolution = resolution
        self.width, self.height = int(round(10 / resolution)), int(round(8 / resolution))
        xs = (np.arange(self.width) + 0.5) * resolution
        ys = (np.arange(self.height) + 0.5) * resolution
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        blocked = np.zeros((self.width, self.height), dtype=bool)
        for box in home.obstacles():
            blocked |= (gx >= box.x0 - inflation) & (gx <= box.x1 + inflation) & \
                       (gy >= box.y0 - inflation) & (gy <= box.y1 + inflation)
        self.blocked = blocked

    def cell(self, x: float, y: float) -> tuple[int, int]:
        return (min(self.width - 1, max(0, int(x / self.resolution))),
                min(self.height - 1, max(0, int(y / self.resolution))))

    def centre(self, cell) -> tuple[float, float]:
        return ((cell[0] + 0.5) * self.resolution, (cell[1] + 0.5) * self.resolution)

    def free(self, cell) -> bool:
        return not self.blocked[cell]

    def line_free(self, a, b) -> bool:
        steps = int(max(abs(b[0] - a[0]), abs(b[1] - a[1])) / (self.resolution / 2)) + 1
        for t in np.linspace(0.0, 1.0, steps + 1):
            if not self.free(self.cell(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))):
                return False
        return True

    def plan(self, start, goal) -> list[tuple[float, float]] | None:
        """A* over free cells (8-connected), shortcut where the line of sight is free; None when unreachable."""
        source, target = self._nearest_free(self.cell(*start)), self._nearest_free(self.cell(*goal))
        if source is None or target is None:
            return None
        frontier = [(0.0, 0.0, source)]
        came = {source: None}
        cost = {source: 0.0}
        while frontier:
            _, g, current = heapq.heappop(frontier)
            if current == target:
                break
            if g > cost[current]:
                continue
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    nxt = (current[0] + dx, current[1] + dy)
                    if (dx or dy) and 0 <= nxt[0] < self.width and 0 <= nxt[1] < self.height and self.free(nxt):
                        step = math.hypot(dx, dy)
                        if g + step < cost.get(nxt, math.inf):
                            cost[nxt] = g + step
                            came[nxt] = current
                            heapq.heappush(frontier, (g + step + math.dist(nxt, target), g + step, nxt))
        if target not in came:
            return None
        cells, at = [], target
        while at is not None:
            cells.append(at)
            at = came[at]
        points = [tuple(start)] + [self.centre(c) for c in reversed(cells[:-1])] + [tuple(goal)]
        path = [points[0]]
        i = 0
        while i < len(points) - 1:  # keep the farthest point still in line of sight
            j = len(points) - 1
            while j > i + 1 and not self.line_free(points[i], points[j]):
                j -= 1
            path.append(points[j])
            i = j
        return path

    def _nearest_free(self, cell):
        if self.free(cell):
            return cell
        best = None
        for radius in range(1, 8):
            for dx in range(-radius, radius + 1):
                for dy in range(-radius, radius + 1):
                    c = (cell[0] + dx, cell[1] + dy)
                    if 0 <= c[0] < self.width and 0 <= c[1] < self.height and self.free(c):
                        d = math.hypot(dx, dy)
                        if best is None or d < best[0]:
                            best = (d, c)
            if best:
                return best[1]
        return None
