/*
 * fmi2Functions.c - the FMI 2.0 layer of the native TAV.fmu (Co-Simulation and Model Exchange).
 *
 * Every function checks the call against the FMI 2.0 states in which it is allowed (the table
 * of masks below, from the state machines of the FMI 2.0.4 standard, sections 3.2.3 and 4.2.4)
 * and routes it to tav_logic.c, which knows no FMI state. Departures from the standard's state
 * machine, all on purpose (they are the promises of the pythonfmu TAV.fmu, see docs/native.md):
 * a call answering fmi2Error keeps the instance in its state, usable, with its last valid values
 * (the standard allows the FMU to be unusable then); after a stop the Co-Simulation instance is
 * in StepFailed, where fmi2DoStep answers fmi2Discard again (fmi2Terminated, the state held at
 * the stop, "the flight has already stopped" logged once).
 */
#include "tav_fp.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "tav_layer.h"

typedef enum {
    StartAndEnd = 1 << 0,
    Instantiated = 1 << 1,
    InitializationMode = 1 << 2,
    EventMode = 1 << 3,          /* Model Exchange */
    ContinuousTimeMode = 1 << 4, /* Model Exchange */
    StepComplete = 1 << 5,       /* Co-Simulation */
    StepInProgress = 1 << 6,     /* Co-Simulation (never entered: no asynchronous steps) */
    StepFailed = 1 << 7,         /* Co-Simulation: after fmi2Discard (the flight stopped) */
    StepCanceled = 1 << 8,       /* Co-Simulation (never entered) */
    Terminated = 1 << 9,
} ModelState;

#define ANY_INSTANCE (Instantiated | InitializationMode | EventMode | ContinuousTimeMode \
                      | StepComplete | StepInProgress | StepFailed | StepCanceled | Terminated)
#define AFTER_INIT (EventMode | ContinuousTimeMode | StepComplete | StepFailed | StepCanceled \
                    | Terminated)

/* -- which call is allowed in which state ------------------------------------------------------- */
#define MASK_fmi2SetDebugLogging ANY_INSTANCE
#define MASK_fmi2FreeInstance (ANY_INSTANCE & ~StepInProgress)
#define MASK_fmi2SetupExperiment Instantiated
#define MASK_fmi2EnterInitializationMode Instantiated
#define MASK_fmi2ExitInitializationMode InitializationMode
#define MASK_fmi2Terminate (EventMode | ContinuousTimeMode | StepComplete | StepFailed)
#define MASK_fmi2Reset MASK_fmi2FreeInstance
#define MASK_fmi2GetReal (InitializationMode | AFTER_INIT)
#define MASK_fmi2GetInteger MASK_fmi2GetReal
#define MASK_fmi2GetBoolean MASK_fmi2GetReal
#define MASK_fmi2GetString MASK_fmi2GetReal
#define MASK_fmi2SetReal (Instantiated | InitializationMode | EventMode | ContinuousTimeMode \
                          | StepComplete)
#define MASK_fmi2SetInteger (Instantiated | InitializationMode | EventMode | StepComplete)
#define MASK_fmi2SetBoolean MASK_fmi2SetInteger
#define MASK_fmi2SetString MASK_fmi2SetInteger
#define MASK_fmi2GetFMUstate MASK_fmi2FreeInstance
#define MASK_fmi2SetFMUstate MASK_fmi2FreeInstance
#define MASK_fmi2FreeFMUstate MASK_fmi2FreeInstance
#define MASK_fmi2SerializedFMUstateSize MASK_fmi2FreeInstance
#define MASK_fmi2SerializeFMUstate MASK_fmi2FreeInstance
#define MASK_fmi2DeSerializeFMUstate MASK_fmi2FreeInstance
#define MASK_fmi2GetDirectionalDerivative (InitializationMode | AFTER_INIT)
/* Model Exchange */
#define MASK_fmi2EnterEventMode (EventMode | ContinuousTimeMode)
#define MASK_fmi2NewDiscreteStates EventMode
#define MASK_fmi2EnterContinuousTimeMode EventMode
#define MASK_fmi2CompletedIntegratorStep ContinuousTimeMode
#define MASK_fmi2SetTime (EventMode | ContinuousTimeMode)
#define MASK_fmi2SetContinuousStates ContinuousTimeMode
#define MASK_fmi2GetEventIndicators (InitializationMode | EventMode | ContinuousTimeMode \
                                     | Terminated)
#define MASK_fmi2GetContinuousStates MASK_fmi2GetEventIndicators
#define MASK_fmi2GetDerivatives MASK_fmi2GetEventIndicators
#define MASK_fmi2GetNominalsOfContinuousStates (Instantiated | EventMode | ContinuousTimeMode \
                                                | Terminated)
/* Co-Simulation */
#define MASK_fmi2SetRealInputDerivatives (Instantiated | InitializationMode | StepComplete)
#define MASK_fmi2GetRealOutputDerivatives (StepComplete | StepFailed | StepCanceled | Terminated)
#define MASK_fmi2DoStep StepComplete
#define MASK_fmi2CancelStep StepInProgress
#define MASK_fmi2GetStatus (StepComplete | StepInProgress | StepFailed | Terminated)
#define MASK_fmi2GetRealStatus MASK_fmi2GetStatus
#define MASK_fmi2GetIntegerStatus MASK_fmi2GetStatus
#define MASK_fmi2GetBooleanStatus MASK_fmi2GetStatus
#define MASK_fmi2GetStringStatus MASK_fmi2GetStatus

#define INSTANCE_MAGIC 0x54415632u /* "TAV2" */

static const char* const STATE_NAMES[] = {"StartAndEnd", "Instantiated", "InitializationMode",
                                          "EventMode", "ContinuousTimeMode", "StepComplete",
                                          "StepInProgress", "StepFailed", "StepCanceled",
                                          "Terminated"};
static const TavStates STATES = {STATE_NAMES, sizeof STATE_NAMES / sizeof STATE_NAMES[0]};

typedef struct {
    unsigned magic;
    TavLogic logic;
    fmi2CallbackFunctions cb;
    char* name;
    fmi2Type type;
    ModelState state;
    int logging_on;
    unsigned categories; /* bit i: TAV_CATEGORIES[i] enabled */
    double last_successful_time;
    fmi2Status last_step;
} Instance;

static void layer_log(void* layer, TavStatus status, const char* category, const char* message)
{
    Instance* I = (Instance*)layer;
    if (I->cb.logger != NULL && tav_log_passes(I->logging_on, I->categories, status, category)) {
        /* the text as an argument: it may contain '%' */
        I->cb.logger(I->cb.componentEnvironment, I->name, (fmi2Status)status, category, "%s",
                     message);
    }
}

static Instance* instance(fmi2Component c)
{
    Instance* I = (Instance*)c;
    return (I != NULL && I->magic == INSTANCE_MAGIC) ? I : NULL;
}

#define BEGIN(F)                                                                   \
    Instance* I = instance(c);                                                     \
    if (I == NULL) {                                                               \
        return fmi2Error;                                                          \
    }                                                                              \
    if (!tav_allowed(&I->logic, &STATES, I->state, MASK_fmi2##F, "fmi2" #F)) {    \
        return fmi2Error;                                                          \
    }

#define NOT_NULL(p, F)                                                                \
    if ((p) == NULL) {                                                                \
        tav_log(&I->logic, TAV_ERROR, "logStatusError", "fmi2" #F ": " #p " is NULL"); \
        return fmi2Error;                                                             \
    }

/* -- creation and destruction ------------------------------------------------------------------- */

const char* fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char* fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions* functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    (void)fmuResourceLocation; /* the FMU needs no resources */
    (void)visible;
    const char* name = instanceName ? instanceName : "";
    fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    const char* why = NULL;
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        why = "fmuType is neither fmi2ModelExchange nor fmi2CoSimulation";
    } else if (fmuGUID == NULL || strcmp(fmuGUID, TAV_TOKEN) != 0) {
        why = "the GUID is not this FMU's (" TAV_TOKEN "): a modelDescription.xml of another "
              "build?";
    }
    if (why != NULL) {
        if (logger) {
            logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                   "fmi2Instantiate: %s", why);
        }
        return NULL;
    }
    Instance* I = (Instance*)calloc(1, sizeof *I);
    char* copy = (char*)malloc(strlen(name) + 1);
    if (I == NULL || copy == NULL) {
        free(I);
        free(copy);
        if (logger) {
            logger(functions->componentEnvironment, name, fmi2Fatal, "logStatusError",
                   "fmi2Instantiate: out of memory");
        }
        return NULL;
    }
    strcpy(copy, name);
    I->magic = INSTANCE_MAGIC;
    if (functions) {
        I->cb = *functions;
    }
    I->name = copy;
    I->type = fmuType;
    I->state = Instantiated;
    I->logging_on = loggingOn ? 1 : 0;
    I->categories = (1u << TAV_N_CATEGORIES) - 1;
    tav_logic_init(&I->logic, 2, fmuType == fmi2ModelExchange, layer_log, I);
    return I;
}

void fmi2FreeInstance(fmi2Component c)
{
    Instance* I = instance(c);
    if (I == NULL || !(I->state & MASK_fmi2FreeInstance)) {
        return;
    }
    I->magic = 0;
    free(I->name);
    free(I);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    BEGIN(SetDebugLogging)
    unsigned mask;
    if (!tav_categories(&I->logic, "fmi2SetDebugLogging", nCategories, categories, &mask)) {
        return fmi2Error;
    }
    I->logging_on = loggingOn ? 1 : 0;
    I->categories = mask;
    return fmi2OK;
}

/* -- initialisation, termination ---------------------------------------------------------------- */

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    BEGIN(SetupExperiment)
    (void)toleranceDefined; /* the integrator's tolerance is the parameter rtol */
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    return (fmi2Status)tav_start_time(&I->logic, startTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    BEGIN(EnterInitializationMode)
    I->state = InitializationMode;
    I->logic.preview_dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    BEGIN(ExitInitializationMode)
    TavStatus s = tav_initialize(&I->logic);
    I->state = I->type == fmi2ModelExchange ? EventMode : StepComplete;
    I->last_successful_time = I->logic.d.t_start;
    I->last_step = fmi2OK;
    return (fmi2Status)s;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    BEGIN(Terminate)
    I->state = Terminated;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    BEGIN(Reset)
    tav_logic_reset(&I->logic);
    I->state = Instantiated;
    return fmi2OK;
}

/* -- values -------------------------------------------------------------------------------------- */

static fmi2Status get_values(Instance* I, const char* call, const char* kind, TavType type,
                             const fmi2ValueReference vr[], size_t nvr, double* out)
{
    if (I->state == InitializationMode) {
        tav_preview(&I->logic);
    }
    return (fmi2Status)tav_get(&I->logic, call, kind, type, vr, nvr, out);
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[])
{
    BEGIN(GetReal)
    if (nvr == 0) {
        return fmi2OK;
    }
    NOT_NULL(vr, GetReal)
    NOT_NULL(value, GetReal)
    return get_values(I, "fmi2GetReal", "Real", TAV_REAL, vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    BEGIN(GetInteger)
    if (nvr == 0) {
        return fmi2OK;
    }
    NOT_NULL(vr, GetInteger)
    NOT_NULL(value, GetInteger)
    if (I->state == InitializationMode) {
        tav_preview(&I->logic);
    }
    return (fmi2Status)tav_get_integers(&I->logic, "fmi2GetInteger", "Integer", vr, nvr, value,
                                        sizeof(fmi2Integer));
}

static fmi2Status no_such_type(Instance* I, const char* call, const char* kind,
                               const fmi2ValueReference vr[], size_t nvr)
{
    /* TAV has no Boolean or String variables: any value reference is refused */
    double dummy[1];
    return nvr == 0 ? fmi2OK
                    : (fmi2Status)tav_get(&I->logic, call, kind, (TavType)-1, vr, 1, dummy);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    BEGIN(GetBoolean)
    (void)value;
    return no_such_type(I, "fmi2GetBoolean", "Boolean", vr, nvr);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    BEGIN(GetString)
    (void)value;
    return no_such_type(I, "fmi2GetString", "String", vr, nvr);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    BEGIN(SetReal)
    if (nvr == 0) {
        return fmi2OK;
    }
    NOT_NULL(vr, SetReal)
    NOT_NULL(value, SetReal)
    return (fmi2Status)tav_set(&I->logic, "fmi2SetReal", "Real", TAV_REAL, vr, nvr, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    BEGIN(SetInteger)
    if (nvr == 0) {
        return fmi2OK;
    }
    NOT_NULL(vr, SetInteger)
    NOT_NULL(value, SetInteger)
    return (fmi2Status)tav_set_integers(&I->logic, "fmi2SetInteger", "Integer", vr, nvr, value,
                                        sizeof(fmi2Integer));
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    BEGIN(SetBoolean)
    (void)value;
    return no_such_type(I, "fmi2SetBoolean", "Boolean", vr, nvr);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    BEGIN(SetString)
    (void)value;
    return no_such_type(I, "fmi2SetString", "String", vr, nvr);
}

/* -- FMU state ------------------------------------------------------------------------------------ */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* FMUstate)
{
    BEGIN(GetFMUstate)
    return (fmi2Status)tav_state_get(&I->logic, "fmi2GetFMUstate", FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    BEGIN(SetFMUstate)
    TavStatus s = tav_state_set(&I->logic, "fmi2SetFMUstate", FMUstate);
    if (s == TAV_OK && (I->state == StepComplete || I->state == StepFailed)) {
        /* a state taken before a stop makes the flight go on */
        I->state = tav_state_terminated(&I->logic) ? StepFailed : StepComplete;
    }
    return (fmi2Status)s;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* FMUstate)
{
    BEGIN(FreeFMUstate)
    return (fmi2Status)tav_state_free(&I->logic, "fmi2FreeFMUstate", FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t* size)
{
    BEGIN(SerializedFMUstateSize)
    NOT_NULL(size, SerializedFMUstateSize)
    (void)FMUstate;
    *size = tav_serialized_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size)
{
    BEGIN(SerializeFMUstate)
    return (fmi2Status)tav_state_serialize(&I->logic, "fmi2SerializeFMUstate", FMUstate,
                                           (unsigned char*)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate* FMUstate)
{
    BEGIN(DeSerializeFMUstate)
    return (fmi2Status)tav_state_deserialize(&I->logic, "fmi2DeSerializeFMUstate",
                                             (const unsigned char*)serializedState, size, FMUstate);
}

/* -- not provided (the modelDescription does not declare them) ---------------------------------- */

#define NOT_PROVIDED(F, why)                                                               \
    BEGIN(F)                                                                              \
    tav_log(&I->logic, TAV_ERROR, "logStatusError", "fmi2" #F " is not provided by TAV.fmu " \
            "(" why ")");                                                                 \
    return fmi2Error;

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown,
        (void)dvUnknown;
    NOT_PROVIDED(GetDirectionalDerivative, "providesDirectionalDerivative is false")
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    NOT_PROVIDED(SetRealInputDerivatives, "canInterpolateInputs is false")
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[], fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    NOT_PROVIDED(GetRealOutputDerivatives, "maxOutputDerivativeOrder is 0")
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    NOT_PROVIDED(CancelStep, "fmi2DoStep never returns fmi2Pending")
}

/* -- Co-Simulation -------------------------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint; /* states taken before may still be restored */
    Instance* I = instance(c);
    if (I == NULL) {
        return fmi2Error;
    }
    if (I->state == StepFailed && tav_stopped(&I->logic)) { /* the reason, not the state */
        return (fmi2Status)tav_step(&I->logic, currentCommunicationPoint, communicationStepSize);
    }
    if (!tav_allowed(&I->logic, &STATES, I->state, MASK_fmi2DoStep, "fmi2DoStep")) {
        return fmi2Error;
    }
    TavStatus s = tav_step(&I->logic, currentCommunicationPoint, communicationStepSize);
    I->last_step = (fmi2Status)s;
    if (s == TAV_DISCARD) {
        I->state = StepFailed;
        I->last_successful_time = tav_event_time(&I->logic);
    } else if (s == TAV_OK) {
        I->last_successful_time = currentCommunicationPoint + communicationStepSize;
    }
    return (fmi2Status)s;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status* value)
{
    BEGIN(GetStatus)
    NOT_NULL(value, GetStatus)
    if (s == fmi2DoStepStatus) {
        *value = I->last_step;
        return fmi2OK;
    }
    tav_log(&I->logic, TAV_ERROR, "logStatusError", "fmi2GetStatus: status kind %d is not "
            "provided (only fmi2DoStepStatus)", (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value)
{
    BEGIN(GetRealStatus)
    NOT_NULL(value, GetRealStatus)
    if (s == fmi2LastSuccessfulTime) {
        *value = I->last_successful_time;
        return fmi2OK;
    }
    tav_log(&I->logic, TAV_ERROR, "logStatusError", "fmi2GetRealStatus: status kind %d is not "
            "provided (only fmi2LastSuccessfulTime)", (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer* value)
{
    BEGIN(GetIntegerStatus)
    (void)value;
    tav_log(&I->logic, TAV_ERROR, "logStatusError", "fmi2GetIntegerStatus: status kind %d is not "
            "provided", (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean* value)
{
    BEGIN(GetBooleanStatus)
    NOT_NULL(value, GetBooleanStatus)
    if (s == fmi2Terminated) {
        *value = I->logic.d.terminated ? fmi2True : fmi2False;
        return fmi2OK;
    }
    tav_log(&I->logic, TAV_ERROR, "logStatusError", "fmi2GetBooleanStatus: status kind %d is not "
            "provided (only fmi2Terminated)", (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String* value)
{
    BEGIN(GetStringStatus)
    NOT_NULL(value, GetStringStatus)
    if (s == fmi2PendingStatus) {
        *value = "no asynchronous step";
        return fmi2OK;
    }
    tav_log(&I->logic, TAV_ERROR, "logStatusError", "fmi2GetStringStatus: status kind %d is not "
            "provided (only fmi2PendingStatus)", (int)s);
    return fmi2Error;
}

/* -- Model Exchange -------------------------------------------------------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component c)
{
    BEGIN(EnterEventMode)
    I->state = EventMode;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* eventInfo)
{
    BEGIN(NewDiscreteStates)
    NOT_NULL(eventInfo, NewDiscreteStates)
    int terminate, changed;
    TavStatus s = tav_me_event_update(&I->logic, &terminate, &changed);
    eventInfo->newDiscreteStatesNeeded = fmi2False;
    eventInfo->terminateSimulation = terminate ? fmi2True : fmi2False;
    eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
    eventInfo->valuesOfContinuousStatesChanged = changed ? fmi2True : fmi2False;
    eventInfo->nextEventTimeDefined = fmi2False;
    eventInfo->nextEventTime = 0.0;
    return (fmi2Status)s;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    BEGIN(EnterContinuousTimeMode)
    I->state = ContinuousTimeMode;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean* enterEventMode, fmi2Boolean* terminateSimulation)
{
    BEGIN(CompletedIntegratorStep)
    (void)noSetFMUStatePriorToCurrentPoint;
    NOT_NULL(enterEventMode, CompletedIntegratorStep)
    NOT_NULL(terminateSimulation, CompletedIntegratorStep)
    int terminate;
    TavStatus s = tav_me_completed_step(&I->logic, &terminate);
    *enterEventMode = fmi2False;
    *terminateSimulation = terminate ? fmi2True : fmi2False;
    return (fmi2Status)s;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    BEGIN(SetTime)
    return (fmi2Status)tav_me_set_time(&I->logic, time);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    BEGIN(SetContinuousStates)
    NOT_NULL(x, SetContinuousStates)
    return (fmi2Status)tav_me_set_states(&I->logic, x, nx);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    BEGIN(GetDerivatives)
    NOT_NULL(derivatives, GetDerivatives)
    if (I->state == InitializationMode) {
        tav_preview(&I->logic);
    }
    return (fmi2Status)tav_me_get_derivatives(&I->logic, derivatives, nx);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni)
{
    BEGIN(GetEventIndicators)
    NOT_NULL(eventIndicators, GetEventIndicators)
    if (I->state == InitializationMode) {
        tav_preview(&I->logic);
    }
    return (fmi2Status)tav_me_get_indicators(&I->logic, eventIndicators, ni);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    BEGIN(GetContinuousStates)
    NOT_NULL(x, GetContinuousStates)
    if (I->state == InitializationMode) {
        tav_preview(&I->logic);
    }
    return (fmi2Status)tav_me_get_states(&I->logic, x, nx);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx)
{
    BEGIN(GetNominalsOfContinuousStates)
    NOT_NULL(x_nominal, GetNominalsOfContinuousStates)
    return (fmi2Status)tav_me_get_nominals(&I->logic, x_nominal, nx);
}
