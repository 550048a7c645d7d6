/* Types2: each output is its input changed by the step count, so that every type's values move over a run:
 *   Real:     out = gain * in + time        Integer: out = in + steps
 *   Boolean:  out = in XOR (steps odd)      Enumeration (1 idle, 2 busy, 3 done): out = 1 + (in - 1 + steps) mod 3
 *   String:   out = "<in> #<steps>"
 */
#include <stdio.h>
#include <string.h>

#include "model.h"

enum {
    VR_GAIN, VR_REAL_IN, VR_REAL_OUT, VR_INTEGER_IN, VR_INTEGER_OUT, VR_BOOLEAN_IN, VR_BOOLEAN_OUT,
    VR_ENUMERATION_IN, VR_ENUMERATION_OUT, VR_STRING_IN, VR_STRING_OUT, VR_STEPS,
};

const Variable MODEL_VARIABLES[] = {
    VAR_REAL(VR_GAIN, "gain", CAUSALITY_PARAMETER, gain),
    VAR_REAL(VR_REAL_IN, "Real_in", CAUSALITY_INPUT, real_in),
    VAR_REAL(VR_REAL_OUT, "Real_out", CAUSALITY_OUTPUT, real_out),
    VAR_INTEGER(VR_INTEGER_IN, "Integer_in", CAUSALITY_INPUT, integer_in),
    VAR_INTEGER(VR_INTEGER_OUT, "Integer_out", CAUSALITY_OUTPUT, integer_out),
    VAR_BOOLEAN(VR_BOOLEAN_IN, "Boolean_in", CAUSALITY_INPUT, boolean_in),
    VAR_BOOLEAN(VR_BOOLEAN_OUT, "Boolean_out", CAUSALITY_OUTPUT, boolean_out),
    VAR_INTEGER(VR_ENUMERATION_IN, "Enumeration_in", CAUSALITY_INPUT, enumeration_in),
    VAR_INTEGER(VR_ENUMERATION_OUT, "Enumeration_out", CAUSALITY_OUTPUT, enumeration_out),
    VAR_STRING(VR_STRING_IN, "String_in", CAUSALITY_INPUT, string_in),
    VAR_STRING(VR_STRING_OUT, "String_out", CAUSALITY_OUTPUT, string_out),
    VAR_INTEGER(VR_STEPS, "steps", CAUSALITY_OUTPUT, steps),
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_defaults(ModelData *m) {
    memset(m, 0, sizeof *m);
    m->gain = 2.0;
    m->real_in = 0.25;
    m->integer_in = -32;
    m->boolean_in = 1;
    m->enumeration_in = 1;
    strcpy(m->string_in, "hello");
}

static void evaluate(ModelData *m, double time) {
    m->real_out = m->gain * m->real_in + time;
    m->integer_out = m->integer_in + m->steps;
    m->boolean_out = (m->boolean_in != 0) != (m->steps % 2 == 1);
    m->enumeration_out = 1 + (m->enumeration_in - 1 + m->steps % 3) % 3;
    snprintf(m->string_out, sizeof m->string_out, "%.40s #%d", m->string_in, m->steps);
}

static fmi2Status check(const ModelData *m, char *message) {
    if (m->enumeration_in >= 1 && m->enumeration_in <= 3) return fmi2OK;
    snprintf(message, MODEL_MESSAGE_SIZE, "Enumeration_in must be 1, 2 or 3, got %d", m->enumeration_in);
    return fmi2Error;
}

fmi2Status model_initialize(ModelData *m, char *message) {
    if (check(m, message) != fmi2OK) return fmi2Error;
    m->steps = 0;
    evaluate(m, 0.0);
    return fmi2OK;
}

fmi2Status model_do_step(ModelData *m, double time, double h, char *message) {
    if (check(m, message) != fmi2OK) return fmi2Error;
    m->steps++;
    evaluate(m, time + h);
    return fmi2OK;
}
