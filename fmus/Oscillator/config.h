/* Oscillator: a damped mass-spring system driven by an input force. A
 * second, independent FMU with a closed-form solution, used to check that the
 * master co-simulates any FMI 2.0 FMU, not only UserBehaviour. */
#ifndef OSCILLATOR_CONFIG_H
#define OSCILLATOR_CONFIG_H

#define MODEL_IDENTIFIER Oscillator
#define INSTANTIATION_TOKEN "{a8d5e3c1-42f7-4e0b-b9d6-5f1e2c3a7b94}"

typedef struct {
    double mass, stiffness, damping, x0, v0, max_substep;
    double force;
    double x, v, a;
    int substeps;
} ModelData;

#endif
