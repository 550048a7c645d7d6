/* UserBehaviour's model: dispatch to the behaviour profile the `scenario` parameter names. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"
#include "variables.h"

/* A behaviour profile: how one scenario's people start and act for one step. */
typedef struct {
    Scenario scenario;
    int (*initialize)(ModelData *m, char *message);
    void (*step)(ModelData *m, int fresh_inputs);
} Profile;

static int reaching_init(ModelData *m, char *message) { return reaching_initialize(&m->reaching, message, MODEL_MESSAGE_SIZE); }
static void reaching_do(ModelData *m, int fresh) { reaching_step(&m->reaching, &m->rng, fresh); }

static int hallway_init(ModelData *m, char *message) {
    return hallway_initialize(&m->hallway, &m->rng, m->control_period, message, MODEL_MESSAGE_SIZE);
}
static void hallway_do(ModelData *m, int fresh) { hallway_step(&m->hallway, &m->rng, m->control_period, fresh); }

static int home_init(ModelData *m, char *message) {
    return home_initialize(&m->home, &m->rng, m->control_period, message, MODEL_MESSAGE_SIZE);
}
static void home_do(ModelData *m, int fresh) { home_step(&m->home, &m->rng, m->control_period, fresh); }

static const Profile PROFILES[] = {
    {SCENARIO_REACHING, reaching_init, reaching_do},
    {SCENARIO_HALLWAY, hallway_init, hallway_do},
    {SCENARIO_HOME, home_init, home_do},
};

static const Profile *profile_of(const ModelData *m) {
    size_t i;
    for (i = 0; i < sizeof PROFILES / sizeof PROFILES[0]; i++)
        if ((int)PROFILES[i].scenario == m->scenario) return &PROFILES[i];
    return NULL;
}

void model_set_defaults(ModelData *m) {
    memset(m, 0, sizeof *m);
    set_start_values(m);
}

fmi2Status model_initialize(ModelData *m, char *message) {
    const Profile *profile = profile_of(m);
    if (!profile) {
        snprintf(message, MODEL_MESSAGE_SIZE, "scenario %d is not a behaviour profile (1 reaching, 2 hallway, 3 home)",
                 m->scenario);
        return fmi2Error;
    }
    if (!(m->control_period > 0.0)) {
        snprintf(message, MODEL_MESSAGE_SIZE, "control_period must be positive, got %g", m->control_period);
        return fmi2Error;
    }
    if (m->seed < 0) {
        snprintf(message, MODEL_MESSAGE_SIZE, "seed must not be negative, got %d", m->seed);
        return fmi2Error;
    }
    /* The scenario is mixed in so that profiles sharing a seed draw unrelated streams. */
    rng_seed(&m->rng, ((uint64_t)(unsigned int)m->seed << 8) ^ (uint64_t)m->scenario);
    return profile->initialize(m, message) ? fmi2OK : fmi2Error;
}

fmi2Status model_do_step(ModelData *m, double time, double h, char *message) {
    const Profile *profile = profile_of(m);
    double ratio = h / m->control_period;
    long steps = lround(ratio), i;
    (void)time;
    if (steps < 1 || fabs(ratio - (double)steps) > 1e-9 * ratio) {
        snprintf(message, MODEL_MESSAGE_SIZE, "communication step %g s is not a whole number of control periods (%g s)", h,
                 m->control_period);
        return fmi2Error;
    }
    /* Inputs are held over the communication step: only the first behaviour
     * step sees them as new. */
    for (i = 0; i < steps; i++) profile->step(m, i == 0);
    return fmi2OK;
}
