#include "home.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define CLAMP(x, lo, hi) ((x) < (lo) ? (lo) : ((x) > (hi) ? (hi) : (x)))

/* How aroused a person of each category sounds and looks. */
static const double AROUSAL[HOME_CATEGORIES] = {0.4, -0.6, 1.0, 0.2, 0.0};

static double sigmoid(double x) { return 1.0 / (1.0 + exp(-x)); }

static int requesting(int category) { return category == CATEGORY_REQUEST_HELP || category == CATEGORY_URGENT; }

static int target_count(int intent) {
    return intent == INTENT_NAVIGATION ? HOME_ROOMS : intent == INTENT_INFORMATION ? HOME_TOPICS : HOME_OBJECTS;
}

#define CHECK(condition, ...)                         \
    if (!(condition)) {                               \
        snprintf(message, message_size, __VA_ARGS__); \
        return 0;                                     \
    }

static int check_rows(const double *matrix, int n) {
    int i, j;
    for (i = 0; i < n; i++) {
        double sum = 0.0;
        for (j = 0; j < n; j++) {
            if (matrix[i * n + j] < 0.0) return i;
            sum += matrix[i * n + j];
        }
        if (fabs(sum - 1.0) > 1e-6) return i;
    }
    return -1;
}

static void begin_request(Home *h, Rng *rng) {
    HomeOutputs *o = &h->out;
    o->request_active = 1;
    o->request_target = (int)(rng_uniform(rng) * target_count(o->intent));
    o->tasks_requested[o->intent]++;
    h->speaking_left = 2.0; /* says what is wanted */
    h->since_spoke = 0.0;
    h->inactive_time = 0.0;
}

int home_initialize(Home *h, Rng *rng, double dt, char *message, int message_size) {
    const HomeParameters *p = &h->p;
    int row, i;
    (void)dt;
    row = check_rows(&p->intent_transition[0][0], HOME_INTENTS);
    CHECK(row < 0, "intent transition row %d must be probabilities summing to 1", row + 1);
    row = check_rows(&p->category_transition[0][0], HOME_CATEGORIES);
    CHECK(row < 0, "category transition row %d must be probabilities summing to 1", row + 1);
    CHECK(p->sparsity >= SPARSITY_LIGHT && p->sparsity <= SPARSITY_HEAVY, "sparsity must be 0, 1 or 2, got %d", p->sparsity);
    for (i = 0; i < 3; i++)
        CHECK(p->drop_probability[i] >= 0.0 && p->drop_probability[i] <= 1.0, "drop probabilities must be within [0, 1]");
    CHECK(p->user_room >= 0 && p->user_room < HOME_ROOMS, "user_room must be 0-%d", HOME_ROOMS - 1);
    for (i = 0; i < HOME_OBJECTS; i++)
        CHECK(p->object_room[i] >= 0 && p->object_room[i] < HOME_ROOMS, "object rooms must be 0-%d", HOME_ROOMS - 1);
    memset(&h->out, 0, sizeof h->out);
    h->out.intent = (int)(rng_uniform(rng) * HOME_INTENTS);
    h->out.category = CATEGORY_REQUEST_HELP;
    h->speaking_left = h->since_spoke = h->inactive_time = h->load_at_feedback = 0.0;
    h->succeeded = 0;
    begin_request(h, rng);
    return 1;
}

static int next_state(Rng *rng, const double *row, int n) { return rng_categorical(rng, row, n); }

static void succeed(Home *h) {
    HomeOutputs *o = &h->out;
    o->tasks_completed[o->intent]++;
    o->request_active = 0;
    o->valence += 0.6;
    o->load -= 0.3;
    o->category = CATEGORY_IDLE; /* satisfied, for now */
    h->succeeded = 1;
    h->speaking_left = 1.0; /* thanks */
}

/* The robot's action, judged against the request: success, a wrong turn, or nothing.
 * A delivery succeeds when the requested object is put down near the person,
 * the other tasks when the fitting action finishes (answer near the person,
 * arrival in the room named). */
static void judge_action(Home *h, double dt) {
    HomeOutputs *o = &h->out;
    const HomeInputs *in = &h->in;
    int kind = in->action_kind, target = o->request_target;
    int speech = kind == ACTION_ANSWER || kind == ACTION_ACKNOWLEDGE || kind == ACTION_CLARIFY || kind == ACTION_CHAT;
    h->inactive_time = (kind == ACTION_NONE || kind == ACTION_WAIT) ? h->inactive_time + dt : 0.0;
    if (in->collision) {
        o->valence -= 0.5;
        o->load += 0.3;
    }
    if (o->request_active && o->intent == INTENT_ACTION && in->placed_object == target && in->robot_near_user) {
        succeed(h);
        return;
    }
    if (!in->action_done) return;
    if (o->request_active) {
        if ((o->intent == INTENT_NAVIGATION && kind == ACTION_NAVIGATE && in->action_arg == target &&
             in->robot_room == target) ||
            (o->intent == INTENT_INFORMATION && kind == ACTION_ANSWER && in->action_arg == target && in->robot_near_user)) {
            succeed(h);
        } else if (kind == ACTION_ANSWER && in->robot_near_user) { /* a wrong answer */
            o->valence -= 0.3;
            o->load += 0.2;
        } else if (kind == ACTION_CLARIFY && in->robot_near_user) {
            o->load += 0.05;
            h->speaking_left = 2.0; /* says it again */
        }
    } else if (o->category == CATEGORY_CHATTING && in->robot_near_user &&
               (kind == ACTION_CHAT || kind == ACTION_NOD || kind == ACTION_WAVE)) {
        o->valence += 0.1;
    } else if (o->category == CATEGORY_BUSY && in->robot_near_user && speech) {
        o->valence -= 0.2; /* interrupted */
        o->load += 0.1;
    }
}

static void observe(Home *h, Rng *rng) {
    const HomeParameters *p = &h->p;
    HomeOutputs *o = &h->out;
    double arousal = AROUSAL[o->category], v = o->valence;
    int speaking = h->speaking_left > 0.0, i;
    o->speech_missing = !speaking || rng_uniform(rng) < p->speech_dropout;
    if (o->speech_missing) {
        o->pitch = o->energy = o->speaking_rate = o->speech_emotion = 0.0;
    } else {
        o->pitch = 180.0 + 40.0 * arousal + 15.0 * v + 15.0 * p->speech_noise * rng_normal(rng);
        o->energy = 60.0 + 8.0 * arousal + 3.0 * p->speech_noise * rng_normal(rng);
        o->speaking_rate = 4.0 + 1.2 * arousal + 0.4 * p->speech_noise * rng_normal(rng);
        o->speech_emotion = sigmoid(2.5 * v + p->speech_noise * rng_normal(rng));
    }
    o->face_missing = h->in.robot_room != p->user_room || rng_uniform(rng) < p->face_dropout;
    if (o->face_missing) {
        memset(o->au, 0, sizeof o->au);
    } else {
        double base[HOME_AUS];
        base[0] = base[1] = 1.5 * (arousal > 0 ? arousal : 0);              /* brow raisers */
        base[2] = 3.0 * (v < 0 ? -v : 0) + (o->category == CATEGORY_URGENT); /* brow lowerer */
        base[3] = base[4] = 4.0 * (v > 0 ? v : 0) + 0.5 * (o->category == CATEGORY_CHATTING); /* smile */
        base[5] = 3.0 * (v < 0 ? -v : 0);                                   /* lip corner depressor */
        base[6] = 2.5 * speaking;                                           /* lips part */
        for (i = 0; i < HOME_AUS; i++) o->au[i] = CLAMP(base[i] + 0.4 * p->face_noise * rng_normal(rng), 0.0, 5.0);
    }
    o->semantic_missing = o->speech_missing || rng_uniform(rng) < p->semantic_dropout;
    memset(o->embedding, 0, sizeof o->embedding);
    o->semantic_sentiment = 0.0;
    if (!o->semantic_missing) {
        /* What a semantic encoder makes of the utterance: intent axes, a target slot, a social axis. */
        if (o->request_active) {
            o->embedding[o->intent] = 1.0;
            o->embedding[HOME_INTENTS + o->request_target] = 1.0;
        } else {
            o->embedding[HOME_EMBEDDING - 1] = 1.0;
        }
        for (i = 0; i < HOME_EMBEDDING; i++) o->embedding[i] += p->semantic_noise * rng_normal(rng);
        o->semantic_sentiment = sigmoid(2.0 * v + p->semantic_noise * rng_normal(rng));
    }
}

static void feedback(Home *h, Rng *rng) {
    const HomeParameters *p = &h->p;
    HomeOutputs *o = &h->out;
    int success = h->succeeded, idle = o->request_active && h->inactive_time > p->idle_threshold;
    h->succeeded = 0;
    o->feedback_present = rng_uniform(rng) >= p->drop_probability[p->sparsity];
    if (!o->feedback_present) {
        o->feedback_success = o->feedback_idle = 0;
        o->feedback_load_change = 0.0;
        return;
    }
    o->feedback_success = success;
    o->feedback_idle = idle;
    o->feedback_load_change = o->load - h->load_at_feedback;
    h->load_at_feedback = o->load;
}

void home_step(Home *h, Rng *rng, double dt, int fresh_inputs) {
    const HomeParameters *p = &h->p;
    HomeOutputs *o = &h->out;
    int intent = next_state(rng, p->intent_transition[o->intent], HOME_INTENTS);
    int category = next_state(rng, p->category_transition[o->category], HOME_CATEGORIES);
    if (intent != o->intent) {
        o->intent = intent;
        o->intent_changes++;
        if (o->request_active) { /* the person now wants something else */
            o->request_active = 0;
            if (requesting(o->category)) begin_request(h, rng);
        }
    }
    if (category != o->category) {
        o->category = category;
        if (!requesting(category)) o->request_active = 0;
        else if (!o->request_active) begin_request(h, rng);
    }
    if (fresh_inputs) judge_action(h, dt);
    /* Unattended requests weigh on the person; feelings return to neutral. */
    if (o->request_active) o->load += (o->category == CATEGORY_URGENT ? 0.05 : 0.02) * dt;
    else o->load -= 0.02 * dt;
    o->load = CLAMP(o->load, 0.0, 5.0);
    if (o->category == CATEGORY_URGENT && o->request_active) o->valence -= 0.02 * dt;
    o->valence = CLAMP(o->valence - 0.1 * o->valence * dt, -1.0, 1.0);
    /* Pending requests are said again; chatting people talk; others keep quiet. */
    h->since_spoke += dt;
    if (o->request_active &&
        h->since_spoke >= (o->category == CATEGORY_URGENT ? p->urgent_speak_interval : p->speak_interval)) {
        h->speaking_left = 1.5;
        h->since_spoke = 0.0;
    } else if (o->category == CATEGORY_CHATTING && h->speaking_left <= 0.0 && rng_uniform(rng) < 0.05) {
        h->speaking_left = 1.5;
    }
    observe(h, rng);
    if (h->speaking_left > 0.0) h->speaking_left -= dt;
    feedback(h, rng);
    o->step_count++;
}
