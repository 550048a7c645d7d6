/* The contract between the shared FMI 3.0 co-simulation glue (fmi3_cs.c) and a model: model.h's, widened
 * to FMI 3.0's types and arrays.
 *
 * A model supplies, in its config.h, the model identifier, its instantiation token and a plain-data
 * ModelData struct (no pointers, so an FMU state is a copy of it: strings and binaries live in fixed-size
 * buffers inside it) and, in its model.c, a variable table plus three functions. The glue owns everything
 * FMI: the call-sequence state machine, value access through the table (an array variable is `count`
 * consecutive elements of its type, serialized row-major as FMI 3.0 says), FMU state save/restore, logging.
 * The FMI 3.0 headers come from the importer (FMPy ships them); a source FMU need not carry them.
 */
#ifndef TWIN_MODEL3_H
#define TWIN_MODEL3_H

#include <stddef.h>

#include "fmi3Functions.h"

/* A Binary value: its length and a buffer of fixed capacity. */
#define MODEL_BINARY_CAPACITY 64
typedef struct {
    size_t size;
    fmi3Byte bytes[MODEL_BINARY_CAPACITY];
} ModelBinary;

#include "config.h" /* after ModelBinary, which its ModelData may use */

#define MODEL_MESSAGE_SIZE 512

/* Enumerations are accessed as Int64 (fmi3GetInt64), as FMI 3.0 says. */
typedef enum {
    TYPE_FLOAT32, TYPE_FLOAT64, TYPE_INT8, TYPE_UINT8, TYPE_INT16, TYPE_UINT16, TYPE_INT32, TYPE_UINT32,
    TYPE_INT64, TYPE_UINT64, TYPE_BOOLEAN, TYPE_STRING, TYPE_BINARY, TYPE_COUNT
} VariableType;

typedef enum { CAUSALITY_PARAMETER, CAUSALITY_INPUT, CAUSALITY_OUTPUT } VariableCausality;


typedef struct {
    fmi3ValueReference vr;
    const char *name;
    VariableType type;
    VariableCausality causality;
    size_t offset;   /* of the first element inside ModelData */
    size_t count;    /* elements: 1 for a scalar */
    size_t capacity; /* String: bytes of its buffer, terminator included; Boolean, Int64: STORED_AS_INT or 0 */
} Variable;

/* A Boolean or an Int64 (an Enumeration's) kept in a C int: models written for model.h, built as FMI 3.0. */
#define STORED_AS_INT ((size_t)-1)

/* Storage: each numeric type and Boolean as its fmi3 type (fmi3Boolean is C's bool); a String element as
 * char[capacity] (scalars only); a Binary as ModelBinary (scalars only). */
#define VAR(vr, name, type, causality, field) {vr, name, type, causality, offsetof(ModelData, field), 1, 0}
#define VAR_ARRAY(vr, name, type, causality, field) \
    {vr, name, type, causality, offsetof(ModelData, field), sizeof(((ModelData *)0)->field) / sizeof(((ModelData *)0)->field[0]), 0}
#define VAR_STRING(vr, name, causality, field) \
    {vr, name, TYPE_STRING, causality, offsetof(ModelData, field), 1, sizeof(((ModelData *)0)->field)}
#define VAR_BINARY(vr, name, causality, field) {vr, name, TYPE_BINARY, causality, offsetof(ModelData, field), 1, 0}

/* Value references are the table's indices: variables[vr].vr == vr. */
extern const Variable MODEL_VARIABLES[];
extern const size_t MODEL_VARIABLE_COUNT;

/* Sets every variable to its start value (the same values modelDescription.xml declares). */
void model_set_defaults(ModelData *m);

/* Called when initialization mode ends: check parameters, compute initial outputs. On error write a one-line
 * reason to message. */
fmi3Status model_initialize(ModelData *m, char *message);

/* Advances the model over [time, time + h]. On error write a reason to message. */
fmi3Status model_do_step(ModelData *m, double time, double h, char *message);

#endif
