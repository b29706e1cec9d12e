/* HeavyLagPlant: a differential-drive robot as an FMI 2.0 Co-Simulation FMU, written apart
 * from the project to test the tuner against a plant that is not ours. It is heavier than
 * WmrPlant (m = 80 kg, J = 8 kg m^2), its motors follow the commanded torques with a first
 * order lag (tau' = (tau_cmd - tau) / T), it integrates with `substeps` explicit Euler steps
 * per communication step, and its variables have other names. Heading from the y axis, as in
 * the paper. The FMI types are declared here so the file needs no headers. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))

#ifdef HOST_SYMBOL
/* Built with -DHOST_SYMBOL=NAME, the library needs NAME from the host process, as PythonFMU's
 * need libpython's `_Py_NoneStruct`: a data reference, so the loader resolves it at dlopen
 * even with lazy binding, and fails when nothing provides it. */
extern char HOST_SYMBOL;
EXPORT const void *host_symbol_address = &HOST_SYMBOL;
#endif
#define GUID "{4d1c7a52-98e3-4f0b-a6d2-5e3b9c0f7a11}"
#define N_REALS 18

/* Value references, as in modelDescription.xml. */
enum {
    TORQUE_LEFT, TORQUE_RIGHT, POS_X, POS_Y, HEADING, SPEED, YAW_RATE, MASS, INERTIA,
    HALF_TRACK, WHEEL_RADIUS, MOTOR_LAG, X_START, Y_START, HEADING_START, SUBSTEPS,
    APPLIED_LEFT, APPLIED_RIGHT
};

typedef struct {
    fmi2Real r[N_REALS];
    fmi2Integer substeps;
    fmi2Real time;
    int running; /* after fmi2ExitInitializationMode: parameters are fixed */
    fmi2String name;
    fmi2CallbackFunctions cb;
} Plant;

static void say(Plant *p, fmi2Status status, const char *message) {
    if (p->cb.logger) p->cb.logger(p->cb.componentEnvironment, p->name, status, "logStatusError", "%s", message);
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi2OK;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)resources; (void)visible; (void)logging;
    if (type != fmi2CoSimulation || guid == NULL || strcmp(guid, GUID) != 0) return NULL;
    Plant *p = calloc(1, sizeof(Plant));
    if (p == NULL) return NULL;
    if (cb) p->cb = *cb;
    p->name = name;
    p->r[MASS] = 80.0;
    p->r[INERTIA] = 8.0;
    p->r[HALF_TRACK] = 0.25;
    p->r[WHEEL_RADIUS] = 0.1;
    p->r[MOTOR_LAG] = 0.05;
    p->r[X_START] = -0.5;
    p->r[Y_START] = -0.5;
    p->r[HEADING_START] = -0.7;
    p->substeps = 4;
    p->r[POS_X] = p->r[X_START];
    p->r[POS_Y] = p->r[Y_START];
    p->r[HEADING] = p->r[HEADING_START];
    return p;
}

EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                                      fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tol_defined; (void)tol; (void)stop_defined; (void)stop;
    ((Plant *)c)->time = start;
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Plant *p = c;
    if (!(p->r[MASS] > 0 && p->r[INERTIA] > 0 && p->r[HALF_TRACK] > 0 && p->r[WHEEL_RADIUS] > 0 &&
          p->r[MOTOR_LAG] > 0 && p->substeps >= 1)) {
        say(p, fmi2Error, "mass, inertia, half_track, wheel_radius and motor_lag must be positive, substeps at least 1");
        return fmi2Error;
    }
    p->running = 1;
    p->r[POS_X] = p->r[X_START];
    p->r[POS_Y] = p->r[Y_START];
    p->r[HEADING] = p->r[HEADING_START];
    p->r[SPEED] = 0.0;
    p->r[YAW_RATE] = 0.0;
    p->r[APPLIED_LEFT] = 0.0;
    p->r[APPLIED_RIGHT] = 0.0;
    return fmi2OK;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { (void)c; return fmi2Error; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Plant *p = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_REALS || vr[i] == SUBSTEPS) return fmi2Error;
        value[i] = p->r[vr[i]];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Plant *p = c;
    for (size_t i = 0; i < n; i++) {
        fmi2ValueReference r = vr[i];
        int input = r == TORQUE_LEFT || r == TORQUE_RIGHT;
        int parameter = r >= MASS && r <= HEADING_START;
        if (!input && !(parameter && !p->running)) {
            say(p, fmi2Error, "fmi2SetReal: not an input, nor a parameter before the end of initialisation");
            return fmi2Error;
        }
        p->r[r] = value[i];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != SUBSTEPS) return fmi2Error;
        value[i] = ((Plant *)c)->substeps;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer value[]) {
    Plant *p = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != SUBSTEPS || p->running) return fmi2Error;
        p->substeps = value[i];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean value[]) {
    (void)c; (void)vr; (void)value;
    return n == 0 ? fmi2OK : fmi2Error;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean value[]) {
    (void)c; (void)vr; (void)value;
    return n == 0 ? fmi2OK : fmi2Error;
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String value[]) {
    (void)c; (void)vr; (void)value;
    return n == 0 ? fmi2OK : fmi2Error;
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String value[]) {
    (void)c; (void)vr; (void)value;
    return n == 0 ? fmi2OK : fmi2Error;
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    (void)no_prior;
    Plant *p = c;
    fmi2Real *r = p->r;
    const fmi2Real dt = h / p->substeps;
    for (int k = 0; k < p->substeps; k++) {
        const fmi2Real tl = r[APPLIED_LEFT], tr = r[APPLIED_RIGHT];
        const fmi2Real v_dot = (tl + tr) / (r[MASS] * r[WHEEL_RADIUS]);
        const fmi2Real w_dot = (tl - tr) * r[HALF_TRACK] / (r[INERTIA] * r[WHEEL_RADIUS]);
        const fmi2Real v = r[SPEED], w = r[YAW_RATE], th = r[HEADING];
        r[POS_X] += dt * (-v * sin(th));
        r[POS_Y] += dt * (v * cos(th));
        r[HEADING] += dt * w;
        r[SPEED] += dt * v_dot;
        r[YAW_RATE] += dt * w_dot;
        r[APPLIED_LEFT] += dt * (r[TORQUE_LEFT] - tl) / r[MOTOR_LAG];
        r[APPLIED_RIGHT] += dt * (r[TORQUE_RIGHT] - tr) / r[MOTOR_LAG];
    }
    p->time = t + h;
    for (int i = POS_X; i <= YAW_RATE; i++) {
        if (!isfinite(r[i]) || fabs(r[i]) > 1e6) {
            say(p, fmi2Discard, "the state left the finite range");
            return fmi2Discard;
        }
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }

EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = ((Plant *)c)->time;
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)c;
    if (s != fmi2Terminated) return fmi2Discard;
    *value = 0;
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}

/* Not supported: each exists (importers bind every symbol) and refuses. */
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)c; (void)s; (void)n; return fmi2Error; }
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)c; (void)s; (void)b; (void)n; return fmi2Error; }
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)c; (void)b; (void)n; (void)s; return fmi2Error; }
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return fmi2Error;
}
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], const fmi2Real value[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)value;
    return fmi2Error;
}
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], fmi2Real value[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)value;
    return fmi2Error;
}
EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2Error; }
EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, void *info) { (void)c; (void)info; return fmi2Error; }
EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2Error; }
EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean a, fmi2Boolean *b, fmi2Boolean *d) { (void)c; (void)a; (void)b; (void)d; return fmi2Error; }
EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { (void)c; (void)t; return fmi2Error; }
EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) { (void)c; (void)x; (void)n; return fmi2Error; }
EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real d[], size_t n) { (void)c; (void)d; (void)n; return fmi2Error; }
EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real e[], size_t n) { (void)c; (void)e; (void)n; return fmi2Error; }
EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { (void)c; (void)x; (void)n; return fmi2Error; }
EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { (void)c; (void)x; (void)n; return fmi2Error; }
