"""The scripted home robot labelling another driver's run (DAgger): its advice on what it sees, its memory
following what was done rather than what it advised."""

from types import SimpleNamespace

import numpy as np

from policies.scripted.home import HomeBaseline
from twin.policy.core import Observation
from twin.scenarios.home import observation as o
from twin.scenarios.home.actions import CONTINUE, K, index
from twin.scenarios.user_behaviour import ROOMS, Intent

KITCHEN = ROOMS.index("kitchen")


def _seen(tick: int, room: int, request: tuple[int, int] | None, running: str = "none") -> Observation:
    """What the robot sees: in `room`, hands empty, `running` under way, the person asking `request`
    (intent, target) or silent."""
    v = np.zeros(o.SIZE)
    v[o.ROOM.start + room] = 1.0
    v[o.HOLDING.start] = 1.0
    v[o.ACTION.start + K[running]] = 1.0
    if request is None:
        v[o.SEMANTIC_MISSING] = 1.0
    else:
        intent, target = request
        v[o.SEMANTIC.start + o.EMBEDDING_INTENTS.start + intent] = 1.0
        v[o.SEMANTIC.start + o.EMBEDDING_TARGETS.start + target] = 1.0
    return Observation(tick, v, np.zeros(0), np.zeros(0))


def _robot() -> HomeBaseline:
    return HomeBaseline(SimpleNamespace(control_step=0.1, decision_period=1.0))


def _elsewhere(robot: HomeBaseline) -> int:
    return next(r for r in range(len(ROOMS)) if r not in (KITCHEN, robot.user_room))


GO_TO_KITCHEN = (int(Intent.NAVIGATION_INSTRUCTION), KITCHEN)


def test_its_own_advice_carried_out_finishes_the_request():
    robot = _robot()
    room = _elsewhere(robot)
    decisions = []
    for seen in (_seen(0, room, GO_TO_KITCHEN), _seen(10, room, None, "navigate"), _seen(20, KITCHEN, None),
                 _seen(30, KITCHEN, GO_TO_KITCHEN)):
        decisions.append(robot.advise(seen))
        robot.carried_out(decisions[-1])
    # go, let it run on, and wait: heard again within 6 s of doing it is the sentence finishing, not a new ask
    assert decisions == [index("navigate", KITCHEN), CONTINUE, index("wait"), index("wait")]
    assert robot.request is None


def test_a_request_another_driver_did_not_carry_out_stays_asked():
    robot = _robot()
    room = _elsewhere(robot)
    assert robot.advise(_seen(0, room, GO_TO_KITCHEN)) == index("navigate", KITCHEN)
    robot.carried_out(index("wait"))  # the driver did something else
    assert robot.request == GO_TO_KITCHEN
    # the driver's action runs; the robot would not let it run on, it would turn to the request
    assert robot.advise(_seen(10, room, None, "wait")) == index("navigate", KITCHEN)
    robot.carried_out(index("navigate", KITCHEN))  # now it is done
    assert robot.request is None
    assert robot.advise(_seen(20, room, None, "navigate")) == CONTINUE
