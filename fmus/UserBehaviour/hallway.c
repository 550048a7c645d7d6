#include "hallway.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.14159265358979323846
#define ROBOT_RADIUS 0.35
#define RELAXATION_S 0.5
#define REPULSION 2.0         /* m/s^2 at contact, between people */
#define ROBOT_REPULSION 6.0   /* people give a machine a wider berth */
#define REPULSION_RANGE 0.3   /* m */
#define STEP_ASIDE_SPEED 0.6  /* m/s */
#define GUIDE_WALKING 0.5     /* a guide walks at half their speed or more (the stop's countdown runs) */
#define GUIDE_PATIENCE 10.0   /* s a guide waits in all for the robot before leaving without it */
#define CLAMP(x, lo, hi) ((x) < (lo) ? (lo) : ((x) > (hi) ? (hi) : (x)))

static double walking_speed(const HallwayParameters *p, Rng *rng) {
    double v = p->speed_mean + p->speed_sd * rng_normal(rng);
    return CLAMP(v, p->speed_min, p->speed_max);
}

#define CHECK(condition, ...)                         \
    if (!(condition)) {                               \
        snprintf(message, message_size, __VA_ARGS__); \
        return 0;                                     \
    }

static void spawn_walker(Hallway *h, int i, Rng *rng, double x) {
    PersonOutputs *o = &h->out.people[i];
    PersonInternal *in = &h->internal[i];
    in->direction = rng_uniform(rng) < 0.5 ? 1.0 : -1.0;
    in->lane_y = -in->direction * 0.25 * h->p.width; /* people keep to their right */
    in->v_pref = walking_speed(&h->p, rng);
    in->vx = in->direction * in->v_pref;
    in->vy = 0.0;
    in->role = 0;
    o->x = x;
    o->y = in->lane_y;
    o->heading = in->direction > 0 ? 0.0 : PI;
    o->speed = in->v_pref;
    o->present = 1;
    o->state = PERSON_WALKING;
    o->gesture = 0;
    o->engagement = 0.0;
}

int hallway_initialize(Hallway *h, Rng *rng, double dt, char *message, int message_size) {
    const HallwayParameters *p = &h->p;
    double weight_sum = 0.0;
    int i, count;
    (void)dt;
    CHECK(p->length > 4.0 && p->width > 1.0, "the corridor must be longer than 4 m and wider than 1 m");
    CHECK(p->pedestrians >= 0 && p->pedestrians <= HALLWAY_MAX_PEOPLE, "pedestrians must be 0 (drawn) or 1-%d, got %d",
          HALLWAY_MAX_PEOPLE, p->pedestrians);
    for (i = 0; i < HALLWAY_MAX_PEOPLE; i++) {
        CHECK(p->count_weight[i] >= 0.0, "count_weight_%d must not be negative", i + 1);
        weight_sum += p->count_weight[i];
    }
    CHECK(weight_sum > 0.0, "the pedestrian count weights must not all be zero");
    CHECK(p->speed_min > 0.0 && p->speed_min <= p->speed_max, "walking speeds need 0 < speed_min <= speed_max");
    CHECK(p->step_aside_probability >= 0.0 && p->step_aside_probability <= 1.0,
          "step_aside_probability must be within [0, 1], got %g", p->step_aside_probability);
    memset(&h->out, 0, sizeof h->out);
    memset(h->internal, 0, sizeof h->internal);
    count = p->pedestrians > 0 ? p->pedestrians : 1 + rng_categorical(rng, p->count_weight, HALLWAY_MAX_PEOPLE);
    h->out.pedestrian_count = count;
    /* Person 0 is the actor of the three events; the others walk by. */
    h->internal[0].role = 1;
    for (i = 1; i < count; i++) spawn_walker(h, i, rng, 1.0 + rng_uniform(rng) * (p->length - 2.0));
    /* The events come in a random order (Fisher-Yates). */
    for (i = 0; i < HALLWAY_EVENTS; i++) h->event_order[i] = i + 1;
    for (i = HALLWAY_EVENTS - 1; i > 0; i--) {
        int j = (int)(rng_uniform(rng) * (i + 1)), t = h->event_order[i];
        h->event_order[i] = h->event_order[j];
        h->event_order[j] = t;
    }
    h->next_event = 0;
    return 1;
}

static void start_event(Hallway *h, Rng *rng, int event) {
    PersonOutputs *o = &h->out.people[0];
    PersonInternal *in = &h->internal[0];
    const HallwayInputs *r = &h->in;
    o->present = 1;
    o->gesture = 0;
    o->engagement = 0.6;
    in->vx = in->vy = 0.0;
    in->v_pref = walking_speed(&h->p, rng);
    switch (event) {
    case EVENT_GREET: /* comes towards the robot from ahead, a little to its left */
        o->x = r->robot_x + 6.0;
        o->y = 0.15 * h->p.width;
        o->heading = PI;
        o->state = PERSON_APPROACHING;
        break;
    case EVENT_BLOCK: /* stands in the middle of the corridor, ahead of the robot */
        o->x = r->robot_x + 3.0;
        o->y = 0.0;
        o->heading = PI / 2;
        o->state = PERSON_BLOCKING;
        in->timer = 0.0;
        break;
    default: /* EVENT_GUIDE: walks ahead, leading; stops suddenly after 3-6 s of walking */
        o->x = r->robot_x + 1.6;
        o->y = 0.0;
        o->heading = 0.0;
        o->state = PERSON_GUIDING;
        in->v_pref = h->p.guide_speed;
        in->timer = 3.0 + 3.0 * rng_uniform(rng);
        break;
    }
    if (o->x > h->p.length - 0.5) o->x = h->p.length - 0.5;
    h->out.event = event;
    h->out.event_active = 1;
    h->out.events_presented[event - 1]++;
    h->event_requested = h->event_failed = 0;
    h->event_clock = 0.0;
}

static void end_event(Hallway *h, int handled) {
    if (handled) h->out.events_handled[h->out.event - 1]++;
    h->out.people[0].state = PERSON_LEAVING;
    h->out.people[0].gesture = 0;
    /* A person who greeted or blocked walks on past the robot; a guide walks on ahead. */
    h->internal[0].direction = h->out.event == EVENT_GUIDE ? 1.0 : -1.0;
    h->internal[0].lane_y = 0.3 * h->p.width;
    if (h->internal[0].v_pref < h->p.speed_mean) h->internal[0].v_pref = h->p.speed_mean; /* a guide walks off briskly */
    h->out.event_active = 0;
}

/* Desired velocity of person i, by state; standing people want none. */
static void desired_velocity(const Hallway *h, int i, double *vx, double *vy) {
    const PersonOutputs *o = &h->out.people[i];
    const PersonInternal *in = &h->internal[i];
    const HallwayInputs *r = &h->in;
    double dx, dy, d, speed = in->v_pref;
    *vx = *vy = 0.0;
    switch (o->state) {
    case PERSON_WALKING:
    case PERSON_LEAVING:
        *vx = in->direction * speed;
        *vy = CLAMP(in->lane_y - o->y, -0.5, 0.5);
        break;
    case PERSON_APPROACHING:
        dx = r->robot_x + 1.4 - o->x;
        dy = r->robot_y + 0.3 - o->y;
        d = sqrt(dx * dx + dy * dy);
        if (d > 1e-6) {
            *vx = speed * dx / d;
            *vy = speed * dy / d;
        }
        break;
    case PERSON_GUIDING:
        /* lead by about 1.6 m; wait when the robot falls more than 2.5 m behind */
        *vx = (o->x - r->robot_x) < 2.5 ? speed : 0.0;
        *vy = CLAMP(-o->y, -0.3, 0.3);
        break;
    default:
        break;
    }
}

static int standing(int state) {
    return state == PERSON_BLOCKING || state == PERSON_ASIDE || state == PERSON_STOPPED || state == PERSON_GREETING ||
           state == PERSON_STEPPING_ASIDE;
}

static void repel(double dx, double dy, double contact, double range, double strength, double *fx, double *fy) {
    double d = sqrt(dx * dx + dy * dy), f;
    if (d >= range || d < 1e-9) return;
    f = strength * exp((contact - d) / REPULSION_RANGE);
    *fx += f * dx / d;
    *fy += f * dy / d;
}

/* Social-force step (Helbing & Molnar 1995): relax to the desired velocity, keep clear of others. */
static void move_people(Hallway *h, double dt) {
    const HallwayParameters *p = &h->p;
    const HallwayInputs *r = &h->in;
    double fx[HALLWAY_MAX_PEOPLE] = {0}, fy[HALLWAY_MAX_PEOPLE] = {0};
    int i, j;
    for (i = 0; i < HALLWAY_MAX_PEOPLE; i++) {
        const PersonOutputs *o = &h->out.people[i];
        double vx0, vy0, wall;
        if (!o->present || standing(o->state)) continue;
        desired_velocity(h, i, &vx0, &vy0);
        fx[i] = (vx0 - h->internal[i].vx) / RELAXATION_S;
        fy[i] = (vy0 - h->internal[i].vy) / RELAXATION_S;
        for (j = 0; j < HALLWAY_MAX_PEOPLE; j++)
            if (j != i && h->out.people[j].present)
                repel(o->x - h->out.people[j].x, o->y - h->out.people[j].y, 2 * p->body_radius, p->personal_space,
                      REPULSION, &fx[i], &fy[i]);
        repel(o->x - r->robot_x, o->y - r->robot_y, p->body_radius + ROBOT_RADIUS, p->personal_space, ROBOT_REPULSION,
              &fx[i], &fy[i]);
        wall = 0.5 * p->width - o->y;
        fy[i] -= REPULSION * exp((p->body_radius - wall) / REPULSION_RANGE);
        wall = o->y + 0.5 * p->width;
        fy[i] += REPULSION * exp((p->body_radius - wall) / REPULSION_RANGE);
    }
    for (i = 0; i < HALLWAY_MAX_PEOPLE; i++) {
        PersonOutputs *o = &h->out.people[i];
        PersonInternal *in = &h->internal[i];
        double speed, limit;
        if (!o->present) continue;
        if (o->state == PERSON_STEPPING_ASIDE) { /* a decisive sidestep, whatever is around */
            double dy = CLAMP(in->lane_y - o->y, -STEP_ASIDE_SPEED * dt, STEP_ASIDE_SPEED * dt);
            o->y += dy;
            o->speed = fabs(dy) / dt;
            continue;
        }
        if (standing(o->state)) {
            in->vx = in->vy = 0.0;
            o->speed = 0.0;
            if (o->state != PERSON_ASIDE) /* face the robot */
                o->heading = atan2(r->robot_y - o->y, r->robot_x - o->x);
            continue;
        }
        in->vx += fx[i] * dt;
        in->vy += fy[i] * dt;
        speed = sqrt(in->vx * in->vx + in->vy * in->vy);
        limit = 1.3 * (in->v_pref > 0.3 ? in->v_pref : 0.3);
        if (speed > limit) {
            in->vx *= limit / speed;
            in->vy *= limit / speed;
            speed = limit;
        }
        o->x += in->vx * dt;
        o->y = CLAMP(o->y + in->vy * dt, -0.5 * p->width + p->body_radius, 0.5 * p->width - p->body_radius);
        o->speed = speed;
        if (speed > 0.05) o->heading = atan2(in->vy, in->vx);
    }
}

static void update_actor(Hallway *h, Rng *rng, double dt, int fresh) {
    PersonOutputs *o = &h->out.people[0];
    PersonInternal *in = &h->internal[0];
    const HallwayInputs *r = &h->in;
    int sound = fresh ? r->sound : SOUND_NONE;
    int bumped = fresh && r->collision;
    double dx = o->x - r->robot_x, dy = o->y - r->robot_y;
    if (!o->present) return;
    if (bumped) h->event_failed = 1;
    switch (o->state) {
    case PERSON_APPROACHING:
        if (sqrt(dx * dx + dy * dy) <= 1.8) {
            o->state = PERSON_GREETING;
            o->gesture = 1;
            in->timer = h->p.greeting_patience;
        }
        break;
    case PERSON_GREETING:
        if (sound == SOUND_HELLO || sound == SOUND_HAPPY) {
            o->engagement = o->engagement + 0.3 > 1.0 ? 1.0 : o->engagement + 0.3;
            end_event(h, 1);
        } else if ((in->timer -= dt) <= 0.0) {
            /* An ignored greeting: the person loses interest and walks off. */
            o->engagement = o->engagement - 0.3 < 0.0 ? 0.0 : o->engagement - 0.3;
            end_event(h, 0);
        }
        break;
    case PERSON_BLOCKING:
        in->timer += dt;
        if (h->event_failed) {
            end_event(h, 0);
        } else if (sound == SOUND_REQUEST_ASSISTANCE) {
            h->event_requested = 1;
            if (rng_uniform(rng) < h->p.step_aside_probability) {
                o->state = PERSON_STEPPING_ASIDE;
                in->lane_y = 0.5 * h->p.width - h->p.body_radius - 0.05;
            }
        } else if (in->timer > h->p.block_patience) {
            end_event(h, 0);
        }
        break;
    case PERSON_STEPPING_ASIDE:
        if (fabs(o->y - in->lane_y) < 1e-6) o->state = PERSON_ASIDE;
        break;
    case PERSON_ASIDE:
        if (r->robot_x > o->x + 1.0) end_event(h, h->event_requested && !h->event_failed);
        break;
    case PERSON_GUIDING:
        /* The stop's countdown runs only while the guide walks: a guide standing to wait for the robot (or for a
         * passer-by) cannot stop suddenly, and a stop nobody could see would be one no robot could answer. */
        if (in->timer > 0.0 && o->speed < GUIDE_WALKING * in->v_pref) {
            /* event_clock, unused until the stop, counts the wait; a robot that does not follow is left behind */
            if ((h->event_clock += dt) > GUIDE_PATIENCE) end_event(h, 0);
        } else if (in->timer > 0.0 && (in->timer -= dt) <= 0.0) {
            o->state = PERSON_STOPPED;
            h->out.sudden_stop = 1;
            h->event_clock = 0.0;
        } else if (in->timer <= 0.0 && (h->event_clock += dt) > 3.0) {
            end_event(h, h->event_requested && !h->event_failed);
        }
        break;
    case PERSON_STOPPED:
        h->event_clock += dt;
        if (sound == SOUND_OOPS && h->event_clock <= h->p.oops_window) h->event_requested = 1;
        if (h->event_clock >= h->p.guide_stop_duration) {
            o->state = PERSON_GUIDING; /* walks on for 3 s, then leaves */
            h->event_clock = 0.0;
        }
        break;
    case PERSON_LEAVING:
        /* gone once well clear of the robot: behind it, or ahead through a door */
        if ((in->direction < 0 && o->x < r->robot_x - 3.0) || (in->direction > 0 && o->x > r->robot_x + 4.0) ||
            o->x < 0.0 || o->x > h->p.length) {
            o->present = 0;
            o->state = PERSON_ABSENT;
            h->out.event = EVENT_NONE;
        }
        break;
    default:
        break;
    }
}

void hallway_step(Hallway *h, Rng *rng, double dt, int fresh_inputs) {
    int i;
    h->out.sudden_stop = 0;
    if (fresh_inputs && h->in.collision && !h->previous_collision) h->out.collisions++;
    if (fresh_inputs) h->previous_collision = h->in.collision;
    if (!h->out.people[0].present && h->next_event < HALLWAY_EVENTS &&
        h->in.robot_x >= h->p.event_start + h->next_event * h->p.event_spacing)
        start_event(h, rng, h->event_order[h->next_event++]);
    update_actor(h, rng, dt, fresh_inputs);
    move_people(h, dt);
    for (i = 1; i < HALLWAY_MAX_PEOPLE; i++) {
        PersonOutputs *o = &h->out.people[i];
        if (!o->present) continue;
        /* Passers-by leave at one end and come back in at the other. */
        if (o->x > h->p.length + 0.5) o->x = -0.5;
        if (o->x < -0.5) o->x = h->p.length + 0.5;
    }
    h->out.step_count++;
}
