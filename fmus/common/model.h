/* The contract between the shared FMI 2.0 co-simulation glue (fmi2_cs.c) and a model.
 *
 * A model supplies, in its config.h, the model identifier, its instantiation
 * token, a plain-data ModelData struct (no pointers, so an FMU state is a copy
 * of it) and, in its model.c, a variable table plus four functions. The glue
 * owns everything FMI: the call-sequence state machine, value access through
 * the table, FMU state save/restore, logging.
 */
#ifndef TWIN_MODEL_H
#define TWIN_MODEL_H

#include <stddef.h>

#include "fmi2Functions.h"
#include "config.h"

#define MODEL_MESSAGE_SIZE 512

typedef enum { TYPE_REAL, TYPE_INTEGER, TYPE_BOOLEAN } VariableType;

/* Parameters are fixed once initialization ends; inputs are set by the
 * master between steps; outputs are read only. */
typedef enum { CAUSALITY_PARAMETER, CAUSALITY_INPUT, CAUSALITY_OUTPUT } VariableCausality;

typedef struct {
    fmi2ValueReference vr;
    const char *name;
    VariableType type;
    VariableCausality causality;
    size_t offset; /* of the value inside ModelData: double, or int for Integer/Boolean */
} Variable;

#define VAR_REAL(vr, name, causality, field) {vr, name, TYPE_REAL, causality, offsetof(ModelData, field)}
#define VAR_INTEGER(vr, name, causality, field) {vr, name, TYPE_INTEGER, causality, offsetof(ModelData, field)}
#define VAR_BOOLEAN(vr, name, causality, field) {vr, name, TYPE_BOOLEAN, causality, offsetof(ModelData, field)}

/* Value references are the table's indices: variables[vr].vr == vr. */
extern const Variable MODEL_VARIABLES[];
extern const size_t MODEL_VARIABLE_COUNT;

/* Sets every variable to its start value (the same values modelDescription.xml declares). */
void model_set_defaults(ModelData *m);

/* Called when initialization mode ends: check parameters, seed generators,
 * compute initial outputs. On error write a one-line reason to message. */
fmi2Status model_initialize(ModelData *m, char *message);

/* Advances the model over [time, time + h]. On error write a reason to message. */
fmi2Status model_do_step(ModelData *m, double time, double h, char *message);

#endif
