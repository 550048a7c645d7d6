/* The twin's participant protocol (docs/protocol.md) for an external policy, shared by the three clients:
 * the client configuration, the session, the queryable and liveliness token, init/step/terminate with the
 * run's identity and version 1, answering only the newest step, and rejoining a lost session. A client
 * gives the decisions (struct policy) and calls participant_main. */
#ifndef TWIN_PARTICIPANT_H
#define TWIN_PARTICIPANT_H

#include <stddef.h>

#include "json.h"

typedef struct {
    const char *scenario;    /* the one it plays, as init's config.scenario names it */
    size_t observation_size; /* the scenario's observation vector (33, 508, 52) */
    /* Reads init's config (the scenario's decision names and limits); 0, or -1 with a reason in why. */
    int (*init)(const json *config, char *why, size_t why_size);
    /* Writes a step's outputs object (the decision) into out from the inputs; 0, or -1 with a reason. */
    int (*step)(const double *observation, const json *inputs, json_out *out, char *why, size_t why_size);
} policy;

/* Runs the client: usage "NAME [--twin-id ID] [--wait SECONDS] [CONFIG]". Its exit code: 0 after
 * terminate, 1 an error (one line on stderr), 2 a usage mistake. */
int participant_main(int argc, char **argv, const policy *p);

/* The index of NAME in init's config list KEY (e.g. "motions"), or -1. */
int name_index(const json *config, const char *key, const char *name);

#endif
