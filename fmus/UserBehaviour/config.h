/* UserBehaviour: simulated people for the twin's scenarios, one behaviour
 * profile per scenario, chosen by the `scenario` parameter. */
#ifndef USER_BEHAVIOUR_CONFIG_H
#define USER_BEHAVIOUR_CONFIG_H

#include "reaching.h"
#include "rng.h"

#define MODEL_IDENTIFIER UserBehaviour
#define INSTANTIATION_TOKEN "{3f6c2a9e-7d41-4b8e-9a35-1c2d7e4f8b60}"

typedef enum { SCENARIO_REACHING = 1 } Scenario;

typedef struct {
    int scenario;
    int seed;
    double control_period; /* seconds per behaviour step */
    Rng rng;
    Reaching reaching;
} ModelData;

#endif
