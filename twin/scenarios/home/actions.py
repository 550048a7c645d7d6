"""The home robot's discrete actions: speech acts, gestures, navigation, manipulation, waiting.

Each action is (kind, argument); kinds are the FMU's ActionKind numbers.
An action runs until it finishes: speech and gestures take their time to
say or do, a drive until it arrives, a pick or a place until the object is
in or out of the gripper. In an interruptible run (HomeConfig.decision_period
> 0) the policy is asked again while an action runs and may answer CONTINUE,
one more decision after the 21 actions, to let it run on.
"""

from __future__ import annotations

from twin.scenarios.user_behaviour import ACTION_KINDS as KINDS
from twin.scenarios.user_behaviour import OBJECT_ROOMS, OBJECTS, ROOMS, TOPICS

K = {name: i for i, name in enumerate(KINDS)}

ACTIONS: tuple[tuple[int, int], ...] = (
    (K["wait"], -1),
    *((K["answer"], t) for t in range(len(TOPICS))),
    (K["acknowledge"], -1), (K["clarify"], -1), (K["chat"], -1),
    (K["nod"], -1), (K["wave"], -1), (K["point"], -1),
    *((K["navigate"], r) for r in range(len(ROOMS))),
    *((K["pick"], o) for o in range(len(OBJECTS))),
    (K["place"], -1),
)
CONTINUE = len(ACTIONS)  # interruptible runs only: let the running action run on
DURATION_S = {K["wait"]: 1.0, K["answer"]: 2.0, K["acknowledge"]: 1.0, K["clarify"]: 2.0, K["chat"]: 2.0,
              K["nod"]: 1.0, K["wave"]: 1.0, K["point"]: 1.0}


def name(action: int) -> str:
    if action == CONTINUE:
        return "continue"
    kind, arg = ACTIONS[action]
    label = {K["answer"]: TOPICS, K["navigate"]: ROOMS, K["pick"]: OBJECTS}.get(kind)
    return f"{KINDS[kind]}({label[arg]})" if label else KINDS[kind]


def index(kind: str, arg: int = -1) -> int:
    return ACTIONS.index((K[kind], arg))


def serves(intent: int, target: int | None, kind: int, arg: int, user_room: int) -> bool:
    """Whether starting action (kind, arg) is a first step towards the request (intent, target), in the
    FMU's intent order: driving to the room named (navigation); driving to the person or answering the
    topic (information); driving to the object's room or picking the object (delivery). How the
    intent-change latency is judged: from the change until the robot turns to the new request, as the
    study's response delay, not until it reaches the action that completes it. target None (a user model
    that does not say it): any room, topic or object."""
    def at(wanted) -> bool:
        return target is None or arg == wanted

    if intent == 0:
        return kind == K["navigate"] and at(target)
    if intent == 1:
        return (kind == K["navigate"] and arg == user_room) or (kind == K["answer"] and at(target))
    return (kind == K["navigate"] and (target is None or arg == OBJECT_ROOMS[target])) or \
        (kind == K["pick"] and at(target))
