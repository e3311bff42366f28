/* seatmodel FMU loader: lets native (non-Python) FMI 2.0 hosts run a pythonfmu FMU.
 *
 * Installed as binaries/linux64/<id>.so; pythonfmu's own library sits next to it as
 * binaries/linux64/<id>_pythonfmu.so. pythonfmu's library leaves every Python symbol
 * unresolved and does not link libpython, so a host that has no Python in its process
 * cannot load it. This loader:
 *
 *   1. on the first fmi2Instantiate, if no Python interpreter runs in the process
 *      (Py_IsInitialized via dlsym(RTLD_DEFAULT)), finds the interpreter to use:
 *        - the environment variable SEATMODEL_FMU_PYTHON (path of a python executable), or
 *        - the first non-comment line of <resources>/python_interpreter.txt (written at
 *          build time: the build interpreter),
 *      asks it (subprocess "python -I -c ...") for its version and shared libpython,
 *      loads that libpython with RTLD_GLOBAL and starts it with the program name set to
 *      the interpreter path (so a venv's pyvenv.cfg and site-packages are used), without
 *      installing signal handlers, in UTF-8 mode, ignoring PYTHON* environment variables,
 *      and releases the GIL;
 *   2. dlopens <id>_pythonfmu.so and forwards every fmi2* call to it;
 *   3. gives pythonfmu its own logger callback, with pythonfmu's debug logging always on:
 *      messages of status fmi2Warning and worse always reach the host's logger, fmi2OK
 *      messages only when the host enabled debug logging (categories honoured). A call
 *      during which the slave logged an fmi2Error message returns fmi2Error (pythonfmu
 *      itself can only return fmi2OK, fmi2Discard or fmi2Fatal);
 *   4. registers, after loading pythonfmu, an exit handler that calls pythonfmu's
 *      finalizePythonInterpreter(): pythonfmu 0.7.0 destroys its static interpreter
 *      handle and then assigns to it again from its library destructor at process exit,
 *      corrupting the heap ("free(): corrupted unsorted chunks", exit code 134); releasing
 *      the handle first makes both later steps no-ops.
 *
 * Inside a Python host (fmpy) step 1 is skipped: pythonfmu uses the running interpreter.
 * Compiled at FMU build time by seatmodel.fmu.builder against the build interpreter's
 * Python.h (only for the PyConfig types: no Python symbol is linked).
 */
#define _GNU_SOURCE
#include <Python.h>

#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi2_abi.h"

#define EXPORT __attribute__((visibility("default")))
#define ENV_PYTHON "SEATMODEL_FMU_PYTHON"
#define INTERPRETER_FILE "python_interpreter.txt"

/* ------------------------------------------------------------------ inner library */
typedef struct {
    void *handle;
    fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    void (*FreeInstance)(fmi2Component);
    fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                                  fmi2Real);
    fmi2Status (*EnterInitializationMode)(fmi2Component);
    fmi2Status (*ExitInitializationMode)(fmi2Component);
    fmi2Status (*Terminate)(fmi2Component);
    fmi2Status (*Reset)(fmi2Component);
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
    fmi2Status (*GetBoolean)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Boolean[]);
    fmi2Status (*GetString)(fmi2Component, const fmi2ValueReference[], size_t, fmi2String[]);
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference[], size_t,
                             const fmi2Integer[]);
    fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference[], size_t,
                             const fmi2Boolean[]);
    fmi2Status (*SetString)(fmi2Component, const fmi2ValueReference[], size_t,
                            const fmi2String[]);
    fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
    fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
    fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
    fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);
    fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*GetRealStatus)(fmi2Component, const fmi2StatusKind, fmi2Real *);
    void (*finalizePythonInterpreter)(void);
} Inner;

static Inner g_inner;
static int g_ready = 0;         /* inner library loaded and Python available */
static int g_python_started = 0; /* Python runs in this process (ours or the host's) */
static pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;

/* ------------------------------------------------------------------ one instance */
typedef struct {
    fmi2Component inner;
    fmi2MutableCallbackFunctions cb; /* handed to pythonfmu, must outlive the instance */
    fmi2CallbackLogger host_logger;
    fmi2ComponentEnvironment host_env;
    int debug;
    char **categories;
    size_t n_categories;
    fmi2Status worst; /* worst status logged during the current call */
    int dead;         /* pythonfmu returned fmi2Fatal: its Python objects are freed */
    char name[256];
} Inst;

static int category_enabled(const Inst *w, fmi2String category)
{
    if (!w->debug) return 0;
    if (w->n_categories == 0) return 1;
    for (size_t i = 0; i < w->n_categories; ++i) {
        if (category && strcmp(category, w->categories[i]) == 0) return 1;
        if (strcmp(w->categories[i], "logAll") == 0) return 1;
    }
    return 0;
}

/* The logger's message is a printf format: pass text as a format with '%' doubled, so
   hosts that format it and hosts that print it verbatim both show the text. */
static void escape_percent(const char *msg, char *out, size_t n)
{
    size_t k = 0;
    for (const char *p = msg ? msg : ""; *p && k + 2 < n; ++p) {
        if (*p == '%') out[k++] = '%';
        out[k++] = *p;
    }
    out[k] = 0;
}

/* Logger given to pythonfmu: it passes the message as the format string, no arguments. */
static void wrap_logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    Inst *w = (Inst *)env;
    if (!w) return;
    if (status != fmi2Pending && status > w->worst) w->worst = status;
    if (status >= fmi2Warning || category_enabled(w, category)) {
        const char *cat = category ? category : "logAll";
        char buf[8192];
        escape_percent(message, buf, sizeof buf);
        w->host_logger(w->host_env, instance ? instance : w->name, status, cat, buf);
    }
}

static void own_log(const fmi2CallbackFunctions *f, fmi2String instance, fmi2Status status,
                    const char *fmt, ...)
{
    char buf[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (f && f->logger) {
        char esc[8192];
        escape_percent(buf, esc, sizeof esc);
        f->logger(f->componentEnvironment, instance ? instance : "", status,
                  status >= fmi2Error ? "logStatusError" : "logAll", esc);
    } else {
        fprintf(stderr, "%s\n", buf);
    }
}

static void inst_log(Inst *w, fmi2Status status, const char *msg)
{
    char esc[8192];
    escape_percent(msg, esc, sizeof esc);
    w->host_logger(w->host_env, w->name, status,
                   status >= fmi2Error ? "logStatusError" : "logAll", esc);
}

/* ------------------------------------------------------------------ paths */
static int own_directory(char *out, size_t n)
{
    Dl_info info;
    if (!dladdr((void *)&own_directory, &info) || !info.dli_fname) return 0;
    snprintf(out, n, "%s", info.dli_fname);
    return 1;
}

/* file:///a%20b/resources -> /a b/resources */
static void uri_to_path(const char *uri, char *out, size_t n)
{
    const char *p = uri ? uri : "";
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (*p != '/') { /* file://host/path: skip the host part */
            const char *slash = strchr(p, '/');
            p = slash ? slash : p;
        }
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
    size_t k = 0;
    while (*p && k + 1 < n) {
        if (p[0] == '%' && p[1] && p[2]) {
            char hex[3] = {p[1], p[2], 0};
            out[k++] = (char)strtol(hex, NULL, 16);
            p += 3;
        } else {
            out[k++] = *p++;
        }
    }
    out[k] = 0;
    while (k > 1 && out[k - 1] == '/') out[--k] = 0;
}

static void strip(char *s)
{
    size_t k = strlen(s);
    while (k && (s[k - 1] == '\n' || s[k - 1] == '\r' || s[k - 1] == ' ' || s[k - 1] == '\t'))
        s[--k] = 0;
    size_t i = 0;
    while (s[i] == ' ' || s[i] == '\t') ++i;
    if (i) memmove(s, s + i, strlen(s + i) + 1);
}

/* First non-empty, non-comment line of <resources>/python_interpreter.txt. */
static int read_interpreter_file(const char *resources, char *out, size_t n)
{
    char path[4096], line[4096];
    snprintf(path, sizeof path, "%s/%s", resources, INTERPRETER_FILE);
    FILE *fp = fopen(path, "r");
    if (!fp) return 0;
    int found = 0;
    while (fgets(line, sizeof line, fp)) {
        strip(line);
        if (line[0] == 0 || line[0] == '#') continue;
        snprintf(out, n, "%s", line);
        found = 1;
        break;
    }
    fclose(fp);
    return found;
}

/* ------------------------------------------------------------------ Python start-up */
static const char *HOW_TO_FIX =
    "This FMU runs its model in CPython " Py_STRINGIFY(PY_MAJOR_VERSION) "." Py_STRINGIFY(
        PY_MINOR_VERSION) " (shared libpython) with the packages listed in "
    "resources/requirements.txt. Fix: set the environment variable " ENV_PYTHON
    " to such a python executable (e.g. /path/to/venv/bin/python), or put its path on the "
    "first line of resources/" INTERPRETER_FILE " inside the FMU.";

static int probe_python(const char *python, const char *origin, char *libpython, size_t n,
                        char *err, size_t errlen)
{
    /* quote the path for /bin/sh: '...' with ' -> '\'' */
    char quoted[8192];
    size_t k = 0;
    quoted[k++] = '\'';
    for (const char *p = python; *p && k + 6 < sizeof quoted; ++p) {
        if (*p == '\'') {
            memcpy(quoted + k, "'\\''", 4);
            k += 4;
        } else {
            quoted[k++] = *p;
        }
    }
    quoted[k++] = '\'';
    quoted[k] = 0;
    char cmd[9000];
    snprintf(cmd, sizeof cmd,
             "%s -I -c 'import sys,os,sysconfig;v=sysconfig.get_config_var;"
             "print(\"SMFMU\",sys.version_info[0],sys.version_info[1],"
             "os.path.join(v(\"LIBDIR\") or \"\",v(\"INSTSONAME\") or v(\"LDLIBRARY\") or \"\"))'"
             " 2>&1",
             quoted);
    FILE *fp = popen(cmd, "r");
    if (!fp) {
        snprintf(err, errlen, "cannot run the Python interpreter '%s' (from %s). %s", python,
                 origin, HOW_TO_FIX);
        return 0;
    }
    char line[4096], first[4096] = "";
    int major = -1, minor = -1, ok = 0;
    while (fgets(line, sizeof line, fp)) {
        if (!first[0]) snprintf(first, sizeof first, "%s", line);
        if (strncmp(line, "SMFMU ", 6) == 0) {
            char lib[4096] = "";
            if (sscanf(line + 6, "%d %d %4095[^\n]", &major, &minor, lib) == 3) {
                snprintf(libpython, n, "%s", lib);
                ok = 1;
            }
        }
    }
    pclose(fp);
    strip(first);
    if (!ok) {
        snprintf(err, errlen, "the Python interpreter '%s' (from %s) is not runnable (%s). %s",
                 python, origin, first[0] ? first : "no output", HOW_TO_FIX);
        return 0;
    }
    if (major != PY_MAJOR_VERSION || minor != PY_MINOR_VERSION) {
        snprintf(err, errlen,
                 "the Python interpreter '%s' (from %s) is Python %d.%d, but this FMU was "
                 "built for Python %d.%d. %s",
                 python, origin, major, minor, PY_MAJOR_VERSION, PY_MINOR_VERSION, HOW_TO_FIX);
        return 0;
    }
    if (access(libpython, R_OK) != 0) {
        snprintf(err, errlen,
                 "the Python interpreter '%s' (from %s) has no shared libpython (looked for "
                 "'%s'); a Python built with --enable-shared is needed. %s",
                 python, origin, libpython, HOW_TO_FIX);
        return 0;
    }
    return 1;
}

#define LOAD_PY(sym)                                                                       \
    __typeof__(&sym) p_##sym = (__typeof__(&sym))dlsym(lib, #sym);                         \
    if (!p_##sym) {                                                                        \
        snprintf(err, errlen, "symbol %s missing in %s", #sym, libpython);                \
        return 0;                                                                          \
    }

#define CHECK_STATUS(st, what)                                                             \
    if (p_PyStatus_Exception(st)) {                                                        \
        snprintf(err, errlen, "starting Python '%s' failed at %s: %s", python, what,      \
                 (st).err_msg ? (st).err_msg : "unknown error");                           \
        return 0;                                                                          \
    }

static int start_python(const char *resources, char *err, size_t errlen)
{
    int (*is_init)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (is_init && is_init()) return 1; /* Python host (e.g. fmpy): use its interpreter */

    char python[4096] = "", origin[4200] = "", libpython[4096] = "";
    const char *env = getenv(ENV_PYTHON);
    if (env && env[0]) {
        snprintf(python, sizeof python, "%s", env);
        snprintf(origin, sizeof origin, "environment variable %s", ENV_PYTHON);
    } else if (read_interpreter_file(resources, python, sizeof python)) {
        snprintf(origin, sizeof origin, "%s/%s", resources, INTERPRETER_FILE);
    } else {
        snprintf(err, errlen, "no Python interpreter named: %s is not set and %s/%s is "
                 "missing or empty. %s", ENV_PYTHON, resources, INTERPRETER_FILE, HOW_TO_FIX);
        return 0;
    }
    if (access(python, X_OK) != 0) {
        snprintf(err, errlen, "the Python interpreter '%s' (from %s) does not exist or is not "
                 "executable. %s", python, origin, HOW_TO_FIX);
        return 0;
    }
    if (!probe_python(python, origin, libpython, sizeof libpython, err, errlen)) return 0;

    void *lib = dlopen(libpython, RTLD_NOW | RTLD_GLOBAL);
    if (!lib) {
        snprintf(err, errlen, "cannot load '%s' (libpython of '%s'): %s", libpython, python,
                 dlerror());
        return 0;
    }
    LOAD_PY(Py_IsInitialized)
    if (p_Py_IsInitialized()) return 1;
    LOAD_PY(PyPreConfig_InitPythonConfig)
    LOAD_PY(Py_PreInitialize)
    LOAD_PY(PyStatus_Exception)
    LOAD_PY(PyConfig_InitPythonConfig)
    LOAD_PY(PyConfig_SetBytesString)
    LOAD_PY(Py_InitializeFromConfig)
    LOAD_PY(PyConfig_Clear)
    LOAD_PY(PyEval_SaveThread)

    PyPreConfig pre;
    p_PyPreConfig_InitPythonConfig(&pre);
    pre.utf8_mode = 1;
    pre.use_environment = 0;
    pre.parse_argv = 0;
    PyStatus st = p_Py_PreInitialize(&pre);
    CHECK_STATUS(st, "Py_PreInitialize")

    PyConfig cfg;
    p_PyConfig_InitPythonConfig(&cfg);
    cfg.install_signal_handlers = 0; /* leave the host's signal handlers alone */
    cfg.parse_argv = 0;
    cfg.use_environment = 0; /* ignore PYTHONPATH/PYTHONHOME of the host's environment */
    cfg.user_site_directory = 0;
#if PY_VERSION_HEX >= 0x030B0000
    cfg.safe_path = 1;
#endif
    st = p_PyConfig_SetBytesString(&cfg, &cfg.program_name, python);
    if (p_PyStatus_Exception(st)) {
        p_PyConfig_Clear(&cfg);
        CHECK_STATUS(st, "PyConfig_SetBytesString")
    }
    st = p_Py_InitializeFromConfig(&cfg);
    p_PyConfig_Clear(&cfg);
    CHECK_STATUS(st, "Py_InitializeFromConfig")
    p_PyEval_SaveThread(); /* release the GIL: pythonfmu takes it per call */
    return 1;
}

static void release_pythonfmu_state(void)
{
    if (g_inner.finalizePythonInterpreter) g_inner.finalizePythonInterpreter();
}

#define LOAD_INNER(field, sym)                                                             \
    *(void **)(&g_inner.field) = dlsym(h, sym);                                            \
    if (!g_inner.field) {                                                                  \
        snprintf(err, errlen, "symbol %s missing in %s", sym, inner);                     \
        return 0;                                                                          \
    }

static int load_inner(char *err, size_t errlen)
{
    char self[4096], inner[4200];
    if (!own_directory(self, sizeof self)) {
        snprintf(err, errlen, "cannot find the path of the loader library");
        return 0;
    }
    size_t k = strlen(self);
    if (k > 3 && strcmp(self + k - 3, ".so") == 0) self[k - 3] = 0;
    snprintf(inner, sizeof inner, "%s_pythonfmu.so", self);
    void *h = dlopen(inner, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        snprintf(err, errlen, "cannot load pythonfmu's library: %s", dlerror());
        return 0;
    }
    g_inner.handle = h;
    LOAD_INNER(Instantiate, "fmi2Instantiate")
    LOAD_INNER(FreeInstance, "fmi2FreeInstance")
    LOAD_INNER(SetupExperiment, "fmi2SetupExperiment")
    LOAD_INNER(EnterInitializationMode, "fmi2EnterInitializationMode")
    LOAD_INNER(ExitInitializationMode, "fmi2ExitInitializationMode")
    LOAD_INNER(Terminate, "fmi2Terminate")
    LOAD_INNER(Reset, "fmi2Reset")
    LOAD_INNER(GetReal, "fmi2GetReal")
    LOAD_INNER(GetInteger, "fmi2GetInteger")
    LOAD_INNER(GetBoolean, "fmi2GetBoolean")
    LOAD_INNER(GetString, "fmi2GetString")
    LOAD_INNER(SetReal, "fmi2SetReal")
    LOAD_INNER(SetInteger, "fmi2SetInteger")
    LOAD_INNER(SetBoolean, "fmi2SetBoolean")
    LOAD_INNER(SetString, "fmi2SetString")
    LOAD_INNER(GetFMUstate, "fmi2GetFMUstate")
    LOAD_INNER(SetFMUstate, "fmi2SetFMUstate")
    LOAD_INNER(FreeFMUstate, "fmi2FreeFMUstate")
    LOAD_INNER(SerializedFMUstateSize, "fmi2SerializedFMUstateSize")
    LOAD_INNER(SerializeFMUstate, "fmi2SerializeFMUstate")
    LOAD_INNER(DeSerializeFMUstate, "fmi2DeSerializeFMUstate")
    LOAD_INNER(DoStep, "fmi2DoStep")
    LOAD_INNER(GetRealStatus, "fmi2GetRealStatus")
    /* optional: absent in other pythonfmu versions */
    *(void **)(&g_inner.finalizePythonInterpreter) = dlsym(h, "finalizePythonInterpreter");
    if (g_inner.finalizePythonInterpreter) atexit(release_pythonfmu_state);
    return 1;
}

static int ensure_ready(const char *resources, char *err, size_t errlen)
{
    pthread_mutex_lock(&g_lock);
    int ok = g_ready;
    if (!ok) {
        if (!g_python_started) g_python_started = start_python(resources, err, errlen);
        ok = g_python_started && load_inner(err, errlen);
        if (!ok && g_inner.handle == NULL) memset(&g_inner, 0, sizeof g_inner);
        g_ready = ok;
    }
    pthread_mutex_unlock(&g_lock);
    return ok;
}

/* ------------------------------------------------------------------ FMI functions */
EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                     fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                     const fmi2CallbackFunctions *functions,
                                     fmi2Boolean visible, fmi2Boolean loggingOn)
{
    char err[8192] = "", resources[4096];
    if (!functions || !functions->logger) return NULL;
    if (fmuType != fmi2CoSimulation) {
        own_log(functions, instanceName, fmi2Error,
                "this FMU supports co-simulation only (fmi2Instantiate with fmuType=%d)",
                (int)fmuType);
        return NULL;
    }
    uri_to_path(fmuResourceLocation, resources, sizeof resources);
    if (!ensure_ready(resources, err, sizeof err)) {
        own_log(functions, instanceName, fmi2Error, "seatmodel FMU loader: %s", err);
        return NULL;
    }
    Inst *w = (Inst *)calloc(1, sizeof(Inst));
    if (!w) return NULL;
    snprintf(w->name, sizeof w->name, "%s", instanceName ? instanceName : "");
    w->host_logger = functions->logger;
    w->host_env = functions->componentEnvironment;
    w->debug = loggingOn ? 1 : 0;
    w->cb.logger = wrap_logger;
    w->cb.allocateMemory = functions->allocateMemory;
    w->cb.freeMemory = functions->freeMemory;
    w->cb.stepFinished = functions->stepFinished;
    w->cb.componentEnvironment = w;
    w->inner = g_inner.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation,
                                   (const fmi2CallbackFunctions *)&w->cb, visible, fmi2True);
    if (!w->inner) { /* pythonfmu logged the reason (fmi2Fatal) through wrap_logger */
        free(w);
        return NULL;
    }
    return w;
}

static void free_categories(Inst *w)
{
    for (size_t i = 0; i < w->n_categories; ++i) free(w->categories[i]);
    free(w->categories);
    w->categories = NULL;
    w->n_categories = 0;
}

EXPORT void fmi2FreeInstance(fmi2Component c)
{
    Inst *w = (Inst *)c;
    if (!w) return;
    /* after fmi2Fatal pythonfmu has already released its Python objects: freeing the
       instance would release them again, so it is leaked instead */
    if (!w->dead) g_inner.FreeInstance(w->inner);
    free_categories(w);
    free(w);
}

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                      size_t nCategories, const fmi2String categories[])
{
    Inst *w = (Inst *)c;
    if (!w) return fmi2Error;
    free_categories(w);
    w->debug = loggingOn ? 1 : 0;
    if (nCategories > 0 && categories) {
        w->categories = (char **)calloc(nCategories, sizeof(char *));
        if (!w->categories) return fmi2Error;
        for (size_t i = 0; i < nCategories; ++i)
            w->categories[i] = strdup(categories[i] ? categories[i] : "");
        w->n_categories = nCategories;
    }
    return fmi2OK;
}

static fmi2Status finish(Inst *w, fmi2Status s)
{
    if (s == fmi2Fatal) {
        w->dead = 1;
        return fmi2Fatal;
    }
    fmi2Status logged = w->worst > fmi2Error ? fmi2Error : w->worst;
    return logged > s ? logged : s;
}

#define BEGIN                                                                              \
    Inst *w = (Inst *)c;                                                                   \
    if (!w) return fmi2Error;                                                              \
    if (w->dead) {                                                                         \
        inst_log(w, fmi2Error, "the instance is unusable after an earlier fmi2Fatal");    \
        return fmi2Error;                                                                  \
    }                                                                                      \
    w->worst = fmi2OK;

#define FORWARD(call)                                                                      \
    BEGIN                                                                                  \
    return finish(w, g_inner.call);

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                      fmi2Real tolerance, fmi2Real startTime,
                                      fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    FORWARD(SetupExperiment(w->inner, toleranceDefined, tolerance, startTime, stopTimeDefined,
                            stopTime))
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    FORWARD(EnterInitializationMode(w->inner))
}
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    FORWARD(ExitInitializationMode(w->inner))
}
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { FORWARD(Terminate(w->inner)) }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { FORWARD(Reset(w->inner)) }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                              fmi2Real value[])
{
    FORWARD(GetReal(w->inner, vr, nvr, value))
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 fmi2Integer value[])
{
    FORWARD(GetInteger(w->inner, vr, nvr, value))
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 fmi2Boolean value[])
{
    FORWARD(GetBoolean(w->inner, vr, nvr, value))
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                fmi2String value[])
{
    FORWARD(GetString(w->inner, vr, nvr, value))
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                              const fmi2Real value[])
{
    FORWARD(SetReal(w->inner, vr, nvr, value))
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 const fmi2Integer value[])
{
    FORWARD(SetInteger(w->inner, vr, nvr, value))
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 const fmi2Boolean value[])
{
    FORWARD(SetBoolean(w->inner, vr, nvr, value))
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                const fmi2String value[])
{
    FORWARD(SetString(w->inner, vr, nvr, value))
}

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    FORWARD(GetFMUstate(w->inner, state))
}
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    FORWARD(SetFMUstate(w->inner, state))
}
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    BEGIN
    if (!state || !*state) return fmi2OK;
    fmi2Status s = finish(w, g_inner.FreeFMUstate(w->inner, state));
    *state = NULL;
    return s;
}
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    FORWARD(SerializedFMUstateSize(w->inner, state, size))
}
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state,
                                        fmi2Byte serializedState[], size_t size)
{
    FORWARD(SerializeFMUstate(w->inner, state, serializedState, size))
}
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                          size_t size, fmi2FMUstate *state)
{
    FORWARD(DeSerializeFMUstate(w->inner, serializedState, size, state))
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                             fmi2Real communicationStepSize,
                             fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    FORWARD(DoStep(w->inner, currentCommunicationPoint, communicationStepSize,
                   noSetFMUStatePriorToCurrentPoint))
}

EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    FORWARD(GetRealStatus(w->inner, s, value))
}

static fmi2Status unsupported(fmi2Component c, const char *what)
{
    Inst *w = (Inst *)c;
    if (!w) return fmi2Error;
    char msg[256];
    snprintf(msg, sizeof msg, "%s is not supported by this FMU", what);
    inst_log(w, fmi2Error, msg);
    return fmi2Error;
}

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                               size_t nu, const fmi2ValueReference z[],
                                               size_t nz, const fmi2Real dv[], fmi2Real dz[])
{
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                              size_t nvr, const fmi2Integer order[],
                                              const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                               size_t nvr, const fmi2Integer order[],
                                               fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}
EXPORT fmi2Status fmi2CancelStep(fmi2Component c)
{
    return unsupported(c, "fmi2CancelStep (doStep is synchronous)");
}
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s; (void)value;
    return unsupported(c, "fmi2GetStatus");
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                       fmi2Integer *value)
{
    (void)s; (void)value;
    return unsupported(c, "fmi2GetIntegerStatus");
}
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                       fmi2Boolean *value)
{
    Inst *w = (Inst *)c;
    if (w && s == fmi2Terminated && value) { /* the slave never asks to terminate */
        *value = fmi2False;
        return fmi2OK;
    }
    return unsupported(c, "fmi2GetBooleanStatus for this status kind");
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                      fmi2String *value)
{
    (void)s; (void)value;
    return unsupported(c, "fmi2GetStringStatus");
}
