#include <math.h>
#include <stdio.h>

#include "model.h"

const Variable MODEL_VARIABLES[] = {
    VAR_REAL(0, "mass", CAUSALITY_PARAMETER, mass),
    VAR_REAL(1, "stiffness", CAUSALITY_PARAMETER, stiffness),
    VAR_REAL(2, "damping", CAUSALITY_PARAMETER, damping),
    VAR_REAL(3, "x0", CAUSALITY_PARAMETER, x0),
    VAR_REAL(4, "v0", CAUSALITY_PARAMETER, v0),
    VAR_REAL(5, "max_substep", CAUSALITY_PARAMETER, max_substep),
    VAR_REAL(6, "force", CAUSALITY_INPUT, force),
    VAR_REAL(7, "x", CAUSALITY_OUTPUT, x),
    VAR_REAL(8, "v", CAUSALITY_OUTPUT, v),
    VAR_REAL(9, "a", CAUSALITY_OUTPUT, a),
    VAR_INTEGER(10, "substeps", CAUSALITY_OUTPUT, substeps),
};

const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_defaults(ModelData *m) {
    m->mass = 1.0;
    m->stiffness = 4.0 * 3.141592653589793 * 3.141592653589793; /* 1 Hz undamped */
    m->damping = 0.5;
    m->x0 = 1.0;
    m->v0 = 0.0;
    m->max_substep = 1e-3;
    m->force = 0.0;
    m->x = m->v = m->a = 0.0;
    m->substeps = 0;
}

static double acceleration(const ModelData *m, double x, double v) { return (m->force - m->damping * v - m->stiffness * x) / m->mass; }

fmi2Status model_initialize(ModelData *m, char *message) {
    if (!(m->mass > 0.0) || m->stiffness < 0.0 || m->damping < 0.0 || !(m->max_substep > 0.0)) {
        snprintf(message, MODEL_MESSAGE_SIZE, "mass and max_substep must be positive, stiffness and damping not negative");
        return fmi2Error;
    }
    m->x = m->x0;
    m->v = m->v0;
    m->a = acceleration(m, m->x, m->v);
    m->substeps = 0;
    return fmi2OK;
}

/* Classical fourth-order Runge-Kutta on (x, v) with the input force held. */
fmi2Status model_do_step(ModelData *m, double time, double h, char *message) {
    int n = (int)ceil(h / m->max_substep - 1e-9), i;
    double dt;
    (void)time;
    (void)message;
    if (n < 1) n = 1;
    dt = h / n;
    for (i = 0; i < n; i++) {
        double x = m->x, v = m->v;
        double k1x = v, k1v = acceleration(m, x, v);
        double k2x = v + 0.5 * dt * k1v, k2v = acceleration(m, x + 0.5 * dt * k1x, v + 0.5 * dt * k1v);
        double k3x = v + 0.5 * dt * k2v, k3v = acceleration(m, x + 0.5 * dt * k2x, v + 0.5 * dt * k2v);
        double k4x = v + dt * k3v, k4v = acceleration(m, x + dt * k3x, v + dt * k3v);
        m->x = x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        m->v = v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    m->a = acceleration(m, m->x, m->v);
    m->substeps += n;
    return fmi2OK;
}
