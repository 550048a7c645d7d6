/* The twin's external policy for the hallway scenario, in C, written from docs/protocol.md and
 * docs/scenarios.md.
 *
 *     twin run hallway --policy external           # in one terminal
 *     build/hallway_client                         # in another
 *
 * Usage and exit codes as reaching_client (participant.h). Every step it answers a sound and a motion,
 * indices into the lists init names (config.sounds, config.motions), as examples/external_policy.py
 * decides them: go; when the path is blocked (observation[500]), stop and ask for assistance every 4 s
 * unless the speaker is playing (observation[507]); thank the person once it clears.
 */
#include <stdio.h>

#include "participant.h"

enum { NO_SOUND, ASK, THANK, SOUNDS };
enum { GO, STOP, MOTIONS };
static const char *SOUND_NAMES[SOUNDS] = {"no_sound", "request_assistance", "thankyou-bye"};
static const char *MOTION_NAMES[MOTIONS] = {"go", "stop"};

static int sound[SOUNDS], motion[MOTIONS]; /* their indices in init's lists */
static long blocked;                      /* steps the path has been blocked for */

static int init(const json *config, char *why, size_t why_size) {
    for (int i = 0; i < SOUNDS; i++)
        if ((sound[i] = name_index(config, "sounds", SOUND_NAMES[i])) < 0) {
            snprintf(why, why_size, "config.sounds has no %s", SOUND_NAMES[i]);
            return -1;
        }
    for (int i = 0; i < MOTIONS; i++)
        if ((motion[i] = name_index(config, "motions", MOTION_NAMES[i])) < 0) {
            snprintf(why, why_size, "config.motions has no %s", MOTION_NAMES[i]);
            return -1;
        }
    blocked = 0;
    return 0;
}

static int step(const double *observation, const json *inputs, json_out *out, char *why, size_t why_size) {
    (void)inputs;
    (void)why;
    (void)why_size;
    int s, m;
    if (observation[500] > 0.5) { /* blocked_path */
        blocked++;
        s = blocked % 40 == 10 && !(observation[507] > 0.5) ? ASK : NO_SOUND; /* every 4 s at 10 steps/s */
        m = STOP;
    } else {
        s = blocked >= 10 ? THANK : NO_SOUND;
        m = GO;
        blocked = 0;
    }
    char text[64];
    snprintf(text, sizeof text, "{\"sound\":%d,\"motion\":%d}", sound[s], motion[m]);
    json_out_raw(out, text);
    return 0;
}

int main(int argc, char **argv) {
    const policy hallway = {.scenario = "hallway", .observation_size = 508, .init = init, .step = step};
    return participant_main(argc, argv, &hallway);
}
