/*
 * fmi3Functions.c - the FMI 3.0 layer of the native TAV.fmu (Co-Simulation and Model Exchange).
 *
 * As fmi2Functions.c: every call is checked against the FMI 3.0 states in which it is allowed
 * (the table of masks below, from the state machines of FMI 3.0.2, sections 3.2 and 4.2) and
 * routed to tav_logic.c. The Co-Simulation contract is build/fmi3/TAV.fmu's (fmu_src/
 * tav_slave_fmi3.py and fmu_src/shim/shim_fmi3.c): at a stop fmi3DoStep answers fmi3OK with
 * terminateSimulation = true, lastSuccessfulTime = the exact event time and earlyReturn = true
 * when the importer allowed it; a further step answers fmi3Discard with terminateSimulation =
 * true and lastSuccessfulTime = the event time, the state held (logged once an instance).
 * The FMU has no event mode in Co-Simulation, no clocks and no configuration mode: those calls
 * answer fmi3Error with the reason. An fmi3Error keeps the instance usable, in its state.
 */
#include "tav_fp.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "tav_layer.h"

typedef enum {
    StartAndEnd = 1 << 0,
    ConfigurationMode = 1 << 1,
    Instantiated = 1 << 2,
    InitializationMode = 1 << 3,
    EventMode = 1 << 4,          /* Model Exchange (Co-Simulation: only with event mode) */
    ContinuousTimeMode = 1 << 5, /* Model Exchange */
    StepMode = 1 << 6,           /* Co-Simulation */
    ClockActivationMode = 1 << 7,
    StepDiscarded = 1 << 8,
    ReconfigurationMode = 1 << 9,
    IntermediateUpdateMode = 1 << 10,
    Terminated = 1 << 11,
} ModelState;

static const char* const STATE_NAMES[] = {
    "StartAndEnd", "ConfigurationMode", "Instantiated", "InitializationMode", "EventMode",
    "ContinuousTimeMode", "StepMode", "ClockActivationMode", "StepDiscarded",
    "ReconfigurationMode", "IntermediateUpdateMode", "Terminated"};
static const TavStates STATES = {STATE_NAMES, sizeof STATE_NAMES / sizeof STATE_NAMES[0]};

#define ANY_INSTANCE (~StartAndEnd & ((1 << 12) - 1))

/* -- which call is allowed in which state ------------------------------------------------------- */
#define MASK_fmi3SetDebugLogging ANY_INSTANCE
#define MASK_fmi3FreeInstance ANY_INSTANCE
#define MASK_fmi3Reset ANY_INSTANCE
#define MASK_fmi3EnterInitializationMode Instantiated
#define MASK_fmi3ExitInitializationMode InitializationMode
#define MASK_fmi3EnterEventMode ContinuousTimeMode /* Co-Simulation has no event mode here */
#define MASK_fmi3Terminate (EventMode | ContinuousTimeMode | StepMode | StepDiscarded)
#define MASK_fmi3GetValues (InitializationMode | EventMode | ContinuousTimeMode | StepMode \
                            | StepDiscarded | Terminated)
#define MASK_fmi3SetFloat64 (Instantiated | InitializationMode | EventMode | ContinuousTimeMode \
                             | StepMode)
#define MASK_fmi3SetInt64 (Instantiated | InitializationMode | EventMode | StepMode)
#define MASK_fmi3SetValues MASK_fmi3SetInt64
#define MASK_fmi3GetFMUState ANY_INSTANCE
#define MASK_fmi3SetFMUState ANY_INSTANCE
#define MASK_fmi3FreeFMUState ANY_INSTANCE
#define MASK_fmi3SerializedFMUStateSize ANY_INSTANCE
#define MASK_fmi3SerializeFMUState ANY_INSTANCE
#define MASK_fmi3DeserializeFMUState ANY_INSTANCE
/* Model Exchange */
#define MASK_fmi3UpdateDiscreteStates EventMode
#define MASK_fmi3EnterContinuousTimeMode EventMode
#define MASK_fmi3CompletedIntegratorStep ContinuousTimeMode
#define MASK_fmi3SetTime (EventMode | ContinuousTimeMode)
#define MASK_fmi3SetContinuousStates ContinuousTimeMode
#define MASK_fmi3GetContinuousStateDerivatives (InitializationMode | EventMode \
                                                | ContinuousTimeMode | Terminated)
#define MASK_fmi3GetEventIndicators MASK_fmi3GetContinuousStateDerivatives
#define MASK_fmi3GetContinuousStates MASK_fmi3GetContinuousStateDerivatives
#define MASK_fmi3GetNominalsOfContinuousStates MASK_fmi3GetContinuousStateDerivatives
#define MASK_fmi3GetNumberOfEventIndicators ANY_INSTANCE
#define MASK_fmi3GetNumberOfContinuousStates ANY_INSTANCE
/* Co-Simulation */
#define MASK_fmi3EnterStepMode EventMode /* only with event mode, which TAV.fmu has not */
#define MASK_fmi3DoStep StepMode

#define INSTANCE_MAGIC 0x54415633u /* "TAV3" */

typedef struct {
    unsigned magic;
    TavLogic logic;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
    int model_exchange;
    int early_return_allowed;
    ModelState state;
    int logging_on;
    unsigned categories;
} Instance;

static void layer_log(void* layer, TavStatus status, const char* category, const char* message)
{
    Instance* I = (Instance*)layer;
    if (I->logger != NULL && tav_log_passes(I->logging_on, I->categories, status, category)) {
        I->logger(I->env, (fmi3Status)status, category, message);
    }
}

static Instance* instance(fmi3Instance c)
{
    Instance* I = (Instance*)c;
    return (I != NULL && I->magic == INSTANCE_MAGIC) ? I : NULL;
}

#define CHECK(MASK, name)                                                         \
    Instance* I = instance(instance_);                                            \
    if (I == NULL) {                                                              \
        return fmi3Error;                                                         \
    }                                                                             \
    if (!tav_allowed(&I->logic, &STATES, I->state, (MASK), (name))) {            \
        return fmi3Error;                                                         \
    }
#define BEGIN(F) CHECK(MASK_fmi3##F, "fmi3" #F)

#define NOT_NULL(p, F)                                                                \
    if ((p) == NULL) {                                                                \
        tav_log(&I->logic, TAV_ERROR, "logStatusError", "fmi3" #F ": " #p " is NULL"); \
        return fmi3Error;                                                             \
    }

/* -- creation and destruction ------------------------------------------------------------------- */

const char* fmi3GetVersion(void)
{
    return fmi3Version;
}

static Instance* instantiate(fmi3String instanceName, fmi3String token, int model_exchange,
                             int early_return, const char* refusal,
                             fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
                             fmi3Boolean loggingOn)
{
    (void)instanceName; /* FMI 3.0 logs carry the environment, not the name */
    char why[512];
    if (refusal == NULL && (token == NULL || strcmp(token, TAV_TOKEN) != 0)) {
        snprintf(why, sizeof why, "the instantiation token is not this FMU's (" TAV_TOKEN "): a "
                 "modelDescription.xml of another build?");
        refusal = why;
    }
    if (refusal != NULL) {
        if (logger) {
            logger(env, fmi3Error, "logStatusError", refusal);
        }
        return NULL;
    }
    Instance* I = (Instance*)calloc(1, sizeof *I);
    if (I == NULL) {
        if (logger) {
            logger(env, fmi3Fatal, "logStatusError", "fmi3Instantiate: out of memory");
        }
        return NULL;
    }
    I->magic = INSTANCE_MAGIC;
    I->env = env;
    I->logger = logger;
    I->model_exchange = model_exchange;
    I->early_return_allowed = early_return;
    I->state = Instantiated;
    I->logging_on = loggingOn ? 1 : 0;
    I->categories = (1u << TAV_N_CATEGORIES) - 1;
    tav_logic_init(&I->logic, 3, model_exchange, layer_log, I);
    return I;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)resourcePath;
    (void)visible;
    return instantiate(instanceName, instantiationToken, 1, 0, NULL, instanceEnvironment,
                       logMessage, loggingOn);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)resourcePath;
    (void)visible;
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate; /* no intermediate updates: providesIntermediateUpdate = false */
    const char* refusal = NULL;
    if (eventModeUsed) {
        refusal = "fmi3InstantiateCoSimulation: eventModeUsed = true, but TAV.fmu has no event "
                  "mode in Co-Simulation (hasEventMode = false)";
    } else if (nRequiredIntermediateVariables > 0) {
        refusal = "fmi3InstantiateCoSimulation: TAV.fmu provides no intermediate variables";
    }
    return instantiate(instanceName, instantiationToken, 0, earlyReturnAllowed ? 1 : 0, refusal,
                       instanceEnvironment, logMessage, loggingOn);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName,
                                               fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)resourcePath, (void)visible, (void)clockUpdate, (void)lockPreemption,
        (void)unlockPreemption;
    return instantiate(instanceName, instantiationToken, 0, 0, "fmi3InstantiateScheduledExecution"
                       ": TAV.fmu provides Model Exchange and Co-Simulation only",
                       instanceEnvironment, logMessage, loggingOn);
}

void fmi3FreeInstance(fmi3Instance instance_)
{
    Instance* I = instance(instance_);
    if (I == NULL) {
        return;
    }
    I->magic = 0;
    free(I);
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance_, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    BEGIN(SetDebugLogging)
    unsigned mask;
    if (!tav_categories(&I->logic, "fmi3SetDebugLogging", nCategories, categories, &mask)) {
        return fmi3Error;
    }
    I->logging_on = loggingOn ? 1 : 0;
    I->categories = mask;
    return fmi3OK;
}

/* -- initialisation, termination ----------------------------------------------------------------- */

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance_, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    BEGIN(EnterInitializationMode)
    (void)toleranceDefined; /* the integrator's tolerance is the parameter rtol */
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    I->state = InitializationMode;
    I->logic.preview_dirty = 1;
    return (fmi3Status)tav_start_time(&I->logic, startTime);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance_)
{
    BEGIN(ExitInitializationMode)
    TavStatus s = tav_initialize(&I->logic);
    I->state = I->model_exchange ? EventMode : StepMode;
    return (fmi3Status)s;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance_)
{
    BEGIN(EnterEventMode)
    I->state = EventMode;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance_)
{
    BEGIN(Terminate)
    I->state = Terminated;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance_)
{
    BEGIN(Reset)
    tav_logic_reset(&I->logic);
    I->state = Instantiated;
    return fmi3OK;
}

/* -- values --------------------------------------------------------------------------------------- */

static int scalar_counts(Instance* I, const char* call, size_t nvr, size_t nValues)
{
    if (nvr == nValues) {
        return 1;
    }
    tav_log(&I->logic, TAV_ERROR, "logStatusError", "%s refused: nValues = %zu for %zu value "
            "references (every variable of TAV.fmu is a scalar)", call, nValues, nvr);
    return 0;
}

static fmi3Status get_doubles(Instance* I, const char* call, const char* kind, TavType type,
                              const fmi3ValueReference vr[], size_t nvr, double* out)
{
    if (I->state == InitializationMode) {
        tav_preview(&I->logic);
    }
    return (fmi3Status)tav_get(&I->logic, call, kind, type, vr, nvr, out);
}

fmi3Status fmi3GetFloat64(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    CHECK(MASK_fmi3GetValues, "fmi3GetFloat64")
    if (!scalar_counts(I, "fmi3GetFloat64", nValueReferences, nValues)) {
        return fmi3Error;
    }
    if (nValueReferences == 0) {
        return fmi3OK;
    }
    NOT_NULL(valueReferences, GetFloat64)
    NOT_NULL(values, GetFloat64)
    return get_doubles(I, "fmi3GetFloat64", "Float64", TAV_REAL, valueReferences,
                       nValueReferences, values);
}

fmi3Status fmi3GetInt64(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int64 values[], size_t nValues)
{
    CHECK(MASK_fmi3GetValues, "fmi3GetInt64")
    if (!scalar_counts(I, "fmi3GetInt64", nValueReferences, nValues)) {
        return fmi3Error;
    }
    if (nValueReferences == 0) {
        return fmi3OK;
    }
    NOT_NULL(valueReferences, GetInt64)
    NOT_NULL(values, GetInt64)
    if (I->state == InitializationMode) {
        tav_preview(&I->logic);
    }
    /* the Enumerations (dynamics, planet, event) are accessed as Int64 */
    return (fmi3Status)tav_get_integers(&I->logic, "fmi3GetInt64", "Int64", valueReferences,
                                        nValueReferences, values, sizeof(fmi3Int64));
}

fmi3Status fmi3SetFloat64(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    BEGIN(SetFloat64)
    if (!scalar_counts(I, "fmi3SetFloat64", nValueReferences, nValues)) {
        return fmi3Error;
    }
    if (nValueReferences == 0) {
        return fmi3OK;
    }
    NOT_NULL(valueReferences, SetFloat64)
    NOT_NULL(values, SetFloat64)
    return (fmi3Status)tav_set(&I->logic, "fmi3SetFloat64", "Float64", TAV_REAL, valueReferences,
                               nValueReferences, values);
}

fmi3Status fmi3SetInt64(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int64 values[], size_t nValues)
{
    BEGIN(SetInt64)
    if (!scalar_counts(I, "fmi3SetInt64", nValueReferences, nValues)) {
        return fmi3Error;
    }
    if (nValueReferences == 0) {
        return fmi3OK;
    }
    NOT_NULL(valueReferences, SetInt64)
    NOT_NULL(values, SetInt64)
    return (fmi3Status)tav_set_integers(&I->logic, "fmi3SetInt64", "Int64", valueReferences,
                                        nValueReferences, values, sizeof(fmi3Int64));
}

/* the types TAV.fmu has no variable of: any value reference is refused */
static fmi3Status no_such_type(fmi3Instance instance_, unsigned mask, const char* call,
                               const char* kind, const fmi3ValueReference vr[], size_t nvr)
{
    CHECK(mask, call)
    double dummy[1];
    return nvr == 0 ? fmi3OK : (fmi3Status)tav_get(&I->logic, call, kind, (TavType)-1, vr, 1,
                                                    dummy);
}

#define NO_GET(T, CT)                                                                          \
    fmi3Status fmi3Get##T(fmi3Instance instance_, const fmi3ValueReference valueReferences[],   \
                          size_t nValueReferences, CT values[], size_t nValues)                \
    {                                                                                          \
        (void)values, (void)nValues;                                                           \
        return no_such_type(instance_, MASK_fmi3GetValues, "fmi3Get" #T, #T, valueReferences,  \
                            nValueReferences);                                                 \
    }
#define NO_SET(T, CT)                                                                          \
    fmi3Status fmi3Set##T(fmi3Instance instance_, const fmi3ValueReference valueReferences[],   \
                          size_t nValueReferences, const CT values[], size_t nValues)          \
    {                                                                                          \
        (void)values, (void)nValues;                                                           \
        return no_such_type(instance_, MASK_fmi3SetValues, "fmi3Set" #T, #T, valueReferences,  \
                            nValueReferences);                                                 \
    }

NO_GET(Float32, fmi3Float32)
NO_GET(Int8, fmi3Int8)
NO_GET(UInt8, fmi3UInt8)
NO_GET(Int16, fmi3Int16)
NO_GET(UInt16, fmi3UInt16)
NO_GET(Int32, fmi3Int32)
NO_GET(UInt32, fmi3UInt32)
NO_GET(UInt64, fmi3UInt64)
NO_GET(Boolean, fmi3Boolean)
NO_GET(String, fmi3String)
NO_SET(Float32, fmi3Float32)
NO_SET(Int8, fmi3Int8)
NO_SET(UInt8, fmi3UInt8)
NO_SET(Int16, fmi3Int16)
NO_SET(UInt16, fmi3UInt16)
NO_SET(Int32, fmi3Int32)
NO_SET(UInt32, fmi3UInt32)
NO_SET(UInt64, fmi3UInt64)
NO_SET(Boolean, fmi3Boolean)
NO_SET(String, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues)
{
    (void)valueSizes, (void)values, (void)nValues;
    return no_such_type(instance_, MASK_fmi3GetValues, "fmi3GetBinary", "Binary",
                        valueReferences, nValueReferences);
}

fmi3Status fmi3SetBinary(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    (void)valueSizes, (void)values, (void)nValues;
    return no_such_type(instance_, MASK_fmi3SetValues, "fmi3SetBinary", "Binary",
                        valueReferences, nValueReferences);
}

/* -- not provided (the modelDescription does not declare them) ---------------------------------- */

#define NOT_PROVIDED(F, why)                                                               \
    Instance* I = instance(instance_);                                                     \
    if (I != NULL) {                                                                       \
        tav_log(&I->logic, TAV_ERROR, "logStatusError", "fmi3" #F " is not provided by "     \
                "TAV.fmu (" why ")");                                                      \
    }                                                                                      \
    return fmi3Error;

fmi3Status fmi3GetClock(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[])
{
    (void)valueReferences, (void)nValueReferences, (void)values;
    NOT_PROVIDED(GetClock, "no clocks")
}

fmi3Status fmi3SetClock(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[])
{
    (void)valueReferences, (void)nValueReferences, (void)values;
    NOT_PROVIDED(SetClock, "no clocks")
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance_,
                                               fmi3ValueReference valueReference,
                                               size_t* nDependencies)
{
    (void)valueReference, (void)nDependencies;
    NOT_PROVIDED(GetNumberOfVariableDependencies, "the dependencies are in the XML")
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance_, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{
    (void)dependent, (void)elementIndicesOfDependent, (void)independents,
        (void)elementIndicesOfIndependents, (void)dependencyKinds, (void)nDependencies;
    NOT_PROVIDED(GetVariableDependencies, "the dependencies are in the XML")
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance_, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed,
        (void)sensitivity, (void)nSensitivity;
    NOT_PROVIDED(GetDirectionalDerivative, "providesDirectionalDerivatives is false")
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance_, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed,
        (void)sensitivity, (void)nSensitivity;
    NOT_PROVIDED(GetAdjointDerivative, "providesAdjointDerivatives is false")
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance_)
{
    NOT_PROVIDED(EnterConfigurationMode, "no structural parameters")
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance_)
{
    NOT_PROVIDED(ExitConfigurationMode, "no structural parameters")
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences, (void)nValueReferences, (void)intervals, (void)qualifiers;
    NOT_PROVIDED(GetIntervalDecimal, "no clocks")
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions,
        (void)qualifiers;
    NOT_PROVIDED(GetIntervalFraction, "no clocks")
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[])
{
    (void)valueReferences, (void)nValueReferences, (void)shifts;
    NOT_PROVIDED(GetShiftDecimal, "no clocks")
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[])
{
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    NOT_PROVIDED(GetShiftFraction, "no clocks")
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[])
{
    (void)valueReferences, (void)nValueReferences, (void)intervals;
    NOT_PROVIDED(SetIntervalDecimal, "no clocks")
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[])
{
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    NOT_PROVIDED(SetIntervalFraction, "no clocks")
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[])
{
    (void)valueReferences, (void)nValueReferences, (void)shifts;
    NOT_PROVIDED(SetShiftDecimal, "no clocks")
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[])
{
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    NOT_PROVIDED(SetShiftFraction, "no clocks")
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance_)
{
    NOT_PROVIDED(EvaluateDiscreteStates, "no clocks")
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance_, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    (void)valueReferences, (void)nValueReferences, (void)orders, (void)values, (void)nValues;
    NOT_PROVIDED(GetOutputDerivatives, "maxOutputDerivativeOrder is 0")
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance_, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference, (void)activationTime;
    NOT_PROVIDED(ActivateModelPartition, "no Scheduled Execution")
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance_)
{
    BEGIN(EnterStepMode)
    I->state = StepMode;
    return fmi3OK;
}

/* -- FMU state -------------------------------------------------------------------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance instance_, fmi3FMUState* FMUState)
{
    BEGIN(GetFMUState)
    return (fmi3Status)tav_state_get(&I->logic, "fmi3GetFMUState", FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance_, fmi3FMUState FMUState)
{
    BEGIN(SetFMUState)
    return (fmi3Status)tav_state_set(&I->logic, "fmi3SetFMUState", FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance_, fmi3FMUState* FMUState)
{
    BEGIN(FreeFMUState)
    return (fmi3Status)tav_state_free(&I->logic, "fmi3FreeFMUState", FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance_, fmi3FMUState FMUState, size_t* size)
{
    BEGIN(SerializedFMUStateSize)
    NOT_NULL(size, SerializedFMUStateSize)
    (void)FMUState;
    *size = tav_serialized_size();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance_, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size)
{
    BEGIN(SerializeFMUState)
    return (fmi3Status)tav_state_serialize(&I->logic, "fmi3SerializeFMUState", FMUState,
                                           serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance_, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState* FMUState)
{
    BEGIN(DeserializeFMUState)
    return (fmi3Status)tav_state_deserialize(&I->logic, "fmi3DeserializeFMUState",
                                             serializedState, size, FMUState);
}

/* -- Co-Simulation ------------------------------------------------------------------------------------ */

fmi3Status fmi3DoStep(fmi3Instance instance_, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation,
                      fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime)
{
    BEGIN(DoStep)
    (void)noSetFMUStatePriorToCurrentPoint; /* states taken before may still be restored */
    const double t = currentCommunicationPoint, h = communicationStepSize;
    /* a step after a stop that was reported: fmi3Discard, so that an importer that ignores
     * terminateSimulation stops all the same (OMSimulator 2026 does); nothing moves */
    const int already = tav_stopped(&I->logic) && !I->logic.d.stop_unreported;
    TavStatus s = tav_step(&I->logic, t, h);
    const int stopped = tav_stopped(&I->logic);
    int terminate = 0, early = 0;
    double last = t; /* an Error moves nothing */
    if (s == TAV_DISCARD && already) {
        terminate = 1;
        last = tav_event_time(&I->logic); /* where the state and the outputs stand */
    } else if (s == TAV_DISCARD) { /* the stop: the step ends at the event */
        s = TAV_OK;
        terminate = 1;
        last = tav_event_time(&I->logic);
        early = I->early_return_allowed && last < t + h;
    } else if (s == TAV_OK) {
        last = t + h;
    } else {
        terminate = stopped || !I->logic.d.has_flight;
    }
    if (eventHandlingNeeded) {
        *eventHandlingNeeded = fmi3False;
    }
    if (terminateSimulation) {
        *terminateSimulation = terminate ? fmi3True : fmi3False;
    }
    if (earlyReturn) {
        *earlyReturn = early ? fmi3True : fmi3False;
    }
    if (lastSuccessfulTime) {
        *lastSuccessfulTime = last;
    }
    return (fmi3Status)s;
}

/* -- Model Exchange ------------------------------------------------------------------------------------ */

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance_, fmi3Boolean* discreteStatesNeedUpdate,
                                    fmi3Boolean* terminateSimulation,
                                    fmi3Boolean* nominalsOfContinuousStatesChanged,
                                    fmi3Boolean* valuesOfContinuousStatesChanged,
                                    fmi3Boolean* nextEventTimeDefined, fmi3Float64* nextEventTime)
{
    BEGIN(UpdateDiscreteStates)
    int terminate, changed;
    TavStatus s = tav_me_event_update(&I->logic, &terminate, &changed);
    if (discreteStatesNeedUpdate) {
        *discreteStatesNeedUpdate = fmi3False;
    }
    if (terminateSimulation) {
        *terminateSimulation = terminate ? fmi3True : fmi3False;
    }
    if (nominalsOfContinuousStatesChanged) {
        *nominalsOfContinuousStatesChanged = fmi3False;
    }
    if (valuesOfContinuousStatesChanged) {
        *valuesOfContinuousStatesChanged = changed ? fmi3True : fmi3False;
    }
    if (nextEventTimeDefined) {
        *nextEventTimeDefined = fmi3False;
    }
    if (nextEventTime) {
        *nextEventTime = 0.0;
    }
    return (fmi3Status)s;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance_)
{
    BEGIN(EnterContinuousTimeMode)
    I->state = ContinuousTimeMode;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance_,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean* enterEventMode,
                                       fmi3Boolean* terminateSimulation)
{
    BEGIN(CompletedIntegratorStep)
    (void)noSetFMUStatePriorToCurrentPoint;
    NOT_NULL(enterEventMode, CompletedIntegratorStep)
    NOT_NULL(terminateSimulation, CompletedIntegratorStep)
    int terminate;
    TavStatus s = tav_me_completed_step(&I->logic, &terminate);
    *enterEventMode = fmi3False;
    *terminateSimulation = terminate ? fmi3True : fmi3False;
    return (fmi3Status)s;
}

fmi3Status fmi3SetTime(fmi3Instance instance_, fmi3Float64 time)
{
    BEGIN(SetTime)
    return (fmi3Status)tav_me_set_time(&I->logic, time);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance_, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    BEGIN(SetContinuousStates)
    NOT_NULL(continuousStates, SetContinuousStates)
    return (fmi3Status)tav_me_set_states(&I->logic, continuousStates, nContinuousStates);
}

/* initialisation mode: the values at the start point the parameters set so far give */
static void preview(Instance* I)
{
    if (I->state == InitializationMode) {
        tav_preview(&I->logic);
    }
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance_, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    BEGIN(GetContinuousStateDerivatives)
    NOT_NULL(derivatives, GetContinuousStateDerivatives)
    preview(I);
    return (fmi3Status)tav_me_get_derivatives(&I->logic, derivatives, nContinuousStates);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance_, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators)
{
    BEGIN(GetEventIndicators)
    NOT_NULL(eventIndicators, GetEventIndicators)
    preview(I);
    return (fmi3Status)tav_me_get_indicators(&I->logic, eventIndicators, nEventIndicators);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance_, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    BEGIN(GetContinuousStates)
    NOT_NULL(continuousStates, GetContinuousStates)
    preview(I);
    return (fmi3Status)tav_me_get_states(&I->logic, continuousStates, nContinuousStates);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance_, fmi3Float64 nominals[],
                                             size_t nContinuousStates)
{
    BEGIN(GetNominalsOfContinuousStates)
    NOT_NULL(nominals, GetNominalsOfContinuousStates)
    return (fmi3Status)tav_me_get_nominals(&I->logic, nominals, nContinuousStates);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance_, size_t* nEventIndicators)
{
    BEGIN(GetNumberOfEventIndicators)
    NOT_NULL(nEventIndicators, GetNumberOfEventIndicators)
    *nEventIndicators = TAV_N_INDICATORS;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance_, size_t* nContinuousStates)
{
    BEGIN(GetNumberOfContinuousStates)
    NOT_NULL(nContinuousStates, GetNumberOfContinuousStates)
    *nContinuousStates = TAV_N_STATES;
    return fmi3OK;
}
