/* The twin's external policy for the reaching scenario, in C, written from docs/protocol.md.
 *
 *     twin run reaching --policy external          # in one terminal
 *     build/reaching_client                        # in another: joins with the configuration the twin wrote
 *
 * Usage: reaching_client [--twin-id ID] [--wait SECONDS] [CONFIG]
 *
 * CONFIG is the Zenoh client configuration the twin writes (endpoint and the run's user and password):
 * the argument, else $TWIN_CLIENT_CONFIG, else <cache>/twins/ID/zenoh-client.json5 where <cache> is
 * $TWIN_CACHE_DIR, else $XDG_CACHE_HOME/twin, else ~/.cache/twin. It waits up to --wait seconds (30) for the file, since the twin writes
 * it only once it listens. As participant "policy" it answers every step with four joint torques: a
 * task-space PD on the hand with gravity compensation, as examples/external_policy.py computes them.
 * participant.c does the protocol; exit codes: 0 after terminate, 1 an error (one line on stderr: no
 * configuration, bad JSON, a twin that refuses the credentials), 2 a usage mistake.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "participant.h"

static const double L1 = 0.32, L2 = 0.32;                          /* segment lengths, m */
static const double MASSES[3] = {0.5, 0.4, 0.1};                   /* upper arm, forearm, hand, kg */
static const double FRACTIONS[3] = {0.5, 0.5, 1.0};                /* where along its segment */
static const double REST[3] = {0.0, 0.0, 0.36};                    /* centre of the targets */
static const double KP = 120.0, KD = 10.0;

typedef double mat3[3][3];

static void rot_x(double a, mat3 m) {
    double c = cos(a), s = sin(a);
    mat3 r = {{1, 0, 0}, {0, c, -s}, {0, s, c}};
    memcpy(m, r, sizeof r);
}

static void rot_y(double a, mat3 m) {
    double c = cos(a), s = sin(a);
    mat3 r = {{c, 0, s}, {0, 1, 0}, {-s, 0, c}};
    memcpy(m, r, sizeof r);
}

static void mul(mat3 a, mat3 b, mat3 out) {
    mat3 m;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) m[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    memcpy(out, m, sizeof m);
}

/* Where the upper arm's and forearm's centres of mass and the hand are, relative to the shoulder: shoulder
 * and elbow each turn about x and then y; segments along z (docs/robots.md). */
static void points(const double q[4], double p[3][3]) {
    mat3 upper, fore, a, b;
    rot_x(q[0], a);
    rot_y(q[1], b);
    mul(a, b, upper);
    rot_x(q[2], a);
    rot_y(q[3], b);
    mul(a, b, fore);
    mul(upper, fore, fore);
    for (int i = 0; i < 3; i++) {
        double elbow = upper[i][2] * L1;
        p[0][i] = upper[i][2] * L1 * FRACTIONS[0];
        p[1][i] = elbow + fore[i][2] * L2 * FRACTIONS[1];
        p[2][i] = elbow + fore[i][2] * L2 * FRACTIONS[2];
    }
}

static void torques(const double *observation, const double q[4], const double qd[4], const double limits[4],
                    double tau[4]) {
    double base[3][3], shifted[3][3], jac[3][3][4]; /* jac[point][axis][joint], numerically */
    points(q, base);
    for (int j = 0; j < 4; j++) {
        double qq[4] = {q[0], q[1], q[2], q[3]};
        qq[j] += 1e-6;
        points(qq, shifted);
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++) jac[k][i][j] = (shifted[k][i] - base[k][i]) / 1e-6;
    }
    int present = observation[32] > 0.5;
    double force[3];
    for (int i = 0; i < 3; i++) {
        double goal = present ? observation[29 + i] : REST[i], velocity = 0;
        for (int j = 0; j < 4; j++) velocity += jac[2][i][j] * qd[j];
        force[i] = KP * (goal - base[2][i]) - KD * velocity;
    }
    for (int j = 0; j < 4; j++) {
        double t = 0;
        for (int i = 0; i < 3; i++) t += jac[2][i][j] * force[i];
        for (int k = 0; k < 3; k++) t += jac[k][2][j] * MASSES[k] * 9.81; /* hold each mass up */
        t -= 0.1 * qd[j];
        tau[j] = t > limits[j] ? limits[j] : t < -limits[j] ? -limits[j] : t;
    }
}

static double torque_limits[4] = {12, 12, 8, 8}; /* the drivers' limits, N.m, unless init says otherwise */

static int init(const json *config, char *why, size_t why_size) {
    const json *given = json_get(config, "torque_limits");
    int ok = 1;
    double l[4];
    for (size_t j = 0; j < 4; j++) l[j] = json_number_at(given, j, &ok);
    if (given && !ok) {
        snprintf(why, why_size, "torque_limits is not four numbers");
        return -1;
    }
    if (ok) memcpy(torque_limits, l, sizeof l);
    return 0;
}

static int step(const double *observation, const json *inputs, json_out *out, char *why, size_t why_size) {
    double q[4], qd[4], tau[4];
    int ok = 1;
    for (size_t j = 0; j < 4; j++) {
        q[j] = json_number_at(json_get(inputs, "joint_position"), j, &ok);
        qd[j] = json_number_at(json_get(inputs, "joint_velocity"), j, &ok);
    }
    if (!ok) {
        snprintf(why, why_size, "joint_position and joint_velocity must be four numbers each");
        return -1;
    }
    torques(observation, q, qd, torque_limits, tau);
    json_out_raw(out, "{\"torque\":[");
    for (int j = 0; j < 4; j++) {
        if (j) json_out_raw(out, ",");
        json_out_number(out, tau[j]);
    }
    json_out_raw(out, "]}");
    return 0;
}

int main(int argc, char **argv) {
    const policy reaching = {.scenario = "reaching", .observation_size = 33, .init = init, .step = step};
    return participant_main(argc, argv, &reaching);
}
