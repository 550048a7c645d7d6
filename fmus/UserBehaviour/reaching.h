/* Reaching profile: the person who presents target stimuli in the
 * serial-reaction-time task of the Reacher study (van Sinttruije, 2023,
 * Method/Setup and Table A1).
 *
 * Positions are in study units (su) relative to the shoulder, with the
 * study's axes: x to the right, y up, z forward. One behaviour step is one
 * control step of the study.
 */
#ifndef TWIN_REACHING_H
#define TWIN_REACHING_H

#include "rng.h"

typedef struct {
    int episode_steps;     /* steps in an episode */
    int max_target_steps;  /* a target stays up at most this many steps */
    int isi_steps;         /* inter-stimulus interval, in steps */
    double p_right;        /* P(x = +offset) from step skew_from_step on */
    int skew_from_step;    /* the step the x skew starts; -1: episode_steps / 2, the per-episode curriculum */
    double target_offset;  /* |x| and |z| of the four target positions, su */
    double target_height;  /* y of the four target positions, su */
    double touch_reward;   /* reward for a touch at onset */
    double touch_decay;    /* reward lost per step between onset and touch */
    double motion_penalty; /* penalty per su the hand moves in a step */
} ReachingParameters;

typedef struct {
    int touch;      /* the hand touches the target (from the robot twin) */
    double hand[3]; /* hand position, su */
} ReachingInputs;

typedef struct {
    double target[3]; /* position of the current target, su; 0 when none is shown */
    int target_present;
    int steps_since_onset;
    int isi;     /* within the inter-stimulus interval */
    int isi_end; /* last ISI step: where the study measures the centering position */
    double reward_touch;
    double penalty_motion;
    double reward;
    int targets_presented;
    int targets_touched;
    int curriculum_phase; /* 1: 50-50 on both axes; 2: P(x = +offset) = p_right */
    int step_count;
} ReachingOutputs;

typedef struct {
    ReachingParameters p;
    ReachingInputs in;
    ReachingOutputs out;
    int isi_left;
    int skew_from; /* the step the x skew starts, skew_from_step resolved */
    double previous_hand[3];
} Reaching;

/* Returns 0 and writes a reason to message when a parameter is out of range. */
int reaching_initialize(Reaching *r, char *message, int message_size);
/* One behaviour step. fresh_inputs is 0 for the later steps of a
 * communication step, where the master has not supplied new inputs. */
void reaching_step(Reaching *r, Rng *rng, int fresh_inputs);

#endif
