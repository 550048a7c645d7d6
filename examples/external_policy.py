"""An external reaching policy that talks to a twin with nothing but zenoh and Python's standard library.

    twin run reaching --policy external        # in one terminal
    python examples/external_policy.py         # in another

It answers the twin's participant protocol (docs/protocol.md) as participant
"policy": for every step query it reads the observation and joint state and
replies with four joint torques. The controller is a task-space PD with
gravity compensation written out by hand for the study's arm: shoulder and
elbow each turn about x and then y; segments 0.32 m long along z.

Usage: external_policy.py [--endpoint tcp/127.0.0.1:7447] [--twin-id 0]
"""

import argparse
import json
import math
import queue
import sys

import zenoh

L1 = L2 = 0.32  # segment lengths, m
MASSES = ((0.5, 0.5), (0.4, 0.5), (0.1, 1.0))  # (mass kg, position along its segment as a fraction)
LIMITS = (12.0, 12.0, 8.0, 8.0)  # N.m
REST = (0.0, 0.0, 0.36)  # centre of the four targets, relative to the shoulder
KP, KD = 120.0, 10.0


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return ((1, 0, 0), (0, c, -s), (0, s, c))


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return ((c, 0, s), (0, 1, 0), (-s, 0, c))


def mul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def apply(m, v):
    return tuple(sum(m[i][k] * v[k] for k in range(3)) for i in range(3))


def points(q):
    """Positions (relative to the shoulder) of the upper arm's and forearm's centres of mass and of the hand."""
    upper = mul(rot_x(q[0]), rot_y(q[1]))
    fore = mul(upper, mul(rot_x(q[2]), rot_y(q[3])))
    elbow = apply(upper, (0, 0, L1))
    at = lambda frac: tuple(e + f for e, f in zip(elbow, apply(fore, (0, 0, frac * L2))))
    return apply(upper, (0, 0, L1 / 2)), at(0.5), at(1.0)


def jacobians(q, eps=1e-6):
    """Numerical Jacobians (3 x 4) of the three points."""
    base = points(q)
    columns = []
    for j in range(4):
        shifted = list(q)
        shifted[j] += eps
        columns.append([tuple((a - b) / eps for a, b in zip(p1, p0)) for p1, p0 in zip(points(shifted), base)])
    return base, [[[columns[j][k][i] for j in range(4)] for i in range(3)] for k in range(3)]


def torques(observation, q, qd):
    present = observation[32] > 0.5
    goal = observation[29:32] if present else REST
    (_, _, hand), (j_upper, j_fore, j_hand) = jacobians(q)
    velocity = [sum(j_hand[i][j] * qd[j] for j in range(4)) for i in range(3)]
    force = [KP * (goal[i] - hand[i]) - KD * velocity[i] for i in range(3)]
    tau = [sum(j_hand[i][j] * force[i] for i in range(3)) for j in range(4)]
    for jac, (mass, _) in zip((j_upper, j_fore, j_hand), MASSES):  # hold up each mass against gravity
        for j in range(4):
            tau[j] += jac[2][j] * mass * 9.81
    return [max(-limit, min(limit, t - 0.1 * v)) for t, v, limit in zip(tau, qd, LIMITS)]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--endpoint", default="tcp/127.0.0.1:7447")
    parser.add_argument("--twin-id", default="0")
    args = parser.parse_args()

    config = zenoh.Config()
    config.insert_json5("mode", '"peer"')
    config.insert_json5("connect/endpoints", json.dumps([args.endpoint]))
    config.insert_json5("listen/endpoints", "[]")
    config.insert_json5("scouting/multicast/enabled", "false")
    prefix = f"twin/{args.twin_id}/participant/policy"
    queries = queue.Queue()
    with zenoh.open(config) as session:
        queryable = session.declare_queryable(prefix + "/*", queries.put)
        token = session.liveliness().declare_token(prefix + "/alive")
        steps = 0
        while True:
            try:
                query = queries.get(timeout=30.0)
            except queue.Empty:
                print("no query for 30 s; is the twin running?", file=sys.stderr)
                return 1
            with query:
                operation = str(query.key_expr).rsplit("/", 1)[-1]
                message = json.loads(query.payload.to_bytes())
                if operation == "step":
                    inputs = message["inputs"]
                    tau = torques(inputs["observation"], inputs["joint_position"], inputs["joint_velocity"])
                    reply = {"v": 1, "type": "outputs", "tick": message["tick"] + 1, "outputs": {"torque": tau}}
                    steps += 1
                elif operation == "init":
                    reply = {"v": 1, "type": "outputs", "tick": 0, "outputs": {}}
                else:  # terminate
                    reply = {"v": 1, "type": "report", "report": {"steps": steps}}
                query.reply(query.key_expr, json.dumps(reply), encoding=zenoh.Encoding.APPLICATION_JSON)
            if operation == "terminate":
                print(f"episode over after {steps} steps")
                token.undeclare()
                queryable.undeclare()
                return 0


if __name__ == "__main__":
    sys.exit(main())
