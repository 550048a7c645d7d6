/* Types3: every FMI 3.0 variable type, scalar and array, fed through with a change each step. A model
 * with nothing to model, made to check that twin exchanges, records and sets each type as FMPy does. */
#ifndef TYPES3_CONFIG_H
#define TYPES3_CONFIG_H

#include <stdbool.h>
#include <stdint.h>

#define MODEL_IDENTIFIER Types3
#define INSTANTIATION_TOKEN "{5b0d3f6e-9a41-4c2e-8f7d-2e6c1a9b3d58}"
#define TEXT_SIZE 64

typedef struct {
    double gain;
    float float32_in, float32_out;
    double float64_in, float64_out;
    int8_t int8_in, int8_out;
    uint8_t uint8_in, uint8_out;
    int16_t int16_in, int16_out;
    uint16_t uint16_in, uint16_out;
    int32_t int32_in, int32_out;
    uint32_t uint32_in, uint32_out;
    int64_t int64_in, int64_out;
    uint64_t uint64_in, uint64_out;
    bool boolean_in, boolean_out;
    int64_t enumeration_in, enumeration_out;
    char string_in[TEXT_SIZE], string_out[TEXT_SIZE];
    ModelBinary binary_in, binary_out;
    double vector_in[3], vector_out[3];
    int32_t matrix_in[2][2], matrix_out[2][2];
    uint64_t steps;
    double time;
} ModelData;

#endif
