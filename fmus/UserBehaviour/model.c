#include <math.h>
#include <stdio.h>

#include "model.h"

/* Value references are indices into this table and must match modelDescription.xml. */
const Variable MODEL_VARIABLES[] = {
    VAR_INTEGER(0, "scenario", CAUSALITY_PARAMETER, scenario),
    VAR_INTEGER(1, "seed", CAUSALITY_PARAMETER, seed),
    VAR_REAL(2, "control_period", CAUSALITY_PARAMETER, control_period),
    /* reaching parameters */
    VAR_INTEGER(3, "reaching.episode_steps", CAUSALITY_PARAMETER, reaching.p.episode_steps),
    VAR_INTEGER(4, "reaching.max_target_steps", CAUSALITY_PARAMETER, reaching.p.max_target_steps),
    VAR_INTEGER(5, "reaching.isi_steps", CAUSALITY_PARAMETER, reaching.p.isi_steps),
    VAR_REAL(6, "reaching.p_right", CAUSALITY_PARAMETER, reaching.p.p_right),
    VAR_REAL(7, "reaching.target_offset", CAUSALITY_PARAMETER, reaching.p.target_offset),
    VAR_REAL(8, "reaching.target_height", CAUSALITY_PARAMETER, reaching.p.target_height),
    VAR_REAL(9, "reaching.touch_reward", CAUSALITY_PARAMETER, reaching.p.touch_reward),
    VAR_REAL(10, "reaching.touch_decay", CAUSALITY_PARAMETER, reaching.p.touch_decay),
    VAR_REAL(11, "reaching.motion_penalty", CAUSALITY_PARAMETER, reaching.p.motion_penalty),
    /* reaching inputs */
    VAR_BOOLEAN(12, "reaching.touch", CAUSALITY_INPUT, reaching.in.touch),
    VAR_REAL(13, "reaching.hand_x", CAUSALITY_INPUT, reaching.in.hand[0]),
    VAR_REAL(14, "reaching.hand_y", CAUSALITY_INPUT, reaching.in.hand[1]),
    VAR_REAL(15, "reaching.hand_z", CAUSALITY_INPUT, reaching.in.hand[2]),
    /* reaching outputs */
    VAR_REAL(16, "reaching.target_x", CAUSALITY_OUTPUT, reaching.out.target[0]),
    VAR_REAL(17, "reaching.target_y", CAUSALITY_OUTPUT, reaching.out.target[1]),
    VAR_REAL(18, "reaching.target_z", CAUSALITY_OUTPUT, reaching.out.target[2]),
    VAR_BOOLEAN(19, "reaching.target_present", CAUSALITY_OUTPUT, reaching.out.target_present),
    VAR_INTEGER(20, "reaching.steps_since_onset", CAUSALITY_OUTPUT, reaching.out.steps_since_onset),
    VAR_BOOLEAN(21, "reaching.isi", CAUSALITY_OUTPUT, reaching.out.isi),
    VAR_BOOLEAN(22, "reaching.isi_end", CAUSALITY_OUTPUT, reaching.out.isi_end),
    VAR_REAL(23, "reaching.reward_touch", CAUSALITY_OUTPUT, reaching.out.reward_touch),
    VAR_REAL(24, "reaching.penalty_motion", CAUSALITY_OUTPUT, reaching.out.penalty_motion),
    VAR_REAL(25, "reaching.reward", CAUSALITY_OUTPUT, reaching.out.reward),
    VAR_INTEGER(26, "reaching.targets_presented", CAUSALITY_OUTPUT, reaching.out.targets_presented),
    VAR_INTEGER(27, "reaching.targets_touched", CAUSALITY_OUTPUT, reaching.out.targets_touched),
    VAR_INTEGER(28, "reaching.curriculum_phase", CAUSALITY_OUTPUT, reaching.out.curriculum_phase),
    VAR_INTEGER(29, "reaching.step_count", CAUSALITY_OUTPUT, reaching.out.step_count),
};

const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

/* A behaviour profile: how one scenario's person starts and acts for one step. */
typedef struct {
    Scenario scenario;
    const char *name;
    int (*initialize)(ModelData *m, char *message);
    void (*step)(ModelData *m, int fresh_inputs);
} Profile;

static int reaching_init(ModelData *m, char *message) { return reaching_initialize(&m->reaching, message, MODEL_MESSAGE_SIZE); }

static void reaching_do(ModelData *m, int fresh_inputs) { reaching_step(&m->reaching, &m->rng, fresh_inputs); }

static const Profile PROFILES[] = {
    {SCENARIO_REACHING, "reaching", reaching_init, reaching_do},
};

static const Profile *profile_of(const ModelData *m) {
    size_t i;
    for (i = 0; i < sizeof PROFILES / sizeof PROFILES[0]; i++)
        if ((int)PROFILES[i].scenario == m->scenario) return &PROFILES[i];
    return NULL;
}

void model_set_defaults(ModelData *m) {
    m->scenario = SCENARIO_REACHING;
    m->seed = 1;
    m->control_period = 0.02;
    rng_seed(&m->rng, 0);
    reaching_set_defaults(&m->reaching);
}

fmi2Status model_initialize(ModelData *m, char *message) {
    const Profile *profile = profile_of(m);
    if (!profile) {
        snprintf(message, MODEL_MESSAGE_SIZE, "scenario %d is not a known behaviour profile (1 = reaching)", m->scenario);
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
