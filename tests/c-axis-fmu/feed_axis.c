/*
 * FeedAxis: a ball-screw feed axis as an FMI 2.0 co-simulation FMU, written in C against the
 * standard FMI 2.0 headers, as another tool would export it. It is the test plant pilc did not
 * make the usual way: other variable names (drive.iq, table.position, table.friction), other
 * units (the position in mm, the lead in mm per revolution), other parameters (inertia,
 * damping, kt, lead, coulomb, presliding), a friction law of its own, no FMU-state support,
 * and a fixed solver that takes communication steps of at most 0.5 ms.
 *
 *   inertia * w' = kt * iq - damping * w - T_f,   th' = w,   x = R th,  R = lead / (2 pi)
 *
 * Rolling friction T_f, a function of the screw angle along each monotone stretch of motion
 * (a branch starting at th_rev with friction T_rev, direction s = +-1):
 *   tanh (default):  T_f = s T_c + (T_rev - s T_c) (1 - tanh(u)),  u = |th - th_rev| / th_0
 *   exponential:     T_f = s T_c + (T_rev - s T_c) exp(-2 u)
 * th_0 is chosen so that after a reversal from -T_c the friction reaches +0.95 T_c after the
 * travel `presliding` (atanh(0.975) for tanh, ln(40)/2 for exponential).
 *
 * Compiled with -DFEED_AXIS_NO_RESET, fmi2Reset fails (as in FMUs that do not implement it):
 * a master must free the instance and instantiate it again.
 *
 * Build: tests/c-axis-fmu/build.sh (defines FEED_AXIS_GUID).
 */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#ifndef FEED_AXIS_GUID
#error "FEED_AXIS_GUID must be defined (build.sh does it)"
#endif

#define MAX_STEP 5e-4 /* largest communication step [s] */
#define PI 3.14159265358979323846

/* Real value references. */
enum {
    VR_IQ,
    VR_POSITION,
    VR_VELOCITY,
    VR_FRICTION,
    VR_INERTIA,
    VR_DAMPING,
    VR_KT,
    VR_LEAD,
    VR_COULOMB,
    VR_PRESLIDING,
    N_REALS
};
/* Integer (and Enumeration) value references. */
enum { VR_LAW, VR_STEPS, N_INTEGERS };
/* Boolean value references. */
enum { VR_ENABLED, N_BOOLEANS };

enum { LAW_TANH = 1, LAW_EXPONENTIAL = 2 };

typedef enum { INSTANTIATED, INITIALIZATION, STEP, TERMINATED, ERROR } Mode;

typedef struct {
    /* parameters (FMU units) and the input */
    double iq, inertia, damping, kt, lead_mm, coulomb, presliding_mm;
    int law, steps, enabled;
    /* state */
    double time, th, w, th_rev, t_rev;
    int dir; /* direction of the current branch: +1, -1, or 0 before the first motion */
    Mode mode;
    char *name;
    const fmi2CallbackFunctions *cb;
    int logging;
} Axis;

static void logf_(Axis *a, fmi2Status status, const char *category, const char *fmt, ...) {
    char msg[512];
    va_list ap;
    if (!a->cb || !a->cb->logger) return;
    if (status == fmi2OK && !a->logging) return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    a->cb->logger(a->cb->componentEnvironment, a->name, status, category, "%s", msg);
}

static fmi2Status fail(Axis *a, const char *fmt, const char *what) {
    logf_(a, fmi2Error, "logStatusError", fmt, what);
    return fmi2Error;
}

static void set_defaults(Axis *a) {
    a->iq = 0.0;
    a->inertia = 0.012;
    a->damping = 0.15;
    a->kt = 0.9;
    a->lead_mm = 10.0;
    a->coulomb = 2.5;
    a->presliding_mm = 0.008;
    a->law = LAW_TANH;
    a->steps = 10;
    a->enabled = 1;
}

static void set_initial_state(Axis *a) {
    a->time = 0.0;
    a->th = a->w = a->th_rev = a->t_rev = 0.0;
    a->dir = 0;
}

/* Lead per radian [m/rad]. */
static double lead_r(const Axis *a) { return a->lead_mm * 1e-3 / (2.0 * PI); }

/* Angle scale th_0 of the friction law [rad]. */
static double th0(const Axis *a) {
    double width = a->presliding_mm * 1e-3 / lead_r(a);
    return a->law == LAW_TANH ? width / atanh(0.975) : width / (0.5 * log(40.0));
}

static double friction(const Axis *a, double th) {
    double s = (double)a->dir, u, decay;
    if (!a->enabled) return 0.0;
    if (a->dir == 0) return a->t_rev;
    u = s * (th - a->th_rev) / th0(a);
    if (u < 0.0) u = 0.0;
    decay = a->law == LAW_TANH ? 2.0 / (1.0 + exp(2.0 * u)) : exp(-2.0 * u);
    return s * a->coulomb + (a->t_rev - s * a->coulomb) * decay;
}

static double accel(const Axis *a, double th, double w) {
    return (a->kt * a->iq - a->damping * w - friction(a, th)) / a->inertia;
}

/* One RK4 step of length h on the current branch, then a new branch if the motion reversed. */
static void rk4(Axis *a, double h) {
    double th = a->th, w = a->w;
    double k1t = w, k1w = accel(a, th, w);
    double k2t = w + 0.5 * h * k1w, k2w = accel(a, th + 0.5 * h * k1t, w + 0.5 * h * k1w);
    double k3t = w + 0.5 * h * k2w, k3w = accel(a, th + 0.5 * h * k2t, w + 0.5 * h * k2w);
    double k4t = w + h * k3w, k4w = accel(a, th + h * k3t, w + h * k3w);
    double th_new = th + h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
    double w_new = w + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
    int s = (w_new > 0.0) - (w_new < 0.0);
    if (s != 0 && s != a->dir) {
        a->t_rev = friction(a, th_new);
        a->th_rev = th_new;
        a->dir = s;
    }
    a->th = th_new;
    a->w = w_new;
}

static int check_parameters(Axis *a) {
    const char *bad = NULL;
    if (!(a->inertia > 0.0 && isfinite(a->inertia))) bad = "inertia must be > 0";
    else if (!(a->damping >= 0.0 && isfinite(a->damping))) bad = "damping must be >= 0";
    else if (!(a->kt > 0.0 && isfinite(a->kt))) bad = "kt must be > 0";
    else if (!(a->lead_mm > 0.0 && isfinite(a->lead_mm))) bad = "lead must be > 0";
    else if (!(a->coulomb >= 0.0 && isfinite(a->coulomb))) bad = "coulomb must be >= 0";
    else if (!(a->presliding_mm > 0.0 && isfinite(a->presliding_mm))) bad = "presliding must be > 0";
    else if (a->law != LAW_TANH && a->law != LAW_EXPONENTIAL) bad = "friction.law must be 1 (tanh) or 2 (exponential)";
    else if (a->steps < 1 || a->steps > 10000) bad = "solver.steps must be in 1..10000";
    if (bad) {
        logf_(a, fmi2Error, "logStatusError", "invalid parameters: %s", bad);
        a->mode = ERROR;
        return 0;
    }
    return 1;
}

/* ---- FMI 2.0 common functions ---- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    Axis *a = (Axis *)c;
    (void)n;
    (void)cats;
    if (!a) return fmi2Error;
    a->logging = on;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Axis *a;
    (void)resources;
    (void)visible;
    if (!cb || !cb->logger || !name || !name[0]) return NULL;
    if (type != fmi2CoSimulation) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "FeedAxis is a co-simulation FMU only");
        return NULL;
    }
    if (!guid || strcmp(guid, FEED_AXIS_GUID) != 0) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "wrong GUID %s (expected %s)", guid ? guid : "(null)", FEED_AXIS_GUID);
        return NULL;
    }
    a = (Axis *)calloc(1, sizeof(Axis));
    if (!a) return NULL;
    a->name = (char *)malloc(strlen(name) + 1);
    if (!a->name) {
        free(a);
        return NULL;
    }
    strcpy(a->name, name);
    a->cb = cb;
    a->logging = logging;
    set_defaults(a);
    set_initial_state(a);
    a->mode = INSTANTIATED;
    return a;
}

void fmi2FreeInstance(fmi2Component c) {
    Axis *a = (Axis *)c;
    if (!a) return;
    free(a->name);
    free(a);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean stop_defined, fmi2Real stop) {
    Axis *a = (Axis *)c;
    (void)tol_defined;
    (void)tol;
    (void)stop_defined;
    (void)stop;
    if (!a) return fmi2Error;
    if (a->mode != INSTANTIATED) return fail(a, "%s: only after fmi2Instantiate", "fmi2SetupExperiment");
    if (t0 != 0.0) return fail(a, "%s: the start time must be 0", "fmi2SetupExperiment");
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Axis *a = (Axis *)c;
    if (!a) return fmi2Error;
    if (a->mode != INSTANTIATED) return fail(a, "%s: illegal call sequence", "fmi2EnterInitializationMode");
    a->mode = INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Axis *a = (Axis *)c;
    if (!a) return fmi2Error;
    if (a->mode != INITIALIZATION) return fail(a, "%s: illegal call sequence", "fmi2ExitInitializationMode");
    if (!check_parameters(a)) return fmi2Error;
    set_initial_state(a);
    a->mode = STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Axis *a = (Axis *)c;
    if (!a) return fmi2Error;
    if (a->mode != STEP && a->mode != ERROR) return fail(a, "%s: illegal call sequence", "fmi2Terminate");
    a->mode = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Axis *a = (Axis *)c;
    if (!a) return fmi2Error;
#ifdef FEED_AXIS_NO_RESET
    return fail(a, "%s is not supported by this FMU: free the instance and instantiate it again",
                "fmi2Reset");
#else
    set_defaults(a);
    set_initial_state(a);
    a->mode = INSTANTIATED;
    return fmi2OK;
#endif
}

/* ---- getters and setters ---- */

static double output_real(const Axis *a, fmi2ValueReference vr) {
    switch (vr) {
    case VR_IQ: return a->iq;
    case VR_POSITION: return lead_r(a) * a->th * 1e3;
    case VR_VELOCITY: return lead_r(a) * a->w * 1e3;
    case VR_FRICTION: return friction(a, a->th);
    case VR_INERTIA: return a->inertia;
    case VR_DAMPING: return a->damping;
    case VR_KT: return a->kt;
    case VR_LEAD: return a->lead_mm;
    case VR_COULOMB: return a->coulomb;
    default: return a->presliding_mm;
    }
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Axis *a = (Axis *)c;
    size_t k;
    if (!a) return fmi2Error;
    if (n > 0 && (!vr || !v)) return fail(a, "%s: NULL array", "fmi2GetReal");
    for (k = 0; k < n; k++) {
        if (vr[k] >= N_REALS) return fail(a, "%s: unknown value reference", "fmi2GetReal");
        v[k] = output_real(a, vr[k]);
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Axis *a = (Axis *)c;
    size_t k;
    if (!a) return fmi2Error;
    if (n > 0 && (!vr || !v)) return fail(a, "%s: NULL array", "fmi2GetInteger");
    for (k = 0; k < n; k++) {
        if (vr[k] >= N_INTEGERS) return fail(a, "%s: unknown value reference", "fmi2GetInteger");
        v[k] = vr[k] == VR_LAW ? a->law : a->steps;
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Axis *a = (Axis *)c;
    size_t k;
    if (!a) return fmi2Error;
    if (n > 0 && (!vr || !v)) return fail(a, "%s: NULL array", "fmi2GetBoolean");
    for (k = 0; k < n; k++) {
        if (vr[k] >= N_BOOLEANS) return fail(a, "%s: unknown value reference", "fmi2GetBoolean");
        v[k] = a->enabled;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)vr;
    (void)v;
    if (!c) return fmi2Error;
    return n == 0 ? fmi2OK : fail((Axis *)c, "%s: the FMU has no String variables", "fmi2GetString");
}

/* Parameters may change only before initialisation ends. */
static int tunable(Axis *a, const char *call) {
    if (a->mode == INSTANTIATED || a->mode == INITIALIZATION) return 1;
    fail(a, "%s: parameters are fixed after initialisation", call);
    return 0;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Axis *a = (Axis *)c;
    size_t k;
    if (!a) return fmi2Error;
    if (n > 0 && (!vr || !v)) return fail(a, "%s: NULL array", "fmi2SetReal");
    for (k = 0; k < n; k++) {
        if (!isfinite(v[k])) return fail(a, "%s: not a finite number", "fmi2SetReal");
        switch (vr[k]) {
        case VR_IQ: a->iq = v[k]; break;
        case VR_INERTIA: if (!tunable(a, "fmi2SetReal")) return fmi2Error; a->inertia = v[k]; break;
        case VR_DAMPING: if (!tunable(a, "fmi2SetReal")) return fmi2Error; a->damping = v[k]; break;
        case VR_KT: if (!tunable(a, "fmi2SetReal")) return fmi2Error; a->kt = v[k]; break;
        case VR_LEAD: if (!tunable(a, "fmi2SetReal")) return fmi2Error; a->lead_mm = v[k]; break;
        case VR_COULOMB: if (!tunable(a, "fmi2SetReal")) return fmi2Error; a->coulomb = v[k]; break;
        case VR_PRESLIDING: if (!tunable(a, "fmi2SetReal")) return fmi2Error; a->presliding_mm = v[k]; break;
        default: return fail(a, "%s: not an input or parameter", "fmi2SetReal");
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Axis *a = (Axis *)c;
    size_t k;
    if (!a) return fmi2Error;
    if (n > 0 && (!vr || !v)) return fail(a, "%s: NULL array", "fmi2SetInteger");
    for (k = 0; k < n; k++) {
        if (vr[k] >= N_INTEGERS) return fail(a, "%s: unknown value reference", "fmi2SetInteger");
        if (!tunable(a, "fmi2SetInteger")) return fmi2Error;
        if (vr[k] == VR_LAW) a->law = v[k];
        else a->steps = v[k];
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    Axis *a = (Axis *)c;
    size_t k;
    if (!a) return fmi2Error;
    if (n > 0 && (!vr || !v)) return fail(a, "%s: NULL array", "fmi2SetBoolean");
    for (k = 0; k < n; k++) {
        if (vr[k] >= N_BOOLEANS) return fail(a, "%s: unknown value reference", "fmi2SetBoolean");
        if (!tunable(a, "fmi2SetBoolean")) return fmi2Error;
        a->enabled = v[k] != fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)vr;
    (void)v;
    if (!c) return fmi2Error;
    return n == 0 ? fmi2OK : fail((Axis *)c, "%s: the FMU has no String variables", "fmi2SetString");
}

/* ---- what this FMU does not support ---- */

#define UNSUPPORTED(call)                                                                      \
    do {                                                                                       \
        if (!c) return fmi2Error;                                                              \
        return fail((Axis *)c, "%s is not supported by this FMU", call);                       \
    } while (0)

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; UNSUPPORTED("fmi2GetFMUstate"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; UNSUPPORTED("fmi2SetFMUstate"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; UNSUPPORTED("fmi2FreeFMUstate"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s;
    (void)n;
    UNSUPPORTED("fmi2SerializedFMUstateSize");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)s;
    (void)b;
    (void)n;
    UNSUPPORTED("fmi2SerializeFMUstate");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)b;
    (void)n;
    (void)s;
    UNSUPPORTED("fmi2DeSerializeFMUstate");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real du[],
                                        fmi2Real dz[]) {
    (void)u;
    (void)nu;
    (void)z;
    (void)nz;
    (void)du;
    (void)dz;
    UNSUPPORTED("fmi2GetDirectionalDerivative");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) {
    (void)vr;
    (void)n;
    (void)order;
    (void)v;
    UNSUPPORTED("fmi2SetRealInputDerivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) {
    (void)vr;
    (void)n;
    (void)order;
    (void)v;
    UNSUPPORTED("fmi2GetRealOutputDerivatives");
}
fmi2Status fmi2CancelStep(fmi2Component c) { UNSUPPORTED("fmi2CancelStep"); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)k;
    (void)v;
    UNSUPPORTED("fmi2GetStatus");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    Axis *a = (Axis *)c;
    if (a && v && k == fmi2LastSuccessfulTime) {
        *v = a->time;
        return fmi2OK;
    }
    UNSUPPORTED("fmi2GetRealStatus (other than fmi2LastSuccessfulTime)");
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)k;
    (void)v;
    UNSUPPORTED("fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)k;
    (void)v;
    UNSUPPORTED("fmi2GetBooleanStatus");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)k;
    (void)v;
    UNSUPPORTED("fmi2GetStringStatus");
}

/* ---- co-simulation ---- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Axis *a = (Axis *)c;
    double sub;
    int k, n;
    (void)no_prior;
    if (!a) return fmi2Error;
    if (a->mode != STEP) return fail(a, "%s: illegal call sequence", "fmi2DoStep");
    if (!(h > 0.0) || !isfinite(h) || !isfinite(t))
        return fail(a, "%s: the step must be a positive finite number", "fmi2DoStep");
    if (fabs(t - a->time) > 1e-9 * (fabs(a->time) > 1.0 ? fabs(a->time) : 1.0)) {
        logf_(a, fmi2Error, "logStatusError",
              "fmi2DoStep: the step starts at %.9g s, the last one ended at %.9g s", t, a->time);
        return fmi2Error;
    }
    if (h > MAX_STEP * (1.0 + 1e-9)) {
        logf_(a, fmi2Error, "logStatusError",
              "fmi2DoStep: the communication step %.6g s is larger than the fixed solver step "
              "%.6g s; step more often (pilc: [plant] substeps)",
              h, MAX_STEP);
        return fmi2Error;
    }
    n = a->steps;
    sub = h / n;
    for (k = 0; k < n; k++) rk4(a, sub);
    if (!isfinite(a->th) || !isfinite(a->w)) {
        a->mode = ERROR;
        logf_(a, fmi2Error, "logStatusError", "fmi2DoStep: the state is no longer finite at t = %g s", t);
        return fmi2Error;
    }
    a->time = t + h;
    return fmi2OK;
}
