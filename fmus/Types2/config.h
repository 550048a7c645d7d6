/* Types2: every FMI 2.0 variable type fed through with a change each step. A model with nothing to
 * model, made to check that twin exchanges, records and sets each type as FMPy does. */
#ifndef TYPES2_CONFIG_H
#define TYPES2_CONFIG_H

#define MODEL_IDENTIFIER Types2
#define INSTANTIATION_TOKEN "{c2a94e17-6d3b-4f80-a5e9-81b7d04f6c23}"
#define TEXT_SIZE 64

typedef struct {
    double gain;
    double real_in, real_out;
    int integer_in, integer_out;
    int boolean_in, boolean_out;
    int enumeration_in, enumeration_out;
    char string_in[TEXT_SIZE], string_out[TEXT_SIZE];
    int steps;
} ModelData;

#endif
