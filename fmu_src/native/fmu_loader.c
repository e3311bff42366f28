/* seatmodel FMU loader: finds or starts CPython for the FMU's native bridge.
 *
 * Installed, together with fmu_bridge.c (the fmi2* functions), as the FMU's only binary
 * binaries/linux64/<id>.so. The library links no Python symbol, so any host can load it;
 * on the first fmi2Instantiate, loader_ensure_python():
 *
 *   1. uses the running interpreter when the process already has one (Py_IsInitialized
 *      found with dlsym(RTLD_DEFAULT) and true: a Python host such as fmpy);
 *   2. otherwise finds the interpreter to start:
 *        - the environment variable SEATMODEL_FMU_PYTHON (path of a python executable), or
 *        - the first non-comment line of <resources>/python_interpreter.txt (written at
 *          build time: the build interpreter),
 *      asks it (subprocess "python -I -c ...") for its version and shared libpython,
 *      loads that libpython with RTLD_GLOBAL and starts it with the program name set to
 *      the interpreter path (so a venv's pyvenv.cfg and site-packages are used), without
 *      installing signal handlers, in UTF-8 mode, ignoring PYTHON* environment variables,
 *      and releases the GIL (the bridge takes it per call with PyGILState_Ensure). That
 *      interpreter is started once per process and stays alive until the process exits
 *      (it is never finalized: no exit handler touches it, so exit is clean);
 *   3. looks up every CPython API function the bridge uses (pyapi.h) with dlsym in that
 *      interpreter and checks that its version is the one this library was compiled for.
 *
 * Compiled at FMU build time by seatmodel.fmu.builder against the build interpreter's
 * Python.h (types and symbol-free inline macros only: no Python symbol is linked).
 */
#define _GNU_SOURCE
#include "fmu_loader.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* glibc 2.34 moved dlopen, dlsym and dlerror from libdl.so.2 into libc.so.6, exporting
 * them there at the new default version GLIBC_2.34 next to the old GLIBC_2.2.5 ones
 * (kept so that old binaries still load). A library linked against glibc >= 2.34 would
 * therefore need GLIBC_2.34 and fail to load on older systems, although it uses nothing
 * newer. The .symver directives below (GNU as manual, "Symver": references to a name the
 * file does not define are bound to name@version) make these references ask for
 * GLIBC_2.2.5, the x86_64 version of these functions in every glibc: libc.so.6 provides
 * it from 2.34 on, libdl.so.2 before (seatmodel.fmu.builder links libdl.so.2 so that it
 * is loaded there). Both versions are the same function (one address in libc.so.6).
 * With the pins the binary needs no glibc symbol version newer than GLIBC_2.27, the
 * newest that libmujoco needs (tests/fmu/test_build.py checks it). pthread_mutex_lock
 * and pthread_mutex_unlock need no pin: libc.so.6 has always exported them at
 * GLIBC_2.2.5. */
#if defined(__GLIBC__) && defined(__x86_64__)
__asm__(".symver dlopen,dlopen@GLIBC_2.2.5");
__asm__(".symver dlsym,dlsym@GLIBC_2.2.5");
__asm__(".symver dlerror,dlerror@GLIBC_2.2.5");
#endif

#define ENV_PYTHON "SEATMODEL_FMU_PYTHON"
#define INTERPRETER_FILE "python_interpreter.txt"

SeatmodelPyApi py;
static int g_ready = 0; /* Python runs in this process and py is filled */
static pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;

/* ------------------------------------------------------------------ paths */
/* file:///a%20b/resources -> /a b/resources */
void loader_uri_to_path(const char *uri, char *out, size_t n)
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

void loader_strip(char *s)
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
        loader_strip(line);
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
    loader_strip(first);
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

/* Start Python (or find the running one); *handle gets the dlsym handle of its symbols. */
static int start_python(const char *resources, void **handle, char *err, size_t errlen)
{
    int (*is_init)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (is_init && is_init()) { /* Python host (e.g. fmpy): use its interpreter */
        *handle = RTLD_DEFAULT;
        return 1;
    }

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
    *handle = lib;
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
    p_PyEval_SaveThread(); /* release the GIL: the bridge takes it per call */
    return 1;
}

/* ------------------------------------------------------------------ API table */
static int resolve_api(void *h, char *err, size_t errlen)
{
    SeatmodelPyApi api;
    memset(&api, 0, sizeof api);
#define SEATMODEL_PY_RESOLVE(name)                                                         \
    *(void **)(&api.name) = dlsym(h, #name);                                               \
    if (!api.name) {                                                                       \
        snprintf(err, errlen, "the Python interpreter lacks the C API function %s", #name);\
        return 0;                                                                          \
    }
    SEATMODEL_PY_FUNCTIONS(SEATMODEL_PY_RESOLVE)
#undef SEATMODEL_PY_RESOLVE
    api.None = (PyObject *)dlsym(h, "_Py_NoneStruct");
    if (!api.None) {
        snprintf(err, errlen, "the Python interpreter lacks _Py_NoneStruct");
        return 0;
    }
    /* the layouts behind the inline macros are those of the compile-time version */
    char want[32];
    snprintf(want, sizeof want, "%d.%d.", PY_MAJOR_VERSION, PY_MINOR_VERSION);
    const char *have = api.Py_GetVersion();
    if (strncmp(have, want, strlen(want)) != 0) {
        snprintf(err, errlen, "the Python interpreter in this process is %.40s, but this FMU "
                 "was built for Python %d.%d. %s", have, PY_MAJOR_VERSION, PY_MINOR_VERSION,
                 HOW_TO_FIX);
        return 0;
    }
    py = api;
    return 1;
}

int loader_ensure_python(const char *resources, char *err, size_t errlen)
{
    pthread_mutex_lock(&g_lock);
    int ok = g_ready;
    if (!ok) {
        void *handle = NULL;
        ok = start_python(resources, &handle, err, errlen) && resolve_api(handle, err, errlen);
        g_ready = ok;
    }
    pthread_mutex_unlock(&g_lock);
    return ok;
}
