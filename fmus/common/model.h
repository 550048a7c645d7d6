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

#if defined(TWIN_FMI3)
/* The same model built as an FMI 3.0 FMU (its build defines TWIN_FMI3): model.h's names over model3.h and
 * fmi3_cs.c. Reals are Float64, Integers Int32, Enumerations Int64 and Booleans Boolean, the last two kept
 * in the model's C ints. */
#include "model3.h"

typedef fmi3Status fmi2Status;
#define fmi2OK fmi3OK
#define fmi2Warning fmi3Warning
#define fmi2Error fmi3Error

#define VAR_REAL(vr, name, causality, field) VAR(vr, name, TYPE_FLOAT64, causality, field)
#define VAR_INTEGER(vr, name, causality, field) VAR(vr, name, TYPE_INT32, causality, field)
#define VAR_ENUMERATION(vr, name, causality, field) \
    {vr, name, TYPE_INT64, causality, offsetof(ModelData, field), 1, STORED_AS_INT}
#define VAR_BOOLEAN(vr, name, causality, field) \
    {vr, name, TYPE_BOOLEAN, causality, offsetof(ModelData, field), 1, STORED_AS_INT}

#else

#include <stddef.h>

#include "fmi2Functions.h"
#include "config.h"

#define MODEL_MESSAGE_SIZE 512

/* An Enumeration is accessed as an Integer (fmi2GetInteger), as FMI 2.0 says. */
typedef enum { TYPE_REAL, TYPE_INTEGER, TYPE_BOOLEAN, TYPE_STRING } VariableType;

/* Parameters are fixed once initialization ends; inputs are set by the
 * master between steps; outputs are read only. */
typedef enum { CAUSALITY_PARAMETER, CAUSALITY_INPUT, CAUSALITY_OUTPUT } VariableCausality;

typedef struct {
    fmi2ValueReference vr;
    const char *name;
    VariableType type;
    VariableCausality causality;
    size_t offset;   /* of the value inside ModelData: double, int for Integer/Boolean, char[capacity] for String */
    size_t capacity; /* String: bytes of its buffer, terminator included */
} Variable;

#define VAR_REAL(vr, name, causality, field) {vr, name, TYPE_REAL, causality, offsetof(ModelData, field), 0}
#define VAR_INTEGER(vr, name, causality, field) {vr, name, TYPE_INTEGER, causality, offsetof(ModelData, field), 0}
#define VAR_BOOLEAN(vr, name, causality, field) {vr, name, TYPE_BOOLEAN, causality, offsetof(ModelData, field), 0}
#define VAR_ENUMERATION(vr, name, causality, field) VAR_INTEGER(vr, name, causality, field)
#define VAR_STRING(vr, name, causality, field) \
    {vr, name, TYPE_STRING, causality, offsetof(ModelData, field), sizeof(((ModelData *)0)->field)}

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

#endif /* TWIN_FMI3 */

#endif
