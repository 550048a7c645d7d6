/* The twin's external policy for the home scenario, in C, written from docs/protocol.md and
 * docs/scenarios.md.
 *
 *     twin run home --policy external              # in one terminal
 *     build/home_client                            # in another
 *
 * Usage and exit codes as reaching_client (participant.h). It answers an action, an index into the list
 * init names (config.actions), as examples/external_policy.py decides it: do what the person's last
 * understood request asks (the semantic input's largest intent axis and target slot).
 */
#include <stdio.h>
#include <string.h>

#include "participant.h"

/* The observation's parts (docs/scenarios.md, "Observation", 52 numbers) */
#define SEMANTIC_MISSING 13
#define EMBEDDING 14 /* 3 intent axes, then 5 target slots */
#define ROOM 29      /* one-hot, ROOMS' order */
#define HELD 34      /* one-hot: none, then OBJECTS' order */

static const char *ROOMS[5] = {"living_room", "kitchen", "bedroom", "bathroom", "study"};
static const char *TOPICS[4] = {"weather", "schedule", "medication", "news"};
static const char *OBJECTS[4] = {"cup", "book", "remote", "medicine"};
static const int OBJECT_ROOM[4] = {1, 4, 0, 3}; /* where each object lies: kitchen, study, living room, bathroom */
#define USER_ROOM 0                             /* the person sits in the living room */
enum { NAVIGATE, ANSWER, FETCH };               /* the intent axes */

#define ACTIONS_MAX 64
static char actions[ACTIONS_MAX][32]; /* init's config.actions, copied: the init message is gone by the steps */
static int action_count;
static int has_request, intent, target;

static int argmax(const double *values, int n) {
    int best = 0;
    for (int i = 1; i < n; i++)
        if (values[i] > values[best]) best = i;
    return best;
}

static const char *decide(const double *observation, char *name, size_t size) {
    if (observation[SEMANTIC_MISSING] < 0.5) { /* the person said something we understood */
        int i = argmax(observation + EMBEDDING, 3);
        if (observation[EMBEDDING + i] > 0.5) {
            has_request = 1;
            intent = i;
            target = argmax(observation + EMBEDDING + 3, 5);
        }
    }
    int room = argmax(observation + ROOM, 5), holding = argmax(observation + HELD, 5) - 1;
    if (!has_request) return "wait";
    int finished = 1; /* the request's last action: forget it */
    if (intent == NAVIGATE) snprintf(name, size, "navigate(%s)", ROOMS[target]);
    else if (target >= 4) snprintf(name, size, "clarify"); /* no such topic or object */
    else if (intent == ANSWER) { /* answered face to face */
        if (room == USER_ROOM) snprintf(name, size, "answer(%s)", TOPICS[target]);
        else finished = 0, snprintf(name, size, "navigate(%s)", ROOMS[USER_ROOM]);
    } else if (holding == target) {
        if (room == USER_ROOM) snprintf(name, size, "place");
        else finished = 0, snprintf(name, size, "navigate(%s)", ROOMS[USER_ROOM]);
    } else {
        finished = 0;
        if (holding >= 0 && room == USER_ROOM) snprintf(name, size, "place"); /* put the wrong one down */
        else if (holding >= 0) snprintf(name, size, "navigate(%s)", ROOMS[USER_ROOM]);
        else if (room == OBJECT_ROOM[target]) snprintf(name, size, "pick(%s)", OBJECTS[target]);
        else snprintf(name, size, "navigate(%s)", ROOMS[OBJECT_ROOM[target]]);
    }
    if (finished) has_request = 0;
    return name;
}

static int init(const json *config, char *why, size_t why_size) {
    const json *given = json_get(config, "actions");
    has_request = 0;
    action_count = 0;
    for (size_t i = 0; given && given->type == JSON_ARRAY && i < given->count && i < ACTIONS_MAX; i++) {
        const json *a = &given->items[i];
        snprintf(actions[action_count++], sizeof actions[0], "%s", a->type == JSON_STRING ? a->string : "");
    }
    if (action_count == 0) {
        snprintf(why, why_size, "config.actions is not a list of action names");
        return -1;
    }
    return 0;
}

static int step(const double *observation, const json *inputs, json_out *out, char *why, size_t why_size) {
    (void)inputs;
    char name[64], text[32];
    const char *action = decide(observation, name, sizeof name);
    int index = -1;
    for (int i = 0; i < action_count && index < 0; i++)
        if (strcmp(actions[i], action) == 0) index = i;
    if (index < 0) {
        snprintf(why, why_size, "config.actions has no %s", action);
        return -1;
    }
    snprintf(text, sizeof text, "{\"action\":%d}", index);
    json_out_raw(out, text);
    return 0;
}

int main(int argc, char **argv) {
    const policy home = {.scenario = "home", .observation_size = 52, .init = init, .step = step};
    return participant_main(argc, argv, &home);
}
