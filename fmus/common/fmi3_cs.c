/* Shared FMI 3.0 co-simulation glue, fmi2_cs.c's counterpart: the call-sequence state machine (without
 * event mode or clocks: the instance refuses eventModeUsed), value access of every FMI 3.0 type and of
 * arrays through the model's variable table, FMU state save/restore and logging. A call made in a state
 * the standard forbids returns fmi3Error with a logged reason; all instance data lives in the instance.
 */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model3.h"

typedef enum {
    STATE_INSTANTIATED = 0,
    STATE_INITIALIZATION_MODE,
    STATE_STEP_MODE,
    STATE_TERMINATED,
    STATE_ERROR,
} InstanceState;

#define IN(state) (1u << (state))
#define ANY_STATE 0xFFu

static const char *STATE_NAMES[] = {"instantiated", "initialization mode", "step mode", "terminated", "error"};
static const char *TYPE_NAMES[] = {"Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32",
                                   "UInt32", "Int64", "UInt64", "Boolean", "String", "Binary"};
static const size_t TYPE_SIZES[] = {sizeof(fmi3Float32), sizeof(fmi3Float64), sizeof(fmi3Int8), sizeof(fmi3UInt8),
                                    sizeof(fmi3Int16), sizeof(fmi3UInt16), sizeof(fmi3Int32), sizeof(fmi3UInt32),
                                    sizeof(fmi3Int64), sizeof(fmi3UInt64), sizeof(fmi3Boolean), 0, 0};

/* Everything an FMU state must capture. Plain data: saving is a copy. */
typedef struct {
    InstanceState state;
    double time;
    ModelData data;
} Snapshot;

typedef struct {
    char instance_name[128];
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback logger;
    fmi3Boolean logging_on;
    Snapshot s;
} Instance;

static void log_message(const Instance *inst, fmi3Status status, const char *category, const char *format, ...) {
    char text[MODEL_MESSAGE_SIZE];
    va_list args;
    if (!inst->logger) return;
    if (status == fmi3OK && !inst->logging_on) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    inst->logger(inst->environment, status, category, text);
}

#define LOG_ERROR(inst, ...) log_message((inst), fmi3Error, "logStatusError", __VA_ARGS__)

static int allowed(const Instance *inst, const char *function, unsigned int states) {
    if (states & IN(inst->s.state)) return 1;
    LOG_ERROR(inst, "%s must not be called in state '%s'", function, STATE_NAMES[inst->s.state]);
    return 0;
}

static const Variable *lookup(const Instance *inst, const char *function, fmi3ValueReference vr, VariableType type) {
    const Variable *v;
    if (vr >= MODEL_VARIABLE_COUNT) {
        LOG_ERROR(inst, "%s: unknown value reference %u", function, vr);
        return NULL;
    }
    v = &MODEL_VARIABLES[vr];
    if (v->type != type) {
        LOG_ERROR(inst, "%s: variable '%s' (value reference %u) is a %s, not a %s", function, v->name, vr,
                  TYPE_NAMES[v->type], TYPE_NAMES[type]);
        return NULL;
    }
    return v;
}

static int settable(const Instance *inst, const char *function, const Variable *v) {
    switch (v->causality) {
    case CAUSALITY_OUTPUT:
        LOG_ERROR(inst, "%s: variable '%s' is an output and cannot be set", function, v->name);
        return 0;
    case CAUSALITY_PARAMETER:
        if (inst->s.state == STATE_INSTANTIATED || inst->s.state == STATE_INITIALIZATION_MODE) return 1;
        LOG_ERROR(inst, "%s: parameter '%s' is fixed once initialization has ended", function, v->name);
        return 0;
    case CAUSALITY_INPUT:
        return 1;
    }
    return 0;
}

static char *field(Instance *inst, const Variable *v) { return (char *)&inst->s.data + v->offset; }

#define GETTABLE_STATES (IN(STATE_INITIALIZATION_MODE) | IN(STATE_STEP_MODE) | IN(STATE_TERMINATED) | IN(STATE_ERROR))
#define SETTABLE_STATES (IN(STATE_INSTANTIATED) | IN(STATE_INITIALIZATION_MODE) | IN(STATE_STEP_MODE))

/* Walks the value references, checking each against the type and the values array's length; `visit` copies
 * one variable's `count` elements starting at element `at`. */
typedef int (*Visit)(Instance *inst, const char *function, const Variable *v, size_t at, void *context);

static fmi3Status each(Instance *inst, const char *function, unsigned int states, int setting, VariableType type,
                       const fmi3ValueReference vr[], size_t nvr, size_t n_values, Visit visit, void *context) {
    size_t i, at = 0;
    if (!inst || !allowed(inst, function, states)) return fmi3Error;
    if (nvr > 0 && !vr) {
        LOG_ERROR(inst, "%s: null value references", function);
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, function, vr[i], type);
        if (!v || (setting && !settable(inst, function, v))) return fmi3Error;
        if (at + v->count > n_values) {
            LOG_ERROR(inst, "%s: %u values are too few for the variables asked for", function, (unsigned int)n_values);
            return fmi3Error;
        }
        if (!visit(inst, function, v, at, context)) return fmi3Error;
        at += v->count;
    }
    if (at != n_values) {
        LOG_ERROR(inst, "%s: %u values given for %u elements", function, (unsigned int)n_values, (unsigned int)at);
        return fmi3Error;
    }
    return fmi3OK;
}

static int copy_out(Instance *inst, const char *function, const Variable *v, size_t at, void *values) {
    size_t k;
    (void)function;
    if (v->capacity != STORED_AS_INT) {
        memcpy((char *)values + at * TYPE_SIZES[v->type], field(inst, v), v->count * TYPE_SIZES[v->type]);
        return 1;
    }
    for (k = 0; k < v->count; k++) {
        int stored = ((const int *)field(inst, v))[k];
        if (v->type == TYPE_BOOLEAN) ((fmi3Boolean *)values)[at + k] = stored != 0;
        else ((fmi3Int64 *)values)[at + k] = stored;
    }
    return 1;
}

static int copy_in(Instance *inst, const char *function, const Variable *v, size_t at, void *values) {
    size_t k;
    if (v->capacity != STORED_AS_INT) {
        memcpy(field(inst, v), (const char *)values + at * TYPE_SIZES[v->type], v->count * TYPE_SIZES[v->type]);
        return 1;
    }
    for (k = 0; k < v->count; k++) {
        if (v->type == TYPE_BOOLEAN) {
            ((int *)field(inst, v))[k] = ((const fmi3Boolean *)values)[at + k] ? 1 : 0;
            continue;
        }
        if (((const fmi3Int64 *)values)[at + k] < INT_MIN || ((const fmi3Int64 *)values)[at + k] > INT_MAX) {
            LOG_ERROR(inst, "%s: value for '%s' is out of range", function, v->name);
            return 0;
        }
        ((int *)field(inst, v))[k] = (int)((const fmi3Int64 *)values)[at + k];
    }
    return 1;
}

#define NUMERIC_ACCESS(Name, TYPE)                                                                             \
    fmi3Status fmi3Get##Name(fmi3Instance instance, const fmi3ValueReference valueReferences[],               \
                             size_t nValueReferences, fmi3##Name values[], size_t nValues) {                 \
        if (nValues > 0 && !values) return fmi3Error;                                                        \
        return each((Instance *)instance, "fmi3Get" #Name, GETTABLE_STATES, 0, TYPE, valueReferences,        \
                    nValueReferences, nValues, copy_out, values);                                            \
    }                                                                                                        \
    fmi3Status fmi3Set##Name(fmi3Instance instance, const fmi3ValueReference valueReferences[],               \
                             size_t nValueReferences, const fmi3##Name values[], size_t nValues) {           \
        if (nValues > 0 && !values) return fmi3Error;                                                        \
        return each((Instance *)instance, "fmi3Set" #Name, SETTABLE_STATES, 1, TYPE, valueReferences,        \
                    nValueReferences, nValues, copy_in, (void *)values);                                     \
    }

NUMERIC_ACCESS(Float32, TYPE_FLOAT32)
NUMERIC_ACCESS(Float64, TYPE_FLOAT64)
NUMERIC_ACCESS(Int8, TYPE_INT8)
NUMERIC_ACCESS(UInt8, TYPE_UINT8)
NUMERIC_ACCESS(Int16, TYPE_INT16)
NUMERIC_ACCESS(UInt16, TYPE_UINT16)
NUMERIC_ACCESS(Int32, TYPE_INT32)
NUMERIC_ACCESS(UInt32, TYPE_UINT32)
NUMERIC_ACCESS(Int64, TYPE_INT64)
NUMERIC_ACCESS(UInt64, TYPE_UINT64)
NUMERIC_ACCESS(Boolean, TYPE_BOOLEAN)

static int string_out(Instance *inst, const char *function, const Variable *v, size_t at, void *values) {
    size_t k;
    (void)function;
    for (k = 0; k < v->count; k++) ((fmi3String *)values)[at + k] = field(inst, v) + k * v->capacity;
    return 1;
}

static int string_in(Instance *inst, const char *function, const Variable *v, size_t at, void *values) {
    size_t k;
    for (k = 0; k < v->count; k++) {
        fmi3String text = ((const fmi3String *)values)[at + k];
        if (!text || strlen(text) >= v->capacity) {
            LOG_ERROR(inst, "%s: value for '%s' is null or longer than %u bytes", function, v->name,
                      (unsigned int)v->capacity - 1);
            return 0;
        }
        memcpy(field(inst, v) + k * v->capacity, text, strlen(text) + 1);
    }
    return 1;
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         fmi3String values[], size_t nValues) {
    if (nValues > 0 && !values) return fmi3Error;
    return each((Instance *)instance, "fmi3GetString", GETTABLE_STATES, 0, TYPE_STRING, valueReferences,
                nValueReferences, nValues, string_out, values);
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const fmi3String values[], size_t nValues) {
    if (nValues > 0 && !values) return fmi3Error;
    return each((Instance *)instance, "fmi3SetString", SETTABLE_STATES, 1, TYPE_STRING, valueReferences,
                nValueReferences, nValues, string_in, (void *)values);
}

typedef struct {
    size_t *sizes;
    fmi3Binary *values;
} BinaryArrays;

static int binary_out(Instance *inst, const char *function, const Variable *v, size_t at, void *context) {
    BinaryArrays *arrays = (BinaryArrays *)context;
    const ModelBinary *binary = (const ModelBinary *)field(inst, v);
    (void)function;
    arrays->sizes[at] = binary->size;
    arrays->values[at] = binary->bytes;
    return 1;
}

static int binary_in(Instance *inst, const char *function, const Variable *v, size_t at, void *context) {
    BinaryArrays *arrays = (BinaryArrays *)context;
    ModelBinary *binary = (ModelBinary *)field(inst, v);
    size_t size = arrays->sizes[at];
    if (size > MODEL_BINARY_CAPACITY || (size > 0 && !arrays->values[at])) {
        LOG_ERROR(inst, "%s: value for '%s' is null or longer than %u bytes", function, v->name,
                  (unsigned int)MODEL_BINARY_CAPACITY);
        return 0;
    }
    binary->size = size;
    if (size > 0) memcpy(binary->bytes, arrays->values[at], size);
    return 1;
}

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    BinaryArrays arrays = {valueSizes, values};
    if (nValues > 0 && (!values || !valueSizes)) return fmi3Error;
    return each((Instance *)instance, "fmi3GetBinary", GETTABLE_STATES, 0, TYPE_BINARY, valueReferences,
                nValueReferences, nValues, binary_out, &arrays);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    BinaryArrays arrays = {(size_t *)valueSizes, (fmi3Binary *)values};
    if (nValues > 0 && (!values || !valueSizes)) return fmi3Error;
    return each((Instance *)instance, "fmi3SetBinary", SETTABLE_STATES, 1, TYPE_BINARY, valueReferences,
                nValueReferences, nValues, binary_in, &arrays);
}

/* ---------------------------------------------------------------- lifecycle */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    Instance *inst = (Instance *)instance;
    (void)nCategories;
    (void)categories;
    if (!inst) return fmi3Error;
    inst->logging_on = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    Instance *inst = (Instance *)calloc(1, sizeof(Instance));
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    if (!inst) return NULL;
    snprintf(inst->instance_name, sizeof inst->instance_name, "%s", instanceName ? instanceName : "");
    inst->environment = instanceEnvironment;
    inst->logger = logMessage;
    inst->logging_on = loggingOn;
    if (eventModeUsed) {
        LOG_ERROR(inst, "fmi3InstantiateCoSimulation: this FMU has no event mode");
        free(inst);
        return NULL;
    }
    if (!instantiationToken || strcmp(instantiationToken, INSTANTIATION_TOKEN) != 0) {
        LOG_ERROR(inst, "fmi3InstantiateCoSimulation: instantiation token '%s' does not match this FMU's '%s'",
                  instantiationToken ? instantiationToken : "(null)", INSTANTIATION_TOKEN);
        free(inst);
        return NULL;
    }
    inst->s.state = STATE_INSTANTIATED;
    model_set_defaults(&inst->s.data);
    return inst;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    Instance *inst = (Instance *)instance;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!inst || !allowed(inst, "fmi3EnterInitializationMode", IN(STATE_INSTANTIATED))) return fmi3Error;
    inst->s.time = startTime;
    inst->s.state = STATE_INITIALIZATION_MODE;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    Instance *inst = (Instance *)instance;
    char message[MODEL_MESSAGE_SIZE] = "";
    if (!inst || !allowed(inst, "fmi3ExitInitializationMode", IN(STATE_INITIALIZATION_MODE))) return fmi3Error;
    if (model_initialize(&inst->s.data, message) != fmi3OK) {
        LOG_ERROR(inst, "fmi3ExitInitializationMode: %s", message);
        return fmi3Error;
    }
    inst->s.state = STATE_STEP_MODE;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    Instance *inst = (Instance *)instance;
    if (!inst || !allowed(inst, "fmi3Terminate", IN(STATE_STEP_MODE) | IN(STATE_ERROR))) return fmi3Error;
    inst->s.state = STATE_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    Instance *inst = (Instance *)instance;
    if (!inst) return fmi3Error;
    memset(&inst->s, 0, sizeof inst->s);
    inst->s.state = STATE_INSTANTIATED;
    model_set_defaults(&inst->s.data);
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    Instance *inst = (Instance *)instance;
    char message[MODEL_MESSAGE_SIZE] = "";
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!inst || !allowed(inst, "fmi3DoStep", IN(STATE_STEP_MODE))) return fmi3Error;
    if (!(communicationStepSize > 0.0) || !isfinite(communicationStepSize)) {
        LOG_ERROR(inst, "fmi3DoStep: communication step size must be positive, got %g", communicationStepSize);
        return fmi3Error;
    }
    if (fabs(currentCommunicationPoint - inst->s.time) > 1e-9 * fmax(1.0, fabs(inst->s.time))) {
        LOG_ERROR(inst, "fmi3DoStep: communication point %.17g does not match the FMU's time %.17g",
                  currentCommunicationPoint, inst->s.time);
        return fmi3Error;
    }
    if (model_do_step(&inst->s.data, currentCommunicationPoint, communicationStepSize, message) != fmi3OK) {
        LOG_ERROR(inst, "fmi3DoStep at t=%g: %s", currentCommunicationPoint, message);
        inst->s.state = STATE_ERROR;
        return fmi3Error;
    }
    /* From the master's communication point, not accumulated: the FMU's clock never drifts from its ticks. */
    inst->s.time = currentCommunicationPoint + communicationStepSize;
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = inst->s.time;
    return fmi3OK;
}

/* ---------------------------------------------------------------- FMU state */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    Instance *inst = (Instance *)instance;
    if (!inst || !FMUState) return fmi3Error;
    if (!*FMUState) *FMUState = malloc(sizeof(Snapshot));
    if (!*FMUState) return fmi3Error;
    memcpy(*FMUState, &inst->s, sizeof(Snapshot));
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    Instance *inst = (Instance *)instance;
    if (!inst || !FMUState) return fmi3Error;
    memcpy(&inst->s, FMUState, sizeof(Snapshot));
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    (void)instance;
    if (FMUState && *FMUState) {
        free(*FMUState);
        *FMUState = NULL;
    }
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    (void)FMUState;
    if (!instance || !size) return fmi3Error;
    *size = sizeof(Snapshot);
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    if (!instance || !FMUState || !serializedState || size < sizeof(Snapshot)) return fmi3Error;
    memcpy(serializedState, FMUState, sizeof(Snapshot));
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    if (!instance || !serializedState || !FMUState || size != sizeof(Snapshot)) return fmi3Error;
    if (!*FMUState) *FMUState = malloc(sizeof(Snapshot));
    if (!*FMUState) return fmi3Error;
    memcpy(*FMUState, serializedState, sizeof(Snapshot));
    return fmi3OK;
}

/* ---------------------------------------------------------------- not provided
 * Model exchange, scheduled execution, event mode, clocks and derivatives: every one logs why and returns
 * fmi3Error (the importer needs the symbols; this FMU declares none of these capabilities). */

static fmi3Status not_provided(fmi3Instance instance, const char *function) {
    if (instance) LOG_ERROR((Instance *)instance, "%s: not provided by this co-simulation FMU", function);
    return fmi3Error;
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter" /* the stubs below look at no argument but the instance */

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) { return NULL; }
fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) { return NULL; }
fmi3Status fmi3EnterEventMode(fmi3Instance instance) { return not_provided(instance, "fmi3EnterEventMode"); }
fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Clock values[]) { return not_provided(instance, "fmi3GetClock"); }
fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Clock values[]) { return not_provided(instance, "fmi3SetClock"); }
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    return not_provided(instance, "fmi3GetNumberOfVariableDependencies");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    return not_provided(instance, "fmi3GetVariableDependencies");
}
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    return not_provided(instance, "fmi3GetDirectionalDerivative");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    return not_provided(instance, "fmi3GetAdjointDerivative");
}
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    return not_provided(instance, "fmi3EnterConfigurationMode");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    return not_provided(instance, "fmi3ExitConfigurationMode");
}
fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    return not_provided(instance, "fmi3GetIntervalDecimal");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    return not_provided(instance, "fmi3GetIntervalFraction");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[]) {
    return not_provided(instance, "fmi3GetShiftDecimal");
}
fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    return not_provided(instance, "fmi3GetShiftFraction");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[]) {
    return not_provided(instance, "fmi3SetIntervalDecimal");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    return not_provided(instance, "fmi3SetIntervalFraction");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[]) {
    return not_provided(instance, "fmi3SetShiftDecimal");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    return not_provided(instance, "fmi3SetShiftFraction");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    return not_provided(instance, "fmi3EvaluateDiscreteStates");
}
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    return not_provided(instance, "fmi3UpdateDiscreteStates");
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    return not_provided(instance, "fmi3EnterContinuousTimeMode");
}
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    return not_provided(instance, "fmi3CompletedIntegratorStep");
}
fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) { return not_provided(instance, "fmi3SetTime"); }
fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    return not_provided(instance, "fmi3SetContinuousStates");
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    return not_provided(instance, "fmi3GetContinuousStateDerivatives");
}
fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    return not_provided(instance, "fmi3GetEventIndicators");
}
fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
    return not_provided(instance, "fmi3GetContinuousStates");
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
    return not_provided(instance, "fmi3GetNominalsOfContinuousStates");
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    return not_provided(instance, "fmi3GetNumberOfEventIndicators");
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    return not_provided(instance, "fmi3GetNumberOfContinuousStates");
}
fmi3Status fmi3EnterStepMode(fmi3Instance instance) { return not_provided(instance, "fmi3EnterStepMode"); }
fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    return not_provided(instance, "fmi3GetOutputDerivatives");
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    return not_provided(instance, "fmi3ActivateModelPartition");
}

#pragma GCC diagnostic pop
