#include "reaching.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define CHECK(condition, ...)                         \
    if (!(condition)) {                               \
        snprintf(message, message_size, __VA_ARGS__); \
        return 0;                                     \
    }

int reaching_initialize(Reaching *r, char *message, int message_size) {
    const ReachingParameters *p = &r->p;
    CHECK(p->episode_steps > 0, "episode_steps must be positive, got %d", p->episode_steps);
    CHECK(p->max_target_steps > 0, "max_target_steps must be positive, got %d", p->max_target_steps);
    CHECK(p->isi_steps > 0, "isi_steps must be positive, got %d", p->isi_steps);
    CHECK(p->p_right >= 0.0 && p->p_right <= 1.0, "p_right must be within [0, 1], got %g", p->p_right);
    CHECK(p->skew_from_step >= -1, "skew_from_step must be at least -1, got %d", p->skew_from_step);
    r->skew_from = p->skew_from_step < 0 ? p->episode_steps / 2 : p->skew_from_step;
    CHECK(p->target_offset > 0.0, "target_offset must be positive, got %g", p->target_offset);
    memset(&r->out, 0, sizeof r->out);
    /* An episode opens with an inter-stimulus interval, so the first
     * centering position is measured like every later one. */
    r->isi_left = p->isi_steps;
    r->out.isi = 1;
    r->out.isi_end = r->isi_left == 1;
    r->out.curriculum_phase = r->skew_from > 0 ? 1 : 2;
    memcpy(r->previous_hand, r->in.hand, sizeof r->previous_hand);
    return 1;
}

static void present_target(Reaching *r, Rng *rng) {
    ReachingOutputs *o = &r->out;
    /* The study draws one uniform number per axis and compares it with the
     * axis threshold: below it the coordinate is +offset, otherwise -offset. */
    double p_x = o->curriculum_phase == 1 ? 0.5 : r->p.p_right;
    o->target[0] = rng_uniform(rng) < p_x ? r->p.target_offset : -r->p.target_offset;
    o->target[1] = r->p.target_height;
    o->target[2] = rng_uniform(rng) < 0.5 ? r->p.target_offset : -r->p.target_offset;
    o->target_present = 1;
    o->steps_since_onset = 0;
    o->targets_presented++;
}

static void remove_target(Reaching *r) {
    ReachingOutputs *o = &r->out;
    memset(o->target, 0, sizeof o->target);
    o->target_present = 0;
    o->steps_since_onset = 0;
    r->isi_left = r->p.isi_steps;
}

void reaching_step(Reaching *r, Rng *rng, int fresh_inputs) {
    ReachingOutputs *o = &r->out;
    o->reward_touch = 0.0;
    o->penalty_motion = 0.0;
    if (fresh_inputs) {
        double dx = r->in.hand[0] - r->previous_hand[0];
        double dy = r->in.hand[1] - r->previous_hand[1];
        double dz = r->in.hand[2] - r->previous_hand[2];
        o->penalty_motion = r->p.motion_penalty * sqrt(dx * dx + dy * dy + dz * dz);
        memcpy(r->previous_hand, r->in.hand, sizeof r->previous_hand);
    }
    o->curriculum_phase = o->step_count < r->skew_from ? 1 : 2;
    if (o->target_present) {
        o->steps_since_onset++;
        if (r->in.touch && fresh_inputs) {
            o->reward_touch = r->p.touch_reward - r->p.touch_decay * o->steps_since_onset;
            o->targets_touched++;
            remove_target(r);
        } else if (o->steps_since_onset >= r->p.max_target_steps) {
            remove_target(r);
        }
    } else if (--r->isi_left <= 0) {
        present_target(r, rng);
    }
    o->isi = !o->target_present;
    o->isi_end = o->isi && r->isi_left == 1;
    o->reward = o->reward_touch - o->penalty_motion;
    o->step_count++;
}
