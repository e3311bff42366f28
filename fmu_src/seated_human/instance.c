/* The version-neutral core of the SeatedHuman FMU (instance.h): instances, modes, value
 * dispatch, range checks and their messages, logging, FMU states. The FMI 2.0 glue
 * (fmi2_glue.c) and the FMI 3.0 glue (fmi3_glue.c) are thin layers over it. Behaviour and
 * message texts are those of the former Python runtime (seatmodel/fmu/slave_base.py behind
 * fmu_src/native/fmu_bridge.c), including Python's float repr in messages (py_repr):
 *
 *   - every problem is logged at Error and the call returns Error; an input or parameter
 *     value that is rejected leaves the old value in place;
 *   - messages go to the host's logger (SmApi.emit: the FMI version's logger call),
 *     warnings and errors always, OK messages only with debug logging on (and the category,
 *     if the host gave a list); a call returns the worst status it logged;
 *   - the error state (unstable model, MuJoCo error, non-finite outputs) refuses the step
 *     until the FMU state is set or the instance reset; a reset restores every start value.
 *
 * Numbers are read and written with '.' whatever locale the host set (platform.h: each
 * call runs in the "C" locale of its thread on Linux; sm_fmt and sm_strtod).
 */
#define _GNU_SOURCE
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1 /* mingw's correctly rounded printf and strtod */
#endif
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checks.h"
#include "instance.h"
#include "model.h"
#include "platform.h"

#define INST_MAGIC 0x534d4649u  /* "SMFI" */
#define STATE_VERSION 1
#define MSG_LEN 4096

typedef enum { MODE_INSTANTIATED, MODE_INITIALIZATION, MODE_STEPPING, MODE_TERMINATED,
               MODE_ERROR, N_MODES } Mode;
static const char *const MODE_NAMES[N_MODES] = {"instantiated", "initialization", "stepping",
                                                "terminated", "error"};

typedef struct State State;

/* Room for the inputs: a C array cannot be empty (a model without inputs, SeatSignal). */
#define N_INPUTS_ALLOC (SM_N_INPUTS > 0 ? SM_N_INPUTS : 1)

typedef struct {
    unsigned magic;
    const SmApi *api; /* the FMI version's names and logger call */
    char *name;       /* instance name */
    char *resources;  /* resources directory (a path) */
    SmHost host;
    int logging_on;
    char **categories;
    size_t n_categories;
    int worst;        /* worst status logged during the current call */
    char *pending;    /* OK message of the instantiation, delivered once logging is on */
    SmCLocale c_locale;   /* the "C" locale of this instance's calls */
    SmLocaleScope scope;  /* what the current call saved (begin, end) */
    Mode mode;
    double start_time;                   /* s; FMU time = start_time + model time */
    double inputs[N_INPUTS_ALLOC];       /* the model's inputs (SM_N_INPUTS of them) */
    double params[SM_N_PARAMETERS];      /* current parameter values */
    double model_params[SM_N_PARAMETERS]; /* those of the model (leaving initialization) */
    int has_model;  /* the FMU has a model: from leaving initialization mode on */
    SmModel *model; /* the compiled model; kept over a reset, reused for equal parameters */
    double outputs[SM_N_OUTPUTS];
    int out_valid; /* outputs holds the outputs of the current state */
    SmLog log;     /* MuJoCo warnings of the model -> this instance's logger */
    State *states; /* the FMU states this instance made and has not freed (a list) */
} Inst;

/* An FMU state. A pointer the host passes is looked up in its instance's list before it is
 * read, so that a wrong pointer (e.g. the state where a pointer to it is expected) gets an
 * error, not a crash. */
struct State {
    size_t size;
    char *data;  /* the serialized state (see state layout below) */
    State *next; /* the instance's next live state */
};

/* ==================================================================== messages */
static int category_enabled(const Inst *w, const char *category)
{
    if (!w->logging_on) return 0;
    if (w->n_categories == 0) return 1;
    for (size_t i = 0; i < w->n_categories; ++i)
        if (strcmp(w->categories[i], "logAll") == 0 || strcmp(w->categories[i], category) == 0)
            return 1;
    return 0;
}

static const char *status_category(int s)
{
    switch (s) {
    case SM_STATUS_WARNING: return "logStatusWarning";
    case SM_STATUS_DISCARD: return "logStatusDiscard";
    case SM_STATUS_ERROR: return "logStatusError";
    default: return "logAll";
    }
}

/* One message to the host: warnings and worse always, OK ones with debug logging. */
static void deliver(Inst *w, int s, const char *text)
{
    if (s > SM_STATUS_ERROR) s = SM_STATUS_ERROR;
    if (s > w->worst) w->worst = s;
    const char *category = status_category(s);
    if (s >= SM_STATUS_WARNING || category_enabled(w, category))
        w->api->emit(&w->host, w->name, s, category, text);
}

static void logf_status(Inst *w, int s, const char *fmt, ...)
    __attribute__((format(gnu_printf, 3, 4)));
static void logf_status(Inst *w, int s, const char *fmt, ...)
{
    char buf[MSG_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    deliver(w, s, buf);
}

#define fail(w, ...) logf_status((w), SM_STATUS_ERROR, __VA_ARGS__)

/* The model's warnings (MuJoCo's) during a call of this instance. */
static void model_log(void *ctx, int status, const char *text)
{
    deliver((Inst *)ctx, status, text);
}

/* ==================================================================== calls */
static Inst *inst_of(void *c)
{
    Inst *w = (Inst *)c;
    return (w && w->magic == INST_MAGIC) ? w : NULL;
}

int sm_is_instance(void *c) { return inst_of(c) != NULL; }

/* Start a call on instance c: NULL if c is not an instance of this FMU. */
static Inst *begin(void *c)
{
    Inst *w = inst_of(c);
    if (!w) return NULL;
    w->worst = SM_STATUS_OK;
    sm_c_locale_enter(&w->c_locale, &w->scope);
    return w;
}

/* End the call: the worse of its own status and the worst it logged (Error at most). */
static int end(Inst *w, int s)
{
    sm_c_locale_leave(&w->c_locale, &w->scope);
    int logged = w->worst > SM_STATUS_ERROR ? SM_STATUS_ERROR : w->worst;
    return logged > s ? logged : s;
}

/* ==================================================================== set-up */
char *sm_dup_text(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

void sm_trim_path(char *path)
{
    size_t k = strlen(path);
#ifdef _WIN32
    while (k > 3 && (path[k - 1] == '/' || path[k - 1] == '\\')) path[--k] = 0;
#else
    while (k > 1 && path[k - 1] == '/') path[--k] = 0;
#endif
}

/* Start values of inputs and parameters (instantiation, reset). */
static void start_values(Inst *w)
{
    for (int vr = 0; vr < SM_N_VARIABLES; ++vr) {
        const SmVariable *v = &SM_VARIABLES[vr];
        const double x = v->has_start ? v->start : 0.0;
        if (v->causality == SM_INPUT) w->inputs[v->pos] = x;
        else if (v->causality == SM_PARAMETER) w->params[v->pos] = x;
    }
    memcpy(w->model_params, w->params, sizeof w->params); /* no model yet */
    w->mode = MODE_INSTANTIATED;
    w->start_time = 0.0;
    w->has_model = 0;
    w->out_valid = 0;
}

static void inst_free(Inst *w)
{
    while (w->states) { /* states the host did not free go with their instance */
        State *next = w->states->next;
        free(w->states->data);
        free(w->states);
        w->states = next;
    }
    sm_model_free(w->model);
    for (size_t i = 0; i < w->n_categories; ++i) free(w->categories[i]);
    free(w->categories);
    free(w->pending);
    free(w->resources);
    free(w->name);
    sm_c_locale_free(&w->c_locale);
    w->magic = 0;
    free(w);
}

void *sm_instantiate(const SmApi *api, const char *name, char *resources,
                     const char *location, int logging_on, SmHost host, char *msg,
                     size_t n_msg)
{
    Inst *w = calloc(1, sizeof *w);
    if (w) {
        w->name = sm_dup_text(name ? name : "");
        w->resources = resources;
    }
    if (!w || !w->name || !w->resources) {
        snprintf(msg, n_msg, "%s: out of memory", api->instantiate);
        if (w) inst_free(w);
        else free(resources);
        return NULL;
    }
    char path[MSG_LEN];
#if SM_USES_MUJOCO
    snprintf(path, sizeof path, "%s/models/index.txt", w->resources);
    FILE *fp = sm_fopen(path, "r");
    if (!fp) {
        snprintf(msg, n_msg, "%s: no model index %s (resources from %s %s)", api->instantiate,
                 path, api->resource_arg, location);
        inst_free(w);
        return NULL;
    }
    fclose(fp);
    if (!sm_mujoco_load(path, sizeof path)) { /* before any MuJoCo call (platform.h) */
        snprintf(msg, n_msg, "%s: cannot use MuJoCo: %s", api->instantiate, path);
        inst_free(w);
        return NULL;
    }
#else
    (void)location; /* a plain C model reads no resources */
#endif
    w->magic = INST_MAGIC;
    w->api = api;
    w->host = host;
    w->logging_on = logging_on ? 1 : 0;
    sm_c_locale_new(&w->c_locale);
    w->log = (SmLog){model_log, w};
    start_values(w);
#if SM_USES_MUJOCO
    snprintf(path, sizeof path, "%s: native FMU (C over MuJoCo %s, no Python); resources %s",
             SM_MODEL_IDENTIFIER, sm_mujoco_version(), w->resources);
#else
    snprintf(path, sizeof path, "%s: native FMU (plain C, no Python); resources %s",
             SM_MODEL_IDENTIFIER, w->resources);
#endif
    if (w->logging_on) deliver(w, SM_STATUS_OK, path);
    else w->pending = sm_dup_text(path); /* for a host that enables logging right after */
    return w;
}

void sm_free_instance(void *c)
{
    Inst *w = inst_of(c);
    if (w) inst_free(w);
}

int sm_set_debug_logging(void *c, int logging_on, size_t n_categories,
                         const char *const categories[])
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    for (size_t i = 0; i < w->n_categories; ++i) free(w->categories[i]);
    free(w->categories);
    w->categories = NULL;
    w->n_categories = 0;
    w->logging_on = logging_on ? 1 : 0;
    if (n_categories > 0 && categories) {
        w->categories = calloc(n_categories, sizeof(char *));
        if (!w->categories) return end(w, SM_STATUS_ERROR);
        for (size_t i = 0; i < n_categories; ++i) {
            w->categories[i] = sm_dup_text(categories[i] ? categories[i] : "");
            if (!w->categories[i]) return end(w, SM_STATUS_ERROR);
            w->n_categories = i + 1;
        }
    }
    if (w->logging_on && w->pending) {
        deliver(w, SM_STATUS_OK, w->pending);
        free(w->pending);
        w->pending = NULL;
    }
    return end(w, SM_STATUS_OK);
}

/* ==================================================================== life cycle */
int sm_setup_experiment(void *c, double start_time)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    if (!isfinite(start_time))
        fail(w, "%s: non-finite start time %s", w->api->start_time_fn, sm_py_repr(start_time).s);
    else
        w->start_time = start_time;
    return end(w, SM_STATUS_OK);
}

int sm_enter_initialization(void *c, const double *start_time)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    if (w->mode != MODE_INSTANTIATED) {
        fail(w, "%s called in mode '%s'", w->api->enter_init, MODE_NAMES[w->mode]);
    } else if (start_time && !isfinite(*start_time)) {
        fail(w, "%s: non-finite start time %s", w->api->start_time_fn, sm_py_repr(*start_time).s);
    } else {
        if (start_time) w->start_time = *start_time;
        w->mode = MODE_INITIALIZATION;
    }
    return end(w, SM_STATUS_OK);
}

static int params_equal(const double *a, const double *b)
{
    return memcmp(a, b, sizeof(double) * SM_N_PARAMETERS) == 0; /* bitwise: same MJCF text */
}

/* The model for w->params at t = 0: the kept one reset if compiled for the same
 * parameters (same numbers as a new one), else a new one. 0 with err on failure. */
static int make_model(Inst *w, char *err, size_t n_err)
{
    if (w->model && params_equal(sm_model_params(w->model), w->params) &&
        sm_model_reset(w->model, &w->log, err, n_err) == SM_OK) {
        logf_status(w, SM_STATUS_OK, "%s: model reused (%s)", w->name,
                    sm_model_origin(w->model));
        return 1;
    }
    sm_model_free(w->model);
    int code;
    w->model = sm_model_new(w->resources, w->params, &w->log, err, n_err, &code);
    if (w->model)
        logf_status(w, SM_STATUS_OK, "%s: model compiled (%s)", w->name,
                    sm_model_origin(w->model));
    return w->model != NULL;
}

int sm_exit_initialization(void *c)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    char err[SM_ERR_LEN];
    if (w->mode != MODE_INITIALIZATION) {
        fail(w, "%s called in mode '%s' (call %s first)", w->api->exit_init,
             MODE_NAMES[w->mode], w->api->enter_init);
    } else if (!make_model(w, err, sizeof err)) {
        fail(w, "cannot create the model from the parameters: %s", err);
        w->has_model = 0;
        w->mode = MODE_ERROR;
    } else {
        memcpy(w->model_params, w->params, sizeof w->params);
        w->has_model = 1;
        w->out_valid = 0;
        w->mode = MODE_STEPPING;
    }
    return end(w, SM_STATUS_OK);
}

int sm_terminate(void *c)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    w->mode = MODE_TERMINATED;
    return end(w, SM_STATUS_OK);
}

int sm_reset(void *c)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    start_values(w); /* the compiled model stays for reuse with equal parameters */
    return end(w, SM_STATUS_OK);
}

double sm_fmu_time(void *c)
{
    Inst *w = inst_of(c);
    if (!w) return NAN;
    return w->has_model ? w->start_time + sm_model_time(w->model) : w->start_time;
}

/* math.isclose(a, b, rel_tol, abs_tol) */
static int is_close(double a, double b, double rel_tol, double abs_tol)
{
    if (a == b) return 1;
    if (isinf(a) || isinf(b)) return 0;
    const double diff = fabs(b - a);
    return diff <= fabs(rel_tol * b) || diff <= fabs(rel_tol * a) || diff <= abs_tol;
}

static void step_failed(Inst *w, int rc, double t, double h, const char *err)
{
    const char *what = rc == SM_UNSTABLE ? "failed: SimulationError: "
                       : rc == SM_MUJOCO_ERROR ? "failed: " : "rejected: ";
    fail(w, "%s(t=%s s, h=%s s) %s%s", w->api->do_step, sm_py_repr(t).s, sm_py_repr(h).s, what, err);
    w->mode = MODE_ERROR;
}

int sm_do_step(void *c, double t, double h)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    const SmApi *api = w->api;
    if (w->mode == MODE_ERROR) {
        fail(w, "%s refused: the instance is in the error state after an earlier failure "
             "(use %s or %s)", api->do_step, api->set_state, api->reset);
        return end(w, SM_STATUS_OK);
    }
    if (w->mode != MODE_STEPPING || !w->has_model) {
        fail(w, "%s called in mode '%s': call %s and %s first", api->do_step,
             MODE_NAMES[w->mode], api->enter_init, api->exit_init);
        return end(w, SM_STATUS_OK);
    }
    if (!(isfinite(h) && h > 0.0)) {
        fail(w, "%s: communication step size must be finite and > 0, got %s s", api->do_step,
             sm_py_repr(h).s);
        return end(w, SM_STATUS_OK);
    }
    const double expected = w->start_time + sm_model_time(w->model);
    if (!is_close(t, expected, SM_TIME_RTOL, SM_TIME_ATOL)) {
        fail(w, "%s: currentCommunicationPoint %s s does not match the FMU time %s s",
             api->do_step, sm_py_repr(t).s, sm_py_repr(expected).s);
        return end(w, SM_STATUS_OK);
    }
    for (int i = 0; i < SM_N_INPUTS; ++i) {
        if (!isfinite(w->inputs[i])) {
            fail(w, "%s: non-finite inputs", api->do_step);
            return end(w, SM_STATUS_OK);
        }
    }
    char err[SM_ERR_LEN];
    w->out_valid = 0;
    int rc = sm_model_step(w->model, w->inputs, h, &w->log, err, sizeof err);
    if (rc != SM_OK) step_failed(w, rc, t, h, err);
    return end(w, SM_STATUS_OK);
}

/* ==================================================================== values */
/* Start of the value functions: nothing to do for nvr = 0, NULL arrays are an error;
 * declares w, the instance. */
#define BEGIN_VALUES(fn, ptr)                                                              \
    if (nvr == 0) return inst_of(c) ? SM_STATUS_OK : SM_STATUS_ERROR;                      \
    Inst *w = begin(c);                                                                    \
    if (!w) return SM_STATUS_ERROR;                                                        \
    if (!vr || !(ptr)) {                                                                   \
        fail(w, "%s: NULL value reference or value array", fn);                            \
        return end(w, SM_STATUS_ERROR);                                                    \
    }

/* Is vr a variable served by the get/set functions of `type`? Logs if not. */
static const SmVariable *typed_var(Inst *w, unsigned vr, const char *type)
{
    if (vr >= SM_N_VARIABLES) {
        fail(w, "unknown value reference %u", vr);
        return NULL;
    }
    const SmVariable *v = &SM_VARIABLES[vr];
    if (strcmp(w->api->type_names[v->kind], type) != 0) {
        fail(w, "variable '%s' (value reference %u) is of type %s, not %s", v->name, vr,
             w->api->kind_names[v->kind], type);
        return NULL;
    }
    return v;
}

/* Is vr the independent variable (time)? Then logs unless it may be read as `type`. */
static int is_time(Inst *w, unsigned vr, const char *type, int set)
{
    if (w->api->time_vr < 0 || vr != (unsigned)w->api->time_vr) return 0;
    if (set)
        fail(w, "cannot set the independent variable 'time' (value reference %u)", vr);
    else if (strcmp(w->api->type_names[SM_REAL], type) != 0)
        fail(w, "variable 'time' (value reference %u) is of type %s, not %s", vr,
             w->api->kind_names[SM_REAL], type);
    return 1;
}

/* Outputs of the current state (computed once per state); NULL (logged) without model.
 * Non-finite outputs are returned, logged at Error, and put the instance in error. */
static const double *current_outputs(Inst *w)
{
    if (!w->has_model) {
        fail(w, "%s: outputs are computed when the FMU leaves initialization mode (call "
             "%s first)", w->name, w->api->exit_init);
        return NULL;
    }
    if (w->out_valid) return w->outputs;
    sm_model_outputs(w->model, w->outputs);
    char bad[1024] = "";
    int n_bad = 0;
    for (int vr = 0; vr < SM_N_VARIABLES && n_bad < 5; ++vr) {
        const SmVariable *v = &SM_VARIABLES[vr];
        if (v->causality != SM_OUTPUT || isfinite(w->outputs[v->pos])) continue;
        size_t k = strlen(bad);
        snprintf(bad + k, sizeof bad - k, "%s%s", n_bad++ ? ", " : "", v->name);
    }
    if (n_bad) {
        fail(w, "non-finite model outputs at t = %s s: %s; the model went unstable",
             sm_py_repr(sm_model_time(w->model)).s, bad);
        w->mode = MODE_ERROR;
    }
    w->out_valid = 1;
    return w->outputs;
}

static void store(void *values, size_t i, SmStore st, double x)
{
    switch (st) {
    case SM_F64: ((double *)values)[i] = x; break;
    case SM_I32: ((int32_t *)values)[i] = (int32_t)x; break;
    case SM_I64: ((int64_t *)values)[i] = (int64_t)x; break;
    }
}

/* Value i of the host's array as a double, and as the host gave it (for messages). */
static double load(const void *values, size_t i, SmStore st, char *text, size_t n)
{
    double x;
    switch (st) {
    case SM_F64:
        x = ((const double *)values)[i];
        snprintf(text, n, "%s", sm_py_repr(x).s);
        return x;
    case SM_I32:
        snprintf(text, n, "%" PRId32, ((const int32_t *)values)[i]);
        return (double)((const int32_t *)values)[i];
    default:
        x = (double)((const int64_t *)values)[i];
        snprintf(text, n, "%" PRId64, ((const int64_t *)values)[i]);
        return x;
    }
}

/* The host's nValues must be nvr: every variable of this FMU is a scalar. */
static int counts_match(Inst *w, const char *fn, size_t nvr, size_t n_values)
{
    if (n_values == nvr) return 1;
    fail(w, "%s: %zu values for %zu value references (the variables of this FMU are "
         "scalars)", fn, n_values, nvr);
    return 0;
}

int sm_get(void *c, const char *fn, const char *type, const unsigned vr[], size_t nvr,
           void *values, size_t n_values, SmStore st)
{
    BEGIN_VALUES(fn, values)
    if (!counts_match(w, fn, nvr, n_values)) return end(w, SM_STATUS_ERROR);
    const double *outs = NULL;
    int outs_tried = 0; /* "no outputs yet" is logged once per call */
    for (size_t i = 0; i < nvr; ++i) {
        store(values, i, st, st == SM_F64 ? NAN : 0.0);
        if (is_time(w, vr[i], type, 0)) {
            if (st == SM_F64) store(values, i, st, sm_fmu_time(w));
            continue;
        }
        const SmVariable *v = typed_var(w, vr[i], type);
        if (!v) continue;
        if (v->causality == SM_INPUT) {
            store(values, i, st, w->inputs[v->pos]);
        } else if (v->causality == SM_PARAMETER) {
            store(values, i, st, w->params[v->pos]);
        } else {
            if (!outs_tried) outs = current_outputs(w);
            outs_tried = 1;
            if (outs) store(values, i, st, outs[v->pos]);
        }
    }
    return end(w, SM_STATUS_OK);
}
/* "[1, 2, 3]": the value references as Python printed the list. */
static void vr_list(const unsigned vr[], size_t nvr, char *buf, size_t n)
{
    size_t k = (size_t)snprintf(buf, n, "[");
    for (size_t i = 0; i < nvr && k < n; ++i)
        k += (size_t)snprintf(buf + k, n - k, "%s%u", i ? ", " : "", vr[i]);
    if (k < n) snprintf(buf + k, n - k, "]");
}

/* An input: finite and within [min, max], else rejected (the old value stays). */
static void set_input(Inst *w, const SmVariable *v, double x)
{
    char problem[256];
    if (sm_input_problem(v, x, problem, sizeof problem))
        fail(w, "%s; value rejected", problem);
    else
        w->inputs[v->pos] = x;
}

/* A parameter value x (Integer kinds: already an integer). `text` is the value as the
 * host gave it, for the "fixed" message. */
static void set_param(Inst *w, const SmVariable *v, double x, const char *text)
{
    if (w->mode != MODE_INSTANTIATED && w->mode != MODE_INITIALIZATION &&
        v->variability == SM_FIXED) {
        fail(w, "parameter '%s' (variability fixed) can only be set before "
             "%s; value %s rejected", v->name, w->api->exit_init, text);
        return;
    }
    char problem[768];
    if (sm_parameter_problem(v, x, text, problem, sizeof problem))
        fail(w, "%s; rejected", problem);
    else
        w->params[v->pos] = x;
}

/* ==================================================================== FMU state */
/* Serialized state (native doubles and int64, little-endian on linux64):
 *   char[8] "SMFMUST1"
 *   int64   total size in bytes
 *   int64   layout version (1)
 *   int64   mode, has_model
 *   int64   SM_N_INPUTS, SM_N_PARAMETERS, SM_N_OUTPUTS   (must match the instance)
 *   double  start_time
 *   double  inputs[SM_N_INPUTS]
 *   double  params[SM_N_PARAMETERS]        current values
 *   double  model_params[SM_N_PARAMETERS]  those the model was compiled for
 *   int64   model state size (0 without model)
 *   char    model state[]                  see sm_model_state_size (seated_human.c) */
enum { H_SIZE, H_VERSION, H_MODE, H_HAS_MODEL, H_NIN, H_NPAR, H_NOUT, N_HEAD };
#define HEAD_BYTES (8 + N_HEAD * sizeof(int64_t))
#define BOOK_BYTES (sizeof(double) * (1 + SM_N_INPUTS + 2 * SM_N_PARAMETERS))
#define MODEL_OFFSET (HEAD_BYTES + BOOK_BYTES + sizeof(int64_t))

/* The live state of w at address s; NULL if s is none (s is not read). */
static State *state_of(const Inst *w, const void *s)
{
    for (State *p = w->states; p; p = p->next)
        if ((const void *)p == s) return p;
    return NULL;
}

/* A new live state of w holding data (size bytes, taken over); NULL when out of memory. */
static State *new_state(Inst *w, char *data, size_t size)
{
    State *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    *p = (State){size, data, w->states};
    w->states = p;
    return p;
}

/* The serialized state of w in a new buffer; NULL (logged) on failure. */
static char *serialize(Inst *w, size_t *size)
{
    char err[SM_ERR_LEN];
    const size_t nm = w->has_model ? sm_model_state_size(w->model) : 0;
    const size_t n = MODEL_OFFSET + nm;
    char *buf = calloc(1, n);
    if (!buf) {
        fail(w, "%s: out of memory", w->api->get_state);
        return NULL;
    }
    int64_t head[N_HEAD] = {(int64_t)n, STATE_VERSION, w->mode, w->has_model, SM_N_INPUTS,
                            SM_N_PARAMETERS, SM_N_OUTPUTS};
    memcpy(buf, SM_STATE_MAGIC, 8);
    memcpy(buf + 8, head, sizeof head);
    char *p = buf + HEAD_BYTES;
    memcpy(p, &w->start_time, sizeof(double));
    memcpy(p += sizeof(double), w->inputs, sizeof(double) * SM_N_INPUTS);
    memcpy(p += sizeof(double) * SM_N_INPUTS, w->params, sizeof w->params);
    memcpy(p += sizeof w->params, w->model_params, sizeof w->model_params);
    const int64_t nm64 = (int64_t)nm;
    memcpy(p += sizeof w->model_params, &nm64, sizeof nm64);
    if (nm && sm_model_get_state(w->model, buf + MODEL_OFFSET, nm, &w->log, err,
                                 sizeof err) != SM_OK) {
        fail(w, "%s failed: %s", w->api->get_state, err);
        free(buf);
        return NULL;
    }
    *size = n;
    return buf;
}

/* Does `data` have the layout of a state of this FMU? (The model part is checked when it
 * is restored.) */
static int well_formed(const char *data, size_t size)
{
    int64_t head[N_HEAD], nm;
    if (size < MODEL_OFFSET || memcmp(data, SM_STATE_MAGIC, 8) != 0) return 0;
    memcpy(head, data + 8, sizeof head);
    memcpy(&nm, data + MODEL_OFFSET - sizeof nm, sizeof nm);
    return head[H_SIZE] == (int64_t)size && head[H_VERSION] == STATE_VERSION &&
           head[H_MODE] >= 0 && head[H_MODE] < N_MODES && (head[H_HAS_MODEL] & ~1) == 0 &&
           head[H_NIN] == SM_N_INPUTS && head[H_NPAR] == SM_N_PARAMETERS &&
           head[H_NOUT] == SM_N_OUTPUTS && nm >= 0 && (size_t)nm == size - MODEL_OFFSET &&
           (nm > 0) == (head[H_HAS_MODEL] == 1);
}

/* Restore the model part: the kept model if compiled for the state's parameters, else one
 * compiled for them with the state's settled block (no settling). */
static int restore_model(Inst *w, const double *model_params, const char *ms, size_t nm,
                         char *err, size_t n_err)
{
    if (!w->model || !params_equal(sm_model_params(w->model), model_params)) {
        int code;
        SmModel *fresh = sm_model_from_state(w->resources, model_params, ms, nm, &w->log, err,
                                             n_err, &code);
        if (!fresh) return 0;
        sm_model_free(w->model);
        w->model = fresh;
    }
    return sm_model_set_state(w->model, ms, nm, &w->log, err, n_err) == SM_OK;
}

static void restore(Inst *w, const char *data, size_t size)
{
    char err[SM_ERR_LEN];
    int64_t head[N_HEAD];
    double book[1 + SM_N_INPUTS + 2 * SM_N_PARAMETERS];
    memcpy(head, data + 8, sizeof head);
    memcpy(book, data + HEAD_BYTES, sizeof book);
    const double *params = book + 1 + SM_N_INPUTS, *model_params = params + SM_N_PARAMETERS;
    if (head[H_HAS_MODEL] &&
        !restore_model(w, model_params, data + MODEL_OFFSET, size - MODEL_OFFSET, err,
                       sizeof err)) {
        fail(w, "%s failed: %s", w->api->set_state, err);
        return;
    }
    w->has_model = (int)head[H_HAS_MODEL];
    w->start_time = book[0];
    memcpy(w->inputs, book + 1, sizeof(double) * SM_N_INPUTS);
    memcpy(w->params, params, sizeof w->params);
    memcpy(w->model_params, model_params, sizeof w->model_params);
    w->mode = (Mode)head[H_MODE];
    w->out_valid = 0;
}

int sm_set(void *c, const char *fn, const char *type, const unsigned vr[], size_t nvr,
           const void *values, size_t n_values, SmStore st)
{
    BEGIN_VALUES(fn, values)
    if (!counts_match(w, fn, nvr, n_values)) return end(w, SM_STATUS_ERROR);
    for (size_t i = 0; i < nvr; ++i) {
        if (is_time(w, vr[i], type, 1)) continue;
        const SmVariable *v = typed_var(w, vr[i], type);
        if (!v) continue;
        char text[48];
        const double x = load(values, i, st, text, sizeof text);
        if (v->causality == SM_OUTPUT) fail(w, "cannot set output '%s'", v->name);
        else if (v->causality == SM_INPUT) set_input(w, v, x);
        else set_param(w, v, x, text);
    }
    return end(w, SM_STATUS_OK);
}

int sm_no_variables(void *c, const char *fn, const char *type, const unsigned vr[],
                    size_t nvr, const void *values)
{
    BEGIN_VALUES(fn, values)
    char list[1024];
    vr_list(vr, nvr, list, sizeof list);
    fail(w, "this FMU has no %s variables (vr %s)", type, list);
    return end(w, SM_STATUS_OK);
}

int sm_get_state(void *c, void **FMUstate)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    const SmApi *api = w->api;
    if (!FMUstate) {
        fail(w, "%s: NULL state pointer", api->get_state);
        return end(w, SM_STATUS_ERROR);
    }
    if (state_of(w, FMUstate)) {
        fail(w, "%s: got a state where a pointer to a state variable is expected",
             api->get_state);
        return end(w, SM_STATUS_ERROR);
    }
    State *p = *FMUstate ? state_of(w, *FMUstate) : NULL; /* non-NULL: updated in place */
    if (*FMUstate && !p) {
        fail(w, "%s: *%s is neither NULL nor a state of this FMU", api->get_state,
             api->state_arg);
        return end(w, SM_STATUS_ERROR);
    }
    size_t size;
    char *data = serialize(w, &size);
    if (!data) return end(w, SM_STATUS_ERROR);
    if (p) {
        free(p->data);
        p->data = data;
        p->size = size;
    } else if (!(p = new_state(w, data, size))) {
        free(data);
        fail(w, "%s: out of memory", api->get_state);
        return end(w, SM_STATUS_ERROR);
    }
    *FMUstate = p;
    return end(w, SM_STATUS_OK);
}

int sm_set_state(void *c, void *FMUstate)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    State *p = state_of(w, FMUstate);
    if (!p || !well_formed(p->data, p->size))
        fail(w, "%s: not a state of this FMU (bad header)", w->api->set_state);
    else
        restore(w, p->data, p->size);
    return end(w, SM_STATUS_OK);
}

int sm_free_state(void *c, void **FMUstate)
{
    Inst *w = inst_of(c);
    if (w && state_of(w, FMUstate)) { /* checked before *FMUstate is read */
        w = begin(c);
        fail(w, "%s: got the state itself where a pointer to it is expected (pass &state); "
             "nothing freed", w->api->free_state);
        return end(w, SM_STATUS_ERROR);
    }
    if (!FMUstate || !*FMUstate) return w ? SM_STATUS_OK : SM_STATUS_ERROR;
    w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    State **link = &w->states;
    while (*link && *link != *FMUstate) link = &(*link)->next;
    if (!*link) {
        fail(w, "%s: not a state of this FMU instance", w->api->free_state);
    } else {
        State *p = *link;
        *link = p->next;
        free(p->data);
        free(p);
        *FMUstate = NULL;
    }
    return end(w, SM_STATUS_OK);
}

int sm_state_size(void *c, void *FMUstate, size_t *size)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    State *p = state_of(w, FMUstate);
    if (!p || !size)
        fail(w, "%s: not a state of this FMU or NULL size", w->api->state_size);
    else
        *size = p->size;
    return end(w, SM_STATUS_OK);
}

int sm_serialize_state(void *c, void *FMUstate, unsigned char *buf, size_t size)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    State *p = state_of(w, FMUstate);
    if (!p || !buf)
        fail(w, "%s: not a state of this FMU or NULL buffer", w->api->serialize);
    else if (p->size > size)
        fail(w, "%s: buffer of %zu bytes, the state needs %zu", w->api->serialize, size,
             p->size);
    else
        memcpy(buf, p->data, p->size);
    return end(w, SM_STATUS_OK);
}

int sm_deserialize_state(void *c, const unsigned char *buf, size_t size, void **FMUstate)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    const char *fn = w->api->deserialize;
    State *p = NULL;
    if (!FMUstate || !buf) {
        fail(w, "%s: NULL argument", fn);
    } else if (!well_formed((const char *)buf, size)) {
        fail(w, "%s: not a state of this FMU (bad header or size)", fn);
    } else {
        char *data = malloc(size);
        if (data) memcpy(data, buf, size);
        if (!data || !(p = new_state(w, data, size))) {
            free(data);
            fail(w, "%s: out of memory", fn);
        } else {
            *FMUstate = p;
        }
    }
    return end(w, SM_STATUS_OK);
}

/* ==================================================================== not supported */
int sm_refuse(void *c, int s, const char *what)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    logf_status(w, s, "%s is not supported by this FMU", what);
    return end(w, s);
}

/* ==================================================================== test exports */
#if SM_USES_MUJOCO
/* The MJCF text the instance's model was compiled from; NULL before leaving
 * initialization mode (valid until the model changes). */
SM_EXPORT const char *seatmodel_model_xml(void *c)
{
    Inst *w = inst_of(c);
    return (w && w->has_model) ? sm_model_xml(w->model) : NULL;
}

/* mj_saveModel of the compiled model to `path`; 0 on success. */
SM_EXPORT int seatmodel_save_model(void *c, const char *path)
{
    Inst *w = begin(c);
    if (!w) return -1;
    char err[SM_ERR_LEN];
    int rc = -1;
    if (!w->has_model || !path) {
        fail(w, "seatmodel_save_model: no model yet (call %s) or NULL path", w->api->exit_init);
    } else if (sm_model_save(w->model, path, &w->log, err, sizeof err) != SM_OK) {
        fail(w, "seatmodel_save_model(%s) failed: %s", path, err);
        w->mode = MODE_ERROR;
    } else {
        rc = 0;
    }
    end(w, SM_STATUS_OK);
    return rc;
}

/* Test hook: a MuJoCo error (mju_error) inside the guarded section. The process survives;
 * the call returns Error with MuJoCo's message and the instance is in the error state. */
SM_EXPORT int seatmodel_provoke_mujoco_error(void *c)
{
    Inst *w = begin(c);
    if (!w) return SM_STATUS_ERROR;
    char err[SM_ERR_LEN];
    if (sm_provoke_mujoco_error(&w->log, err, sizeof err) != SM_OK) {
        fail(w, "seatmodel_provoke_mujoco_error: %s", err);
        w->mode = MODE_ERROR;
    }
    return end(w, SM_STATUS_OK);
}
#endif /* SM_USES_MUJOCO */

#if !SM_USES_MUJOCO
/* A plain C model's state is sm_plain_state_doubles() doubles (model.h): the size check,
 * the finite check and the restore by a new build are the same for every plain model. */
size_t sm_model_state_size(const SmModel *sm)
{
    (void)sm;
    return sizeof(double) * sm_plain_state_doubles();
}

/* Whether ``size`` bytes hold a plain model's state of n doubles; if not, ``err`` says how
 * many bytes ``what`` should have. */
static int plain_state_fits(size_t size, size_t n, const char *what, char *err, size_t n_err)
{
    if (n <= SM_PLAIN_STATE_MAX && size == sizeof(double) * n) return 1;
    snprintf(err, n_err, "%s of %zu bytes, expected %zu", what, size, sizeof(double) * n);
    return 0;
}

int sm_model_get_state(SmModel *sm, void *buf, size_t size, const SmLog *log, char *err,
                       size_t n_err)
{
    (void)log;
    const size_t n = sm_plain_state_doubles();
    double v[SM_PLAIN_STATE_MAX];
    if (!plain_state_fits(size, n, "state buffer", err, n_err)) return SM_FAILED;
    sm_plain_pack(sm, v);
    memcpy(buf, v, sizeof(double) * n);
    return SM_OK;
}

int sm_model_set_state(SmModel *sm, const void *buf, size_t size, const SmLog *log, char *err,
                       size_t n_err)
{
    (void)log;
    const size_t n = sm_plain_state_doubles();
    double v[SM_PLAIN_STATE_MAX];
    if (!plain_state_fits(size, n, "state", err, n_err)) return SM_FAILED;
    memcpy(v, buf, sizeof(double) * n);
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(v[i])) {
            snprintf(err, n_err, "state value %zu is not finite", i);
            return SM_FAILED;
        }
    sm_plain_unpack(sm, v);
    return SM_OK;
}

/* A plain C model (no settled block to carry over) restores from a state by being built
 * anew for its parameters and given the state. */
SmModel *sm_model_from_state(const char *resources, const double *params, const void *state,
                             size_t size, const SmLog *log, char *err, size_t n_err, int *code)
{
    SmModel *sm = sm_model_new(resources, params, log, err, n_err, code);
    if (sm && sm_model_set_state(sm, state, size, log, err, n_err) != SM_OK) {
        *code = SM_FAILED;
        sm_model_free(sm);
        return NULL;
    }
    return sm;
}
#endif
