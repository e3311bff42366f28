/* The C core as a shared library for the seatmodel Python API (seatmodel/core.py, ctypes):
 * the FMU's model (seated_human.c) without an FMI glue, so that `seatmodel.Simulator` and
 * `simulate` run the very code the FMU runs. Not part of the FMU binaries.
 *
 * Every call runs in the "C" locale of its thread (platform.h). MuJoCo warnings are
 * collected per core and read with smc_warnings (the Python side turns them into Python
 * warnings). Units as in model.h.
 */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checks.h"
#include "model.h"
#include "platform.h"

typedef struct {
    SmModel *sm;
    SmCLocale c_locale;
    SmLocaleScope scope;
    char warnings[4096]; /* warnings since the last smc_warnings, one per line */
} Core;

static void collect(void *ctx, int status, const char *text)
{
    (void)status;
    Core *c = ctx;
    const size_t used = strlen(c->warnings);
    if (used + 2 < sizeof c->warnings)
        snprintf(c->warnings + used, sizeof c->warnings - used, "%s\n", text);
}

static SmLog log_of(Core *c) { return (SmLog){collect, c}; }

static Core *core_new(void)
{
    Core *c = calloc(1, sizeof *c);
    if (c) sm_c_locale_new(&c->c_locale);
    return c;
}

static void core_free(Core *c)
{
    if (!c) return;
    sm_model_free(c->sm);
    sm_c_locale_free(&c->c_locale);
    free(c);
}

#define ENTER(c) sm_c_locale_enter(&(c)->c_locale, &(c)->scope)
#define LEAVE(c) sm_c_locale_leave(&(c)->c_locale, &(c)->scope)

/* Table sizes the Python side checks against its own tables. */
SM_EXPORT int smc_n_inputs(void) { return SM_N_INPUTS; }
SM_EXPORT int smc_n_outputs(void) { return SM_N_OUTPUTS; }
SM_EXPORT int smc_n_parameters(void) { return SM_N_PARAMETERS; }
SM_EXPORT const char *smc_mujoco_version(void) { return sm_mujoco_version(); }

/* A core holding `sm` (NULL: failed, freed); sm made by `make` in the C locale. */
typedef SmModel *(*MakeFn)(const void *args, const SmLog *log, char *err, size_t n_err,
                           int *code);

static void *core_of(MakeFn make, const void *args, char *err, size_t n_err, int *code)
{
    Core *c = core_new();
    if (!c) {
        snprintf(err, n_err, "out of memory");
        *code = SM_FAILED;
        return NULL;
    }
    SmLog log = log_of(c);
    ENTER(c);
    c->sm = make(args, &log, err, n_err, code);
    LEAVE(c);
    if (!c->sm) {
        core_free(c);
        return NULL;
    }
    return c;
}

typedef struct {
    const char *resources, *name, *xml, *out_text;
    const double *params;
    const void *state;
    size_t size;
} MakeArgs;

static SmModel *make_from_params(const void *args, const SmLog *log, char *err, size_t n_err,
                                 int *code)
{
    const MakeArgs *a = args;
    return a->state ? sm_model_from_state(a->resources, a->params, a->state, a->size, log, err,
                                          n_err, code)
                    : sm_model_new(a->resources, a->params, log, err, n_err, code);
}

static SmModel *make_from_text(const void *args, const SmLog *log, char *err, size_t n_err,
                               int *code)
{
    const MakeArgs *a = args;
    return sm_model_from_text(a->name, a->xml, a->out_text, a->state, a->size, log, err, n_err,
                              code);
}

/* sm_model_new (state NULL) or sm_model_from_state. NULL on failure (err, *code). */
SM_EXPORT void *smc_new(const char *resources, const double *params, const void *state,
                        size_t size, char *err, size_t n_err, int *code)
{
    const MakeArgs a = {.resources = resources, .params = params, .state = state, .size = size};
    return core_of(make_from_params, &a, err, n_err, code);
}

/* sm_model_from_text. NULL on failure (err, *code). */
SM_EXPORT void *smc_from_text(const char *name, const char *xml, const char *out_text,
                              const void *state, size_t size, char *err, size_t n_err,
                              int *code)
{
    const MakeArgs a = {.name = name, .xml = xml, .out_text = out_text, .state = state,
                        .size = size};
    return core_of(make_from_text, &a, err, n_err, code);
}

/* sm_model_text; free the result with smc_free_text. */
SM_EXPORT char *smc_text(const char *resources, const double *params, char *err, size_t n_err)
{
    SmCLocale loc;
    SmLocaleScope scope;
    sm_c_locale_new(&loc);
    sm_c_locale_enter(&loc, &scope);
    char *xml = sm_model_text(resources, params, err, n_err);
    sm_c_locale_leave(&loc, &scope);
    sm_c_locale_free(&loc);
    return xml;
}

SM_EXPORT void smc_free_text(char *text) { free(text); }
SM_EXPORT void smc_free(void *core) { core_free(core); }
SM_EXPORT const char *smc_xml(void *core) { return sm_model_xml(((Core *)core)->sm); }
SM_EXPORT const char *smc_origin(void *core) { return sm_model_origin(((Core *)core)->sm); }
SM_EXPORT double smc_time(void *core) { return sm_model_time(((Core *)core)->sm); }

/* The warnings collected since the last call (one per line; "" if none), then cleared:
 * copied into buf (n bytes). */
SM_EXPORT void smc_warnings(void *core, char *buf, size_t n)
{
    Core *c = core;
    snprintf(buf, n, "%s", c->warnings);
    c->warnings[0] = 0;
}

SM_EXPORT int smc_reset(void *core, char *err, size_t n_err)
{
    Core *c = core;
    SmLog log = log_of(c);
    ENTER(c);
    const int rc = sm_model_reset(c->sm, &log, err, n_err);
    LEAVE(c);
    return rc;
}

SM_EXPORT size_t smc_state_size(void *core) { return sm_model_state_size(((Core *)core)->sm); }

SM_EXPORT int smc_get_state(void *core, void *buf, size_t size, char *err, size_t n_err)
{
    Core *c = core;
    SmLog log = log_of(c);
    ENTER(c);
    const int rc = sm_model_get_state(c->sm, buf, size, &log, err, n_err);
    LEAVE(c);
    return rc;
}

SM_EXPORT int smc_set_state(void *core, const void *buf, size_t size, char *err, size_t n_err)
{
    Core *c = core;
    SmLog log = log_of(c);
    ENTER(c);
    const int rc = sm_model_set_state(c->sm, buf, size, &log, err, n_err);
    LEAVE(c);
    return rc;
}

/* The SM_N_OUTPUTS outputs of the current state. */
SM_EXPORT void smc_outputs(void *core, double *out) { sm_model_outputs(((Core *)core)->sm, out); }

/* The output program on n pairs of sensor rows (nsd values each): sd[k], acc[k] ->
 * out[SM_N_OUTPUTS k ...] (the linear model's output Jacobians). */
SM_EXPORT void smc_outputs_of(void *core, long long n, long long nsd, const double *sd,
                              const double *acc, double *out)
{
    const SmModel *sm = ((Core *)core)->sm;
    for (long long k = 0; k < n; ++k)
        sm_model_outputs_of(sm, sd + nsd * k, acc + nsd * k, out + (long long)SM_N_OUTPUTS * k);
}

/* The input variable at position i of the input array. */
static const SmVariable *input_variable(int i)
{
    for (int vr = 0; vr < SM_N_VARIABLES; ++vr)
        if (SM_VARIABLES[vr].causality == SM_INPUT && SM_VARIABLES[vr].pos == i)
            return &SM_VARIABLES[vr];
    return NULL;
}

/* The first problem of an input record (n rows of SM_N_INPUTS) as the FMU words it:
 * SM_FAILED and "sample k: <problem>" in err, else SM_OK. */
SM_EXPORT int smc_check_inputs(long long n, const double *inputs, char *err, size_t n_err)
{
    char problem[256];
    for (long long k = 0; k < n; ++k)
        for (int i = 0; i < SM_N_INPUTS; ++i)
            if (sm_input_problem(input_variable(i), inputs[SM_N_INPUTS * k + i], problem,
                                 sizeof problem)) {
                snprintf(err, n_err, "sample %lld: %s", k, problem);
                return SM_FAILED;
            }
    return SM_OK;
}

/* The problem, as the FMU words it, of setting parameter `name` to x (Integer and
 * Enumeration parameters: an integer x): SM_FAILED and the problem in err (an unknown
 * name too), else SM_OK. */
SM_EXPORT int smc_check_parameter(const char *name, double x, char *err, size_t n_err)
{
    for (int vr = 0; vr < SM_N_VARIABLES; ++vr) {
        const SmVariable *v = &SM_VARIABLES[vr];
        if (v->causality != SM_PARAMETER || strcmp(v->name, name) != 0) continue;
        char text[48];
        if (v->kind == SM_REAL) snprintf(text, sizeof text, "%s", sm_py_repr(x).s);
        else snprintf(text, sizeof text, "%d", (int)x);
        return sm_parameter_problem(v, x, text, err, n_err) ? SM_FAILED : SM_OK;
    }
    snprintf(err, n_err, "unknown parameter '%s'", name);
    return SM_FAILED;
}

/* n communication steps of dt s: step k holds inputs[6 k .. 6 k + 5] (checked first, as
 * smc_check_inputs: a bad row is SM_FAILED before its step); after it, the outputs go to
 * outputs[SM_N_OUTPUTS k ...] (outputs may be NULL). *done: steps completed (a step
 * that returns SM_UNSTABLE counts: its state is advanced and its outputs written). Stops
 * at the first step that does not return SM_OK and returns its code. */
SM_EXPORT int smc_run(void *core, long long n, const double *inputs, double dt, double *outputs,
                      long long *done, char *err, size_t n_err)
{
    Core *c = core;
    SmLog log = log_of(c);
    int rc = SM_OK;
    long long k = 0;
    ENTER(c);
    while (k < n) {
        rc = smc_check_inputs(1, inputs + SM_N_INPUTS * k, err, n_err);
        if (rc != SM_OK) {
            char problem[SM_ERR_LEN];
            snprintf(problem, sizeof problem, "%s", err + strlen("sample 0: "));
            snprintf(err, n_err, "sample %lld: %s", k, problem);
            break;
        }
        rc = sm_model_step(c->sm, inputs + SM_N_INPUTS * k, dt, &log, err, n_err);
        if (rc != SM_OK && rc != SM_UNSTABLE) break;
        if (outputs) sm_model_outputs(c->sm, outputs + (size_t)SM_N_OUTPUTS * (size_t)k);
        ++k;
        if (rc != SM_OK) break;
    }
    LEAVE(c);
    *done = k;
    return rc;
}
