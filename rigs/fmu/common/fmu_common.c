/* FMI 2.0 co-simulation boilerplate shared by every inertest model (see fmu_common.h). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_common.h"

#define INST ((Instance *)c)
#define CHECK_INST() do { if (!c) return fmi2Error; } while (0)

static void vlog(Instance *m, fmi2Status status, const char *cat, const char *fmt, va_list ap) {
    char buf[512];
    vsnprintf(buf, sizeof buf, fmt, ap);
    if (m->cb && m->cb->logger)
        m->cb->logger(m->cb->componentEnvironment, m->name, status, cat, "%s", buf);
}

void fmu_error(Instance *m, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vlog(m, fmi2Error, "logStatusError", fmt, ap);
    va_end(ap);
}

void fmu_log(Instance *m, const char *fmt, ...) {
    if (!m->logging) return;
    va_list ap;
    va_start(ap, fmt);
    vlog(m, fmi2OK, "logEvents", fmt, ap);
    va_end(ap);
}

static void set_defaults(Instance *m) {
    for (int k = 0; k < NVARS; k++) {
        m->r[k] = VAR_TYPE[k] == 'R' ? VAR_START[k] : 0.0;
        m->iv[k] = VAR_TYPE[k] == 'R' ? 0 : (int)VAR_START[k];
    }
    m->time = 0.0;
    if (m->s) memset(m->s, 0, model_state_size());
}

/* ---- inquiry ---------------------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)n; (void)cats;
    CHECK_INST();
    INST->logging = on;
    return fmi2OK;
}

/* ---- lifecycle ---------------------------------------------------------------------------- */

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *cb,
                              fmi2Boolean visible, fmi2Boolean logging) {
    (void)resources; (void)visible;
    if (type != fmi2CoSimulation) {
        if (cb && cb->logger)
            cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                       "%s supports co-simulation only", MODEL_IDENTIFIER);
        return NULL;
    }
    if (!guid || strcmp(guid, MODEL_GUID) != 0) {
        if (cb && cb->logger)
            cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                       "GUID mismatch: got %s, expected %s", guid ? guid : "(null)", MODEL_GUID);
        return NULL;
    }
    Instance *m = (Instance *)calloc(1, sizeof(Instance));
    if (!m) return NULL;
    m->s = calloc(1, model_state_size() ? model_state_size() : 1);
    if (!m->s) { free(m); return NULL; }
    m->cb = cb;
    m->logging = logging;
    snprintf(m->name, sizeof m->name, "%s", name ? name : MODEL_IDENTIFIER);
    set_defaults(m);
    m->state = ST_INSTANTIATED;
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    if (!c) return;
    free(INST->s);
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol,
                               fmi2Real start, fmi2Boolean stopDef, fmi2Real stop) {
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    CHECK_INST();
    INST->time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    CHECK_INST();
    INST->state = ST_INIT;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    CHECK_INST();
    if (model_init(INST) != 0) { INST->state = ST_ERROR; return fmi2Error; }
    INST->state = ST_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK_INST();
    INST->state = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    CHECK_INST();
    set_defaults(INST);
    INST->state = ST_INSTANTIATED;
    return fmi2OK;
}

/* ---- get / set ------------------------------------------------------------------------------ */

static fmi2Status bad_vr(Instance *m, const char *fn, fmi2ValueReference vr) {
    fmu_error(m, "%s: value reference %u is not a variable of that type", fn, (unsigned)vr);
    return fmi2Error;
}

static fmi2Status check_set(Instance *m, const char *fn, fmi2ValueReference vr, char type) {
    if (vr >= NVARS || VAR_TYPE[vr] != type) return bad_vr(m, fn, vr);
    char caus = VAR_CAUS[vr];
    if (caus == 'o' || caus == 'l') {
        fmu_error(m, "%s: variable %s is an output and cannot be set", fn, VAR_NAME[vr]);
        return fmi2Error;
    }
    if (caus == 'p' && m->state != ST_INSTANTIATED && m->state != ST_INIT) {
        fmu_error(m, "%s: parameter %s can only be set before initialization ends", fn,
                  VAR_NAME[vr]);
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    CHECK_INST();
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= NVARS || VAR_TYPE[vr[k]] != 'R') return bad_vr(INST, "fmi2GetReal", vr[k]);
        v[k] = INST->r[vr[k]];
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    CHECK_INST();
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= NVARS || VAR_TYPE[vr[k]] != 'I') return bad_vr(INST, "fmi2GetInteger", vr[k]);
        v[k] = INST->iv[vr[k]];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    CHECK_INST();
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= NVARS || VAR_TYPE[vr[k]] != 'B') return bad_vr(INST, "fmi2GetBoolean", vr[k]);
        v[k] = INST->iv[vr[k]] ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)v;
    CHECK_INST();
    return n ? bad_vr(INST, "fmi2GetString", vr[0]) : fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    CHECK_INST();
    for (size_t k = 0; k < n; k++) {
        if (check_set(INST, "fmi2SetReal", vr[k], 'R') != fmi2OK) return fmi2Error;
        INST->r[vr[k]] = v[k];
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    CHECK_INST();
    for (size_t k = 0; k < n; k++) {
        if (check_set(INST, "fmi2SetInteger", vr[k], 'I') != fmi2OK) return fmi2Error;
        INST->iv[vr[k]] = v[k];
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    CHECK_INST();
    for (size_t k = 0; k < n; k++) {
        if (check_set(INST, "fmi2SetBoolean", vr[k], 'B') != fmi2OK) return fmi2Error;
        INST->iv[vr[k]] = v[k] ? 1 : 0;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)v;
    CHECK_INST();
    return n ? bad_vr(INST, "fmi2SetString", vr[0]) : fmi2OK;
}

/* ---- FMU state (snapshot by copy; no serialization) ------------------------------------------ */

typedef struct { Instance inst; void *s; } Snapshot;

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *st) {
    CHECK_INST();
    Snapshot *snap = (Snapshot *)(*st);
    if (!snap) {
        snap = (Snapshot *)calloc(1, sizeof(Snapshot));
        if (!snap) return fmi2Error;
        snap->s = calloc(1, model_state_size() ? model_state_size() : 1);
        if (!snap->s) { free(snap); return fmi2Error; }
    }
    snap->inst = *INST;
    memcpy(snap->s, INST->s, model_state_size());
    *st = snap;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate st) {
    CHECK_INST();
    Snapshot *snap = (Snapshot *)st;
    if (!snap) return fmi2Error;
    void *s = INST->s;
    const fmi2CallbackFunctions *cb = INST->cb;
    *INST = snap->inst;
    INST->s = s;
    INST->cb = cb;
    memcpy(INST->s, snap->s, model_state_size());
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *st) {
    (void)c;
    if (st && *st) {
        free(((Snapshot *)*st)->s);
        free(*st);
        *st = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate st, size_t *size) {
    (void)st; (void)size;
    CHECK_INST();
    fmu_error(INST, "FMU state serialization is not supported");
    return fmi2Error;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate st, fmi2Byte b[], size_t n) {
    (void)st; (void)b; (void)n;
    CHECK_INST();
    fmu_error(INST, "FMU state serialization is not supported");
    return fmi2Error;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *st) {
    (void)b; (void)n; (void)st;
    CHECK_INST();
    fmu_error(INST, "FMU state serialization is not supported");
    return fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)du; (void)dz;
    CHECK_INST();
    fmu_error(INST, "directional derivatives are not supported");
    return fmi2Error;
}

/* ---- co-simulation ---------------------------------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) {
    (void)vr; (void)n; (void)order; (void)v;
    CHECK_INST();
    fmu_error(INST, "input derivatives are not supported");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) {
    (void)vr; (void)n; (void)order; (void)v;
    CHECK_INST();
    fmu_error(INST, "output derivatives are not supported");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    (void)noSetPrior;
    CHECK_INST();
    Instance *m = INST;
    if (m->state != ST_STEP) {
        fmu_error(m, "fmi2DoStep called outside step mode");
        return fmi2Error;
    }
    if (h < 0.0) {
        fmu_error(m, "fmi2DoStep: negative step size %g", h);
        return fmi2Error;
    }
    if (model_step(m, t, h) != 0) { m->state = ST_ERROR; return fmi2Error; }
    m->time = t + h;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { CHECK_INST(); return fmi2Error; }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)k; CHECK_INST(); *v = fmi2OK; return fmi2OK;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    CHECK_INST();
    if (k == fmi2LastSuccessfulTime) { *v = INST->time; return fmi2OK; }
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)k; (void)v; CHECK_INST(); return fmi2Discard;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)k; (void)v; CHECK_INST(); return fmi2Discard;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)k; (void)v; CHECK_INST(); return fmi2Discard;
}
