/* Shared FMI 2.0 co-simulation glue: the call-sequence state machine, value
 * access through the model's variable table, FMU state save/restore and
 * logging. Every call made in a state the standard forbids returns fmi2Error
 * with a logged reason and leaves the instance as it was; all instance data
 * lives in the instance, so any number of instances can coexist.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"

typedef enum {
    STATE_INSTANTIATED = 0,
    STATE_INITIALIZATION_MODE,
    STATE_STEP_COMPLETE,
    STATE_TERMINATED,
    STATE_ERROR,
} InstanceState;

#define IN(state) (1u << (state))
#define ANY_STATE 0xFFu

static const char *STATE_NAMES[] = {
    "instantiated", "initialization mode", "step complete", "terminated", "error",
};

/* Everything an FMU state must capture. Plain data: saving is a copy. */
typedef struct {
    InstanceState state;
    double time;
    ModelData data;
} Snapshot;

typedef struct {
    char instance_name[128];
    fmi2CallbackFunctions callbacks;
    fmi2Boolean logging_on;
    Snapshot s;
} Instance;

#define SERIAL_MAGIC 0x4E495754u /* "TWIN" */
#define SERIAL_VERSION 1u

typedef struct {
    unsigned int magic;
    unsigned int version;
    unsigned int size;
} SerialHeader;

static void *allocate(const fmi2CallbackFunctions *cb, size_t n) {
    if (cb && cb->allocateMemory) return cb->allocateMemory(n, 1);
    return calloc(n, 1);
}

static void release(const fmi2CallbackFunctions *cb, void *p) {
    if (!p) return;
    if (cb && cb->freeMemory) cb->freeMemory(p);
    else free(p);
}

static void log_message(const Instance *inst, fmi2Status status, const char *category, const char *format, ...) {
    char text[MODEL_MESSAGE_SIZE];
    va_list args;
    if (!inst->callbacks.logger) return;
    if (status == fmi2OK && !inst->logging_on) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    inst->callbacks.logger(inst->callbacks.componentEnvironment, inst->instance_name, status, category, "%s", text);
}

#define LOG_ERROR(inst, ...) log_message((inst), fmi2Error, "logStatusError", __VA_ARGS__)

static int allowed(const Instance *inst, const char *function, unsigned int states) {
    if (states & IN(inst->s.state)) return 1;
    LOG_ERROR(inst, "%s must not be called in state '%s'", function, STATE_NAMES[inst->s.state]);
    return 0;
}

static const Variable *lookup(const Instance *inst, const char *function, fmi2ValueReference vr, VariableType type) {
    static const char *TYPE_NAMES[] = {"Real", "Integer", "Boolean", "String"};
    const Variable *v;
    if (vr >= MODEL_VARIABLE_COUNT) {
        LOG_ERROR(inst, "%s: unknown value reference %u", function, vr);
        return NULL;
    }
    v = &MODEL_VARIABLES[vr];
    if (v->type != type) {
        LOG_ERROR(inst, "%s: variable '%s' (value reference %u) is not of type %s", function, v->name, vr, TYPE_NAMES[type]);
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

static void *field(Instance *inst, const Variable *v) { return (char *)&inst->s.data + v->offset; }

#define GETTABLE_STATES (IN(STATE_INITIALIZATION_MODE) | IN(STATE_STEP_COMPLETE) | IN(STATE_TERMINATED) | IN(STATE_ERROR))
#define SETTABLE_STATES (IN(STATE_INSTANTIATED) | IN(STATE_INITIALIZATION_MODE) | IN(STATE_STEP_COMPLETE))

#define CHECK_ARRAYS(inst, function, vr, nvr, value)                          \
    if ((nvr) > 0 && (!(vr) || !(value))) {                                   \
        LOG_ERROR(inst, "%s: null value reference or value array", function); \
        return fmi2Error;                                                     \
    }

/* ---------------------------------------------------------------- common */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]) {
    Instance *inst = (Instance *)c;
    (void)nCategories;
    (void)categories;
    if (!inst) return fmi2Error;
    inst->logging_on = loggingOn;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID, fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *inst;
    (void)fmuResourceLocation;
    (void)visible;
    inst = (Instance *)allocate(functions, sizeof(Instance));
    if (!inst) return NULL;
    memset(inst, 0, sizeof *inst);
    if (functions) inst->callbacks = *functions;
    snprintf(inst->instance_name, sizeof inst->instance_name, "%s", instanceName ? instanceName : "");
    inst->logging_on = loggingOn;
    if (fmuType != fmi2CoSimulation) {
        LOG_ERROR(inst, "fmi2Instantiate: this FMU supports co-simulation only");
        release(functions, inst);
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, INSTANTIATION_TOKEN) != 0) {
        LOG_ERROR(inst, "fmi2Instantiate: GUID '%s' does not match this FMU's '%s'", fmuGUID ? fmuGUID : "(null)", INSTANTIATION_TOKEN);
        release(functions, inst);
        return NULL;
    }
    inst->s.state = STATE_INSTANTIATED;
    model_set_defaults(&inst->s.data);
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    fmi2CallbackFunctions callbacks;
    if (!inst) return;
    callbacks = inst->callbacks;
    release(&callbacks, inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Instance *inst = (Instance *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!inst || !allowed(inst, "fmi2SetupExperiment", IN(STATE_INSTANTIATED))) return fmi2Error;
    inst->s.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst || !allowed(inst, "fmi2EnterInitializationMode", IN(STATE_INSTANTIATED))) return fmi2Error;
    inst->s.state = STATE_INITIALIZATION_MODE;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    char message[MODEL_MESSAGE_SIZE] = "";
    if (!inst || !allowed(inst, "fmi2ExitInitializationMode", IN(STATE_INITIALIZATION_MODE))) return fmi2Error;
    if (model_initialize(&inst->s.data, message) != fmi2OK) {
        LOG_ERROR(inst, "fmi2ExitInitializationMode: %s", message);
        return fmi2Error;
    }
    inst->s.state = STATE_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst || !allowed(inst, "fmi2Terminate", IN(STATE_STEP_COMPLETE) | IN(STATE_ERROR))) return fmi2Error;
    inst->s.state = STATE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst) return fmi2Error;
    memset(&inst->s, 0, sizeof inst->s);
    inst->s.state = STATE_INSTANTIATED;
    model_set_defaults(&inst->s.data);
    return fmi2OK;
}

/* ---------------------------------------------------------------- values */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    if (!inst || !allowed(inst, "fmi2GetReal", GETTABLE_STATES)) return fmi2Error;
    CHECK_ARRAYS(inst, "fmi2GetReal", vr, nvr, value);
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, "fmi2GetReal", vr[i], TYPE_REAL);
        if (!v) return fmi2Error;
        value[i] = *(const double *)field(inst, v);
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    if (!inst || !allowed(inst, "fmi2GetInteger", GETTABLE_STATES)) return fmi2Error;
    CHECK_ARRAYS(inst, "fmi2GetInteger", vr, nvr, value);
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, "fmi2GetInteger", vr[i], TYPE_INTEGER);
        if (!v) return fmi2Error;
        value[i] = *(const int *)field(inst, v);
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    if (!inst || !allowed(inst, "fmi2GetBoolean", GETTABLE_STATES)) return fmi2Error;
    CHECK_ARRAYS(inst, "fmi2GetBoolean", vr, nvr, value);
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, "fmi2GetBoolean", vr[i], TYPE_BOOLEAN);
        if (!v) return fmi2Error;
        value[i] = *(const int *)field(inst, v) ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    if (!inst || !allowed(inst, "fmi2GetString", GETTABLE_STATES)) return fmi2Error;
    CHECK_ARRAYS(inst, "fmi2GetString", vr, nvr, value);
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, "fmi2GetString", vr[i], TYPE_STRING);
        if (!v) return fmi2Error;
        value[i] = (const char *)field(inst, v); /* valid until the next call on this instance, as FMI 2.0 allows */
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    if (!inst || !allowed(inst, "fmi2SetReal", SETTABLE_STATES)) return fmi2Error;
    CHECK_ARRAYS(inst, "fmi2SetReal", vr, nvr, value);
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, "fmi2SetReal", vr[i], TYPE_REAL);
        if (!v || !settable(inst, "fmi2SetReal", v)) return fmi2Error;
        if (!isfinite(value[i])) {
            LOG_ERROR(inst, "fmi2SetReal: value for '%s' is not finite", v->name);
            return fmi2Error;
        }
        *(double *)field(inst, v) = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    if (!inst || !allowed(inst, "fmi2SetInteger", SETTABLE_STATES)) return fmi2Error;
    CHECK_ARRAYS(inst, "fmi2SetInteger", vr, nvr, value);
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, "fmi2SetInteger", vr[i], TYPE_INTEGER);
        if (!v || !settable(inst, "fmi2SetInteger", v)) return fmi2Error;
        *(int *)field(inst, v) = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    if (!inst || !allowed(inst, "fmi2SetBoolean", SETTABLE_STATES)) return fmi2Error;
    CHECK_ARRAYS(inst, "fmi2SetBoolean", vr, nvr, value);
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, "fmi2SetBoolean", vr[i], TYPE_BOOLEAN);
        if (!v || !settable(inst, "fmi2SetBoolean", v)) return fmi2Error;
        *(int *)field(inst, v) = value[i] ? 1 : 0;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    if (!inst || !allowed(inst, "fmi2SetString", SETTABLE_STATES)) return fmi2Error;
    CHECK_ARRAYS(inst, "fmi2SetString", vr, nvr, value);
    for (i = 0; i < nvr; i++) {
        const Variable *v = lookup(inst, "fmi2SetString", vr[i], TYPE_STRING);
        if (!v || !settable(inst, "fmi2SetString", v)) return fmi2Error;
        if (!value[i] || strlen(value[i]) >= v->capacity) {
            LOG_ERROR(inst, "fmi2SetString: value for '%s' is null or longer than %u bytes", v->name,
                      (unsigned int)v->capacity - 1);
            return fmi2Error;
        }
        memcpy(field(inst, v), value[i], strlen(value[i]) + 1);
    }
    return fmi2OK;
}

/* ---------------------------------------------------------------- FMU state */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *inst = (Instance *)c;
    if (!inst || !allowed(inst, "fmi2GetFMUstate", ANY_STATE)) return fmi2Error;
    if (!FMUstate) {
        LOG_ERROR(inst, "fmi2GetFMUstate: null state pointer");
        return fmi2Error;
    }
    if (!*FMUstate) {
        *FMUstate = allocate(&inst->callbacks, sizeof(Snapshot));
        if (!*FMUstate) {
            LOG_ERROR(inst, "fmi2GetFMUstate: out of memory");
            return fmi2Error;
        }
    }
    memcpy(*FMUstate, &inst->s, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    Instance *inst = (Instance *)c;
    if (!inst || !allowed(inst, "fmi2SetFMUstate", ANY_STATE)) return fmi2Error;
    if (!FMUstate) {
        LOG_ERROR(inst, "fmi2SetFMUstate: null state");
        return fmi2Error;
    }
    memcpy(&inst->s, FMUstate, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *inst = (Instance *)c;
    if (!inst) return fmi2Error;
    if (FMUstate && *FMUstate) {
        release(&inst->callbacks, *FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    Instance *inst = (Instance *)c;
    (void)FMUstate;
    if (!inst || !size) return fmi2Error;
    *size = sizeof(SerialHeader) + sizeof(Snapshot);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    Instance *inst = (Instance *)c;
    SerialHeader header = {SERIAL_MAGIC, SERIAL_VERSION, (unsigned int)sizeof(Snapshot)};
    if (!inst) return fmi2Error;
    if (!FMUstate || !serializedState || size < sizeof header + sizeof(Snapshot)) {
        LOG_ERROR(inst, "fmi2SerializeFMUstate: null state or buffer smaller than %u bytes",
                  (unsigned int)(sizeof header + sizeof(Snapshot)));
        return fmi2Error;
    }
    memcpy(serializedState, &header, sizeof header);
    memcpy(serializedState + sizeof header, FMUstate, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *FMUstate) {
    Instance *inst = (Instance *)c;
    SerialHeader header;
    if (!inst) return fmi2Error;
    if (!serializedState || !FMUstate || size != sizeof header + sizeof(Snapshot)) {
        LOG_ERROR(inst, "fmi2DeSerializeFMUstate: expected %u bytes, got %u",
                  (unsigned int)(sizeof header + sizeof(Snapshot)), (unsigned int)size);
        return fmi2Error;
    }
    memcpy(&header, serializedState, sizeof header);
    if (header.magic != SERIAL_MAGIC || header.version != SERIAL_VERSION || header.size != sizeof(Snapshot)) {
        LOG_ERROR(inst, "fmi2DeSerializeFMUstate: the bytes are not a state of this FMU");
        return fmi2Error;
    }
    if (!*FMUstate) {
        *FMUstate = allocate(&inst->callbacks, sizeof(Snapshot));
        if (!*FMUstate) return fmi2Error;
    }
    memcpy(*FMUstate, serializedState + sizeof header, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    Instance *inst = (Instance *)c;
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    if (inst) LOG_ERROR(inst, "fmi2GetDirectionalDerivative: not provided by this FMU");
    return fmi2Error;
}

/* ---------------------------------------------------------------- co-simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    if (inst) LOG_ERROR(inst, "fmi2SetRealInputDerivatives: this FMU cannot interpolate inputs");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    if (inst) LOG_ERROR(inst, "fmi2GetRealOutputDerivatives: this FMU provides no output derivatives");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *inst = (Instance *)c;
    char message[MODEL_MESSAGE_SIZE] = "";
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!inst || !allowed(inst, "fmi2DoStep", IN(STATE_STEP_COMPLETE))) return fmi2Error;
    if (!(communicationStepSize > 0.0) || !isfinite(communicationStepSize)) {
        LOG_ERROR(inst, "fmi2DoStep: communication step size must be positive, got %g", communicationStepSize);
        return fmi2Error;
    }
    if (fabs(currentCommunicationPoint - inst->s.time) > 1e-9 * fmax(1.0, fabs(inst->s.time))) {
        LOG_ERROR(inst, "fmi2DoStep: communication point %.17g does not match the FMU's time %.17g", currentCommunicationPoint,
                  inst->s.time);
        return fmi2Error;
    }
    if (model_do_step(&inst->s.data, currentCommunicationPoint, communicationStepSize, message) != fmi2OK) {
        LOG_ERROR(inst, "fmi2DoStep at t=%g: %s", currentCommunicationPoint, message);
        inst->s.state = STATE_ERROR;
        return fmi2Error;
    }
    /* Taken from the master's communication point, not accumulated, so the
     * FMU's clock never drifts from the master's integer ticks. */
    inst->s.time = currentCommunicationPoint + communicationStepSize;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (inst) LOG_ERROR(inst, "fmi2CancelStep: this FMU steps synchronously");
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)c;
    (void)s;
    (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Instance *inst = (Instance *)c;
    if (!inst || !value) return fmi2Error;
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = inst->s.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)c;
    (void)s;
    (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    Instance *inst = (Instance *)c;
    if (!inst || !value) return fmi2Error;
    if (s != fmi2Terminated) return fmi2Discard;
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)c;
    (void)s;
    (void)value;
    return fmi2Discard;
}
