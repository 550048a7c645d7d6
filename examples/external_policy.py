"""An external policy that talks to a twin with nothing but zenoh and Python's standard library.

    twin run reaching --policy external        # in one terminal (or hallway, or home)
    python examples/external_policy.py         # in another: joins with the configuration the twin wrote

It answers the twin's participant protocol (docs/protocol.md) as participant
"policy"; the init query says which scenario it is in. For every step query
it reads the inputs and replies with a decision:

    reaching   four joint torques from a task-space PD with gravity compensation, written out by
               hand for the study's arm (shoulder and elbow each turn about x and then y; segments
               0.32 m long along z)
    hallway    a sound and a motion: go; when the path is blocked, stop and ask for assistance
               every 4 s; thank the person once it clears
    home       an action: do what the person's last understood request asks (the semantic input's
               largest intent axis and target slot), from the action names the init query lists

The twin admits only peers with its run's credentials; it writes them, with its endpoint, into a Zenoh
configuration only you can read (the path it prints; ~/.cache/twin/twins/0/zenoh-client.json5 unless
--client-config says otherwise), and this client opens its session from that file. Every reply names
the run its query came from ("run").

Usage: external_policy.py [--zenoh-config FILE] [--endpoint tcp/127.0.0.1:7447] [--twin-id 0] [--trace FILE]

--trace FILE writes every query the client gets and every reply it sends as JSON lines
({"key": ..., "message": ...}), to compare with the schemas (twin protocol schema).
"""

import argparse
import json
import math
import os
import queue
import sys
import time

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

    def at(frac):
        return tuple(e + f for e, f in zip(elbow, apply(fore, (0, 0, frac * L2))))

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


def hallway(observation, state):
    """(sound, motion) names; observation[500] is blocked_path, [507] speaking (docs/protocol.md)."""
    blocked, speaking = observation[500] > 0.5, observation[507] > 0.5
    if blocked:
        state["blocked"] = state.get("blocked", 0) + 1
        asking = state["blocked"] % 40 == 10 and not speaking  # every 4 s at 10 steps/s
        return ("request_assistance" if asking else "no_sound"), "stop"
    was_blocked, state["blocked"] = state.get("blocked", 0) >= 10, 0
    return ("thankyou-bye" if was_blocked else "no_sound"), "go"


HOME_ROOMS = ("living_room", "kitchen", "bedroom", "bathroom", "study")
HOME_TOPICS = ("weather", "schedule", "medication", "news")
HOME_OBJECTS = {"cup": "kitchen", "book": "study", "remote": "living_room", "medicine": "bathroom"}  # where each is
USER_ROOM = "living_room"


def home(observation, state):
    """An action name; the observation's layout is in docs/protocol.md."""
    argmax = lambda values: max(range(len(values)), key=values.__getitem__)  # noqa: E731
    if observation[13] < 0.5:  # the person said something we understood
        embedding = observation[14:23]
        intent = argmax(embedding[:3])
        if embedding[intent] > 0.5:
            state["request"] = (intent, argmax(embedding[3:8]))
    room = HOME_ROOMS[argmax(observation[29:34])]
    holding = argmax(observation[34:39]) - 1
    request = state.get("request")
    if request is None:
        return "wait"
    intent, target = request

    def done(action):  # the request's last action: forget it
        del state["request"]
        return action

    if intent == 0:  # navigation instruction
        return done(f"navigate({HOME_ROOMS[target]})") if target < len(HOME_ROOMS) else done("clarify")
    if target >= 4:  # no such topic or object
        return done("clarify")
    if intent == 1:  # information request: answered face to face
        return done(f"answer({HOME_TOPICS[target]})") if room == USER_ROOM else f"navigate({USER_ROOM})"
    wanted = list(HOME_OBJECTS)[target]  # action request: fetch it
    if holding == target:
        return done("place") if room == USER_ROOM else f"navigate({USER_ROOM})"
    if holding >= 0:
        return "place" if room == USER_ROOM else f"navigate({USER_ROOM})"
    return f"pick({wanted})" if room == HOME_OBJECTS[wanted] else f"navigate({HOME_OBJECTS[wanted]})"


def decide(scenario, description, inputs, state):
    """The step's outputs."""
    if scenario == "reaching":
        return {"torque": torques(inputs["observation"], inputs["joint_position"], inputs["joint_velocity"])}
    if scenario == "hallway":
        sound, motion = hallway(inputs["observation"], state)
        return {"sound": description["sounds"].index(sound), "motion": description["motions"].index(motion)}
    if scenario == "home":
        return {"action": description["actions"].index(home(inputs["observation"], state))}
    raise ValueError(f"this client has no policy for scenario {scenario!r}")


def main():
    parser = argparse.ArgumentParser()
    cache = os.environ.get("TWIN_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "twin")
    parser.add_argument("--zenoh-config", default=os.path.join(cache, "twins", "0", "zenoh-client.json5"),
                        help="the Zenoh configuration the twin wrote for its client (where to connect, and the "
                             "run's credentials); `twin run ... --policy external` prints its path")
    parser.add_argument("--endpoint", default=None, help="connect here instead of where the configuration says")
    parser.add_argument("--twin-id", default="0")
    parser.add_argument("--trace", default=None, help="write every query and reply here, one JSON per line")
    args = parser.parse_args()
    trace = open(args.trace, "w") if args.trace else None

    for _ in range(300):  # the twin writes the configuration once it listens; give it 30 s
        if os.path.exists(args.zenoh_config):
            break
        time.sleep(0.1)
    config = zenoh.Config.from_file(args.zenoh_config)
    if args.endpoint:
        config.insert_json5("connect/endpoints", json.dumps([args.endpoint]))
    config.insert_json5("listen/endpoints", "[]")
    prefix = f"twin/{args.twin_id}/participant/policy"
    queries = queue.Queue()
    with zenoh.open(config) as session:
        queryable = session.declare_queryable(prefix + "/*", queries.put)
        token = session.liveliness().declare_token(prefix + "/alive")
        steps, description, state, run = 0, {}, {}, None
        while True:
            try:
                query = queries.get(timeout=30.0)
            except queue.Empty:
                print("no query for 30 s; is the twin running?", file=sys.stderr)
                return 1
            with query:
                operation = str(query.key_expr).rsplit("/", 1)[-1]
                try:
                    message = json.loads(query.payload.to_bytes())
                    if trace:
                        trace.write(json.dumps({"key": str(query.key_expr), "message": message}) + "\n")
                    if operation == "step":
                        outputs = decide(description["scenario"], description, message["inputs"], state)
                        reply = {"v": 1, "type": "outputs", "run": run, "tick": message["tick"] + 1,
                                 "outputs": outputs}
                        steps += 1
                    elif operation == "init":
                        description, run = message["spec"]["config"], message["run"]  # every reply names the run
                        reply = {"v": 1, "type": "outputs", "run": run, "tick": 0, "outputs": {}}
                    else:  # terminate
                        reply = {"v": 1, "type": "report", "run": run, "report": {"steps": steps}}
                except (ValueError, KeyError, TypeError, IndexError) as error:  # a query it cannot serve: say so
                    error = {"v": 1, "type": "error", "run": run, "message": f"{operation}: {error!r}"}
                    query.reply_err(json.dumps(error), encoding=zenoh.Encoding.APPLICATION_JSON)
                    continue
                query.reply(query.key_expr, json.dumps(reply), encoding=zenoh.Encoding.APPLICATION_JSON)
                if trace:
                    trace.write(json.dumps({"key": str(query.key_expr), "reply": reply}) + "\n")
            if operation == "terminate":
                if trace:
                    trace.close()
                print(f"episode over after {steps} decisions")
                token.undeclare()
                queryable.undeclare()
                return 0


if __name__ == "__main__":
    sys.exit(main())
