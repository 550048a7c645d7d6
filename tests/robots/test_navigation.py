"""The home robot's navigation: plans between all rooms, pure pursuit that gets there."""

import math

import pytest

from twin.robots.mobile import integrate
from twin.robots.navigation import carrot, follow
from twin.scenarios.home.flat import HomeMap, OccupancyGrid

HOME = HomeMap()
GRID = OccupancyGrid(HOME)


@pytest.mark.parametrize("start", range(5))
def test_every_room_is_reachable_from_every_room(start):
    for goal in range(5):
        path = GRID.plan(HOME.service_points[start], HOME.service_points[goal])
        assert path is not None
        for a, b in zip(path[1:], path[2:]):  # the inner legs keep clear of walls and furniture
            assert GRID.line_free(a, b)


def test_rooms_and_points():
    assert [HOME.room_of(*p) for p in HOME.service_points] == [0, 1, 2, 3, 4]
    assert [HOME.room_of(*p) for p in HOME.approach] == [1, 4, 0, 3]
    assert math.dist(HOME.place_point, HOME.user) < 1.6


def test_carrot_lies_ahead_on_the_path():
    path = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)]
    assert carrot(path, (0.5, 0.1), 0.5) == pytest.approx((1.0, 0.0))
    assert carrot(path, (1.9, 0.0), 0.5) == pytest.approx((2.0, 0.4))
    assert carrot(path, (2.0, 1.9), 0.5) == pytest.approx((2.0, 2.0))


def test_pure_pursuit_arrives_without_leaving_the_free_space():
    path = GRID.plan(HOME.start[:2], HOME.service_points[4])
    pose = HOME.start
    for _ in range(1200):
        v, w, arrived = follow(path, pose, 0.5)
        if arrived:
            break
        pose = integrate(pose, v, w, 0.1)
        x, y = pose[:2]
        assert not any(box.contains(x, y, margin=0.3) for box in HOME.obstacles())
    assert arrived
