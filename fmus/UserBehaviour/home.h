/* Home profile: a person at home with a service robot, after the home-assistant
 * study (sections 3-4): hidden intents that change as a Markov chain, five
 * behaviour categories, multimodal observations with noise and missing
 * modalities, and sparse feedback at three sparsity levels.
 *
 * A request exists while the person is in category request_help or urgent;
 * its kind follows the intent (navigation instruction: "go to the kitchen";
 * information request: a question on one of the topics; action request: bring
 * an object) and its target is drawn when the request begins. The person
 * stays in user_room; the robot sees their face only from inside that room.
 */
#ifndef TWIN_HOME_H
#define TWIN_HOME_H

#include "rng.h"

#define HOME_INTENTS 3
#define HOME_CATEGORIES 5
#define HOME_ROOMS 5
#define HOME_OBJECTS 4
#define HOME_TOPICS 4
#define HOME_TARGETS 5 /* slots of the embedding's target code: max(rooms, objects, topics) */
#define HOME_EMBEDDING (HOME_INTENTS + HOME_TARGETS + 1)
#define HOME_AUS 7

typedef enum { INTENT_NAVIGATION = 0, INTENT_INFORMATION, INTENT_ACTION } HomeIntent;
typedef enum { CATEGORY_REQUEST_HELP = 0, CATEGORY_IDLE, CATEGORY_URGENT, CATEGORY_CHATTING, CATEGORY_BUSY } HomeCategory;
typedef enum {
    ACTION_NONE = 0, ACTION_WAIT, ACTION_ANSWER, ACTION_ACKNOWLEDGE, ACTION_CLARIFY, ACTION_CHAT,
    ACTION_NOD, ACTION_WAVE, ACTION_POINT, ACTION_NAVIGATE, ACTION_PICK, ACTION_PLACE
} HomeActionKind;
typedef enum { SPARSITY_LIGHT = 0, SPARSITY_MODERATE, SPARSITY_HEAVY } HomeSparsity;

typedef struct {
    double intent_transition[HOME_INTENTS][HOME_INTENTS];       /* per behaviour step, rows sum to 1 */
    double category_transition[HOME_CATEGORIES][HOME_CATEGORIES];
    int sparsity;
    double drop_probability[3];        /* P(feedback of a step is lost) for light, moderate, heavy */
    int user_room;
    int object_room[HOME_OBJECTS];
    double speech_noise, face_noise, semantic_noise;          /* scale of the observation noise */
    double speech_dropout, face_dropout, semantic_dropout;    /* P(modality lost although available) */
    double speak_interval, urgent_speak_interval;             /* s between repetitions of a pending request */
    double idle_threshold;                                    /* s of robot inactivity on a pending request */
} HomeParameters;

typedef struct {
    int robot_room, robot_near_user, robot_holding, placed_object, collision;
    int action_kind, action_arg, action_done; /* the robot's current action; done on the step it finishes */
} HomeInputs;

typedef struct {
    int speech_missing;
    double pitch, energy, speaking_rate, speech_emotion;
    int face_missing;
    double au[HOME_AUS]; /* AU1, AU2, AU4, AU6, AU12, AU15, AU25 intensities, 0-5 */
    int semantic_missing;
    double embedding[HOME_EMBEDDING];
    double semantic_sentiment;
    /* Sparse feedback. Emotional positivity is the robot's own fused reading of the three
     * emotion channels above, on the steps the feedback arrives. */
    int feedback_present, feedback_success, feedback_idle;
    double feedback_load_change;
    /* ground truth, for evaluation and training labels only */
    int intent, category, request_active, request_target;
    double valence, load;
    int tasks_requested[HOME_INTENTS], tasks_completed[HOME_INTENTS];
    int intent_changes, step_count;
} HomeOutputs;

typedef struct {
    HomeParameters p;
    HomeInputs in;
    HomeOutputs out;
    double speaking_left, since_spoke, inactive_time, load_at_feedback;
    int succeeded;
} Home;

int home_initialize(Home *h, Rng *rng, double dt, char *message, int message_size);
void home_step(Home *h, Rng *rng, double dt, int fresh_inputs);

#endif
