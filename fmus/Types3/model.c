/* Types3: each output is its input changed by the step count, so that every type's values move over a
 * run and a wrong type, order or element shows in the results:
 *   numbers:  out = in + steps (floats: gain * in + time), arrays element by element, matrix row-major
 *   Boolean:  out = in XOR (steps odd)
 *   Enumeration (1 idle, 2 busy, 3 done): out = 1 + (in - 1 + steps) mod 3
 *   String:   out = "<in> #<steps>"
 *   Binary:   out = in's bytes reversed, then one byte steps mod 256
 */
#include <stdio.h>
#include <string.h>

#include "model3.h"

enum {
    VR_GAIN, VR_FLOAT32_IN, VR_FLOAT32_OUT, VR_FLOAT64_IN, VR_FLOAT64_OUT, VR_INT8_IN, VR_INT8_OUT, VR_UINT8_IN,
    VR_UINT8_OUT, VR_INT16_IN, VR_INT16_OUT, VR_UINT16_IN, VR_UINT16_OUT, VR_INT32_IN, VR_INT32_OUT, VR_UINT32_IN,
    VR_UINT32_OUT, VR_INT64_IN, VR_INT64_OUT, VR_UINT64_IN, VR_UINT64_OUT, VR_BOOLEAN_IN, VR_BOOLEAN_OUT,
    VR_ENUMERATION_IN, VR_ENUMERATION_OUT, VR_STRING_IN, VR_STRING_OUT, VR_BINARY_IN, VR_BINARY_OUT,
    VR_VECTOR_IN, VR_VECTOR_OUT, VR_MATRIX_IN, VR_MATRIX_OUT, VR_STEPS, VR_TIME,
};

#define P CAUSALITY_PARAMETER
#define I CAUSALITY_INPUT
#define O CAUSALITY_OUTPUT

const Variable MODEL_VARIABLES[] = {
    VAR(VR_GAIN, "gain", TYPE_FLOAT64, P, gain),
    VAR(VR_FLOAT32_IN, "Float32_in", TYPE_FLOAT32, I, float32_in),
    VAR(VR_FLOAT32_OUT, "Float32_out", TYPE_FLOAT32, O, float32_out),
    VAR(VR_FLOAT64_IN, "Float64_in", TYPE_FLOAT64, I, float64_in),
    VAR(VR_FLOAT64_OUT, "Float64_out", TYPE_FLOAT64, O, float64_out),
    VAR(VR_INT8_IN, "Int8_in", TYPE_INT8, I, int8_in),
    VAR(VR_INT8_OUT, "Int8_out", TYPE_INT8, O, int8_out),
    VAR(VR_UINT8_IN, "UInt8_in", TYPE_UINT8, I, uint8_in),
    VAR(VR_UINT8_OUT, "UInt8_out", TYPE_UINT8, O, uint8_out),
    VAR(VR_INT16_IN, "Int16_in", TYPE_INT16, I, int16_in),
    VAR(VR_INT16_OUT, "Int16_out", TYPE_INT16, O, int16_out),
    VAR(VR_UINT16_IN, "UInt16_in", TYPE_UINT16, I, uint16_in),
    VAR(VR_UINT16_OUT, "UInt16_out", TYPE_UINT16, O, uint16_out),
    VAR(VR_INT32_IN, "Int32_in", TYPE_INT32, I, int32_in),
    VAR(VR_INT32_OUT, "Int32_out", TYPE_INT32, O, int32_out),
    VAR(VR_UINT32_IN, "UInt32_in", TYPE_UINT32, I, uint32_in),
    VAR(VR_UINT32_OUT, "UInt32_out", TYPE_UINT32, O, uint32_out),
    VAR(VR_INT64_IN, "Int64_in", TYPE_INT64, I, int64_in),
    VAR(VR_INT64_OUT, "Int64_out", TYPE_INT64, O, int64_out),
    VAR(VR_UINT64_IN, "UInt64_in", TYPE_UINT64, I, uint64_in),
    VAR(VR_UINT64_OUT, "UInt64_out", TYPE_UINT64, O, uint64_out),
    VAR(VR_BOOLEAN_IN, "Boolean_in", TYPE_BOOLEAN, I, boolean_in),
    VAR(VR_BOOLEAN_OUT, "Boolean_out", TYPE_BOOLEAN, O, boolean_out),
    VAR(VR_ENUMERATION_IN, "Enumeration_in", TYPE_INT64, I, enumeration_in),
    VAR(VR_ENUMERATION_OUT, "Enumeration_out", TYPE_INT64, O, enumeration_out),
    VAR_STRING(VR_STRING_IN, "String_in", I, string_in),
    VAR_STRING(VR_STRING_OUT, "String_out", O, string_out),
    VAR_BINARY(VR_BINARY_IN, "Binary_in", I, binary_in),
    VAR_BINARY(VR_BINARY_OUT, "Binary_out", O, binary_out),
    VAR_ARRAY(VR_VECTOR_IN, "vector_in", TYPE_FLOAT64, I, vector_in),
    VAR_ARRAY(VR_VECTOR_OUT, "vector_out", TYPE_FLOAT64, O, vector_out),
    {VR_MATRIX_IN, "matrix_in", TYPE_INT32, I, offsetof(ModelData, matrix_in), 4, 0},
    {VR_MATRIX_OUT, "matrix_out", TYPE_INT32, O, offsetof(ModelData, matrix_out), 4, 0},
    VAR(VR_STEPS, "steps", TYPE_UINT64, O, steps),
    VAR(VR_TIME, "time", TYPE_FLOAT64, O, time), /* the independent variable: read, never set */
};
const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];

void model_set_defaults(ModelData *m) {
    memset(m, 0, sizeof *m);
    m->gain = 2.0;
    m->float32_in = 0.5f;
    m->float64_in = 0.25;
    m->int8_in = -8;
    m->uint8_in = 8;
    m->int16_in = -16;
    m->uint16_in = 16;
    m->int32_in = -32;
    m->uint32_in = 32;
    m->int64_in = -64;
    m->uint64_in = 64;
    m->boolean_in = true;
    m->enumeration_in = 1;
    strcpy(m->string_in, "hello");
    m->binary_in.size = 3;
    m->binary_in.bytes[0] = 0x01;
    m->binary_in.bytes[1] = 0x02;
    m->binary_in.bytes[2] = 0x03;
    m->vector_in[0] = 1.0;
    m->vector_in[1] = 2.0;
    m->vector_in[2] = 3.0;
    m->matrix_in[0][0] = 11;
    m->matrix_in[0][1] = 12;
    m->matrix_in[1][0] = 21;
    m->matrix_in[1][1] = 22;
}

/* The outputs at `time`, after `steps` steps. */
static void evaluate(ModelData *m, double time) {
    const uint64_t n = m->steps;
    size_t i, j;
    m->time = time;
    m->float32_out = (float)(m->gain * m->float32_in + time);
    m->float64_out = m->gain * m->float64_in + time;
    m->int8_out = (int8_t)(m->int8_in + (int)(n % 100));
    m->uint8_out = (uint8_t)(m->uint8_in + n);
    m->int16_out = (int16_t)(m->int16_in + (int)(n % 10000));
    m->uint16_out = (uint16_t)(m->uint16_in + n);
    m->int32_out = m->int32_in + (int32_t)(n % 1000000);
    m->uint32_out = m->uint32_in + (uint32_t)n;
    m->int64_out = m->int64_in + (int64_t)n;
    m->uint64_out = m->uint64_in + n;
    m->boolean_out = m->boolean_in != (n % 2 == 1);
    m->enumeration_out = 1 + (m->enumeration_in - 1 + (int64_t)(n % 3)) % 3;
    snprintf(m->string_out, sizeof m->string_out, "%.40s #%llu", m->string_in, (unsigned long long)n);
    m->binary_out.size = m->binary_in.size < MODEL_BINARY_CAPACITY ? m->binary_in.size + 1 : MODEL_BINARY_CAPACITY;
    for (i = 0; i + 1 < m->binary_out.size; i++) m->binary_out.bytes[i] = m->binary_in.bytes[m->binary_in.size - 1 - i];
    m->binary_out.bytes[m->binary_out.size - 1] = (fmi3Byte)(n % 256);
    for (i = 0; i < 3; i++) m->vector_out[i] = m->gain * m->vector_in[i] * (double)(i + 1) + time;
    for (i = 0; i < 2; i++)
        for (j = 0; j < 2; j++) m->matrix_out[i][j] = m->matrix_in[i][j] + (int32_t)(n % 1000000);
}

fmi3Status model_initialize(ModelData *m, char *message) {
    if (m->enumeration_in < 1 || m->enumeration_in > 3) {
        snprintf(message, MODEL_MESSAGE_SIZE, "Enumeration_in must be 1, 2 or 3, got %lld", (long long)m->enumeration_in);
        return fmi3Error;
    }
    m->steps = 0;
    evaluate(m, 0.0);
    return fmi3OK;
}

fmi3Status model_do_step(ModelData *m, double time, double h, char *message) {
    if (m->enumeration_in < 1 || m->enumeration_in > 3) {
        snprintf(message, MODEL_MESSAGE_SIZE, "Enumeration_in must be 1, 2 or 3, got %lld", (long long)m->enumeration_in);
        return fmi3Error;
    }
    m->steps++;
    evaluate(m, time + h);
    return fmi3OK;
}
