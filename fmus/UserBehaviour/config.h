/* UserBehaviour: simulated people for the twin's scenarios, one behaviour
 * profile per scenario, chosen by the `scenario` parameter. Variables are
 * listed in variables.py, which generates modelDescription.xml and variables.c. */
#ifndef USER_BEHAVIOUR_CONFIG_H
#define USER_BEHAVIOUR_CONFIG_H

#include "hallway.h"
#include "home.h"
#include "reaching.h"
#include "rng.h"

#define MODEL_IDENTIFIER UserBehaviour
#define INSTANTIATION_TOKEN "{3f6c2a9e-7d41-4b8e-9a35-1c2d7e4f8b60}"

typedef enum { SCENARIO_REACHING = 1, SCENARIO_HALLWAY = 2, SCENARIO_HOME = 3 } Scenario;

typedef struct {
    int scenario;
    int seed;
    double control_period; /* seconds per behaviour step */
    Rng rng;
    Reaching reaching;
    Hallway hallway;
    Home home;
} ModelData;

#endif
