/* Hallway profile: people in a hospital corridor meeting a mobile robot, after
 * the hallway study (Faber et al., University of Twente): one actor plays the
 * study's three events (a person blocks the way; a person guiding the robot
 * stops suddenly; a person approaches and greets), up to four more walk by.
 *
 * Corridor frame, metres: x along the corridor from 0 to length, y across it
 * (0 on the centre line, +y to the robot's left when it drives towards +x).
 * People walk with a social-force model: attraction to a desired velocity,
 * exponential repulsion from each other, the robot and the walls.
 */
#ifndef TWIN_HALLWAY_H
#define TWIN_HALLWAY_H

#include "rng.h"

#define HALLWAY_MAX_PEOPLE 5
#define HALLWAY_EVENTS 3

/* Sounds the robot can play; the same numbering as the FMU's Sound type. */
typedef enum {
    SOUND_NONE = 0,
    SOUND_HAPPY,
    SOUND_HELLO,
    SOUND_OOPS,
    SOUND_OH_SURPRISED_BLOCK,
    SOUND_REQUEST_ASSISTANCE,
    SOUND_THANKYOU_BYE,
    SOUND_COUNT
} Sound;

typedef enum { EVENT_NONE = 0, EVENT_BLOCK = 1, EVENT_GUIDE = 2, EVENT_GREET = 3 } HallwayEvent;

typedef enum {
    PERSON_ABSENT = 0,
    PERSON_WALKING,       /* a passer-by */
    PERSON_APPROACHING,   /* greeting actor walking up to the robot */
    PERSON_GREETING,      /* waving at the robot, waiting for an answer */
    PERSON_BLOCKING,      /* standing in the robot's way */
    PERSON_STEPPING_ASIDE,
    PERSON_ASIDE,         /* stepped aside, waiting for the robot to pass */
    PERSON_GUIDING,       /* walking ahead of the robot, leading it */
    PERSON_STOPPED,       /* the guide's sudden stop */
    PERSON_LEAVING
} PersonState;

typedef struct {
    double length, width;
    int pedestrians;                    /* 0: draw the count from count_weight */
    double count_weight[HALLWAY_MAX_PEOPLE]; /* P(1 person) ... P(5 people), the study's Table 3 */
    double speed_mean, speed_sd, speed_min, speed_max; /* preferred walking speed, m/s */
    double body_radius, personal_space; /* m; repulsion acts within personal_space */
    double event_start, event_spacing;  /* robot x of the first event, distance between events */
    double step_aside_probability;      /* per request_assistance of the robot */
    double greeting_patience;           /* s a greeting waits for an answer */
    double guide_speed, guide_stop_duration, oops_window; /* guide walk, sudden stop, time to say oops */
    double block_patience;              /* s a blocking person waits before leaving on their own */
} HallwayParameters;

typedef struct {
    double robot_x, robot_y, robot_heading, robot_speed;
    int sound;     /* sound the robot started this step (Sound) */
    int collision; /* the robot touches a person (from the physics twin) */
} HallwayInputs;

typedef struct {
    double x, y, heading, speed;
    int present, state, gesture; /* gesture: 1 while waving */
    double engagement;           /* 0..1: how much the person still wants to interact */
} PersonOutputs;

typedef struct {
    PersonOutputs people[HALLWAY_MAX_PEOPLE];
    int pedestrian_count;
    int event, event_active, sudden_stop;
    int events_presented[HALLWAY_EVENTS], events_handled[HALLWAY_EVENTS];
    int collisions, step_count;
} HallwayOutputs;

typedef struct {
    double v_pref, vx, vy, timer, lane_y, direction;
    int role; /* 1 for the actor */
} PersonInternal;

typedef struct {
    HallwayParameters p;
    HallwayInputs in;
    HallwayOutputs out;
    PersonInternal internal[HALLWAY_MAX_PEOPLE];
    int event_order[HALLWAY_EVENTS];
    int next_event;
    int event_requested, event_failed, previous_collision;
    double event_clock;
} Hallway;

int hallway_initialize(Hallway *h, Rng *rng, double dt, char *message, int message_size);
void hallway_step(Hallway *h, Rng *rng, double dt, int fresh_inputs);

#endif
