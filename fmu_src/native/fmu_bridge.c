/* seatmodel FMI 2.0 co-simulation bridge: the fmi2* functions, calling the Python slave.
 *
 * Replaces pythonfmu's C++ runtime (whose 0.7.0 release corrupts the Python heap when
 * several instances live in one process); pythonfmu stays the Python base class. Per
 * instance:
 *
 *   - fmi2Instantiate puts <resources> first on sys.path (once per process: skipped when
 *     already present), imports the module named on the first line of
 *     <resources>/slavemodule.txt, takes the one class defined in that module (its
 *     __module__) that is a subclass of pythonfmu.Fmi2Slave, and creates the slave as
 *     cls(instance_name=..., resources=<resources path>, visible=bool);
 *   - every call takes the GIL with PyGILState_Ensure/Release (any host thread), calls
 *     the slave method through PyObject_VectorcallMethod with names interned once per
 *     process, then drains the slave's log queue (_get_log_queue(), a list of
 *     pythonfmu.logmsg.LogMsg with .status .category .msg): each message goes to the
 *     host's logger as logger(env, name, status, category, "%s", text) (status fmi2Fatal
 *     is reported as fmi2Error); warnings and worse always, fmi2OK messages when the host
 *     enabled debug logging (and the category, if it gave a list);
 *   - the call returns the worst status logged during it (fmi2Error at most) or the
 *     call's own status if worse (do_step() -> False gives fmi2Discard). A Python
 *     exception escaping a slave method is logged with its traceback and gives fmi2Error;
 *     the instance stays usable. fmi2Fatal is never returned;
 *   - fmi2Reset creates a new slave object with the same arguments (what pythonfmu did:
 *     ModelSlave's __init__ gives the start values); fmi2GetFMUstate wraps the object
 *     returned by _get_fmu_state() (a new reference held by the state), fmi2SetFMUstate
 *     passes it to _set_fmu_state(), (de)serialisation uses the class's
 *     _fmu_state_to_bytes / _fmu_state_from_bytes.
 *
 * One process, several FMUs. Each build's slave module has a unique content-hashed name
 * (<script>_<hash>), so two builds never share a module. Packages the slave imports
 * (seatmodel, pythonfmu, numpy ...) are ordinary imports: a process holds one `seatmodel`
 * - the first found on sys.path when it is first imported (in fmpy usually the host's own;
 * in a native host the first FMU's resources/ copy) - and every FMU in the process uses
 * it. This is deliberate: giving each FMU its own copy would need renamed packages, and
 * the slaves import seatmodel lazily (at fmi2ExitInitializationMode), so swapping
 * sys.modules around the import would not isolate them. It is safe because FMUs built by
 * build_fmu.py from one tree carry identical copies, and seatmodel keeps no module-level
 * mutable state (style rule; no cache or global found in it), so instances share no data
 * through it. FMUs built from different seatmodel versions must not be loaded into one
 * process; ModelSlave logs (fmi2OK, debug logging) which seatmodel an instance uses.
 * When the directory a package was first imported from is gone (fmpy deletes each
 * extraction after simulate_fmu), the slave module's preamble (seatmodel.fmu.builder.
 * ADOPT_PREAMBLE) lets its missing submodules come from this FMU's copy, and the model
 * reads its data files from this FMU's resources.
 *
 * References: every PyObject* stored in a struct below is a strong (owned) reference
 * released exactly once; lists built for a call own their items (PyList_SET_ITEM steals
 * the new reference); borrowed references (PySys_GetObject, PyModule_GetDict,
 * PyDict_Next, PySequence_Fast_ITEMS) are used only while their owner is alive and are
 * never released.
 */
#define _GNU_SOURCE
#include "fmu_loader.h"

#include <limits.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define EXPORT __attribute__((visibility("default")))
#define INCREF(o) py.Py_IncRef((PyObject *)(o))
#define DECREF(o) py.Py_DecRef((PyObject *)(o)) /* accepts NULL */
#define INST_MAGIC 0x534d4649u                  /* "SMFI" */
#define STATE_MAGIC 0x534d5354u                 /* "SMST" */
#define MAX_ARGS 4

/* ------------------------------------------------------------------ process-wide names */
/* Interned method/attribute names, created once under the GIL (owned, never released:
   the interpreter outlives every instance). */
typedef struct {
    int ready;
    PyObject *setup_experiment, *enter_initialization_mode, *exit_initialization_mode,
        *do_step, *terminate, *get_real, *set_real, *get_integer, *set_integer, *get_boolean,
        *set_boolean, *get_string, *set_string, *get_fmu_state, *set_fmu_state,
        *fmu_state_to_bytes, *fmu_state_from_bytes, *get_log_queue, *status, *category, *msg,
        *module, *empty_tuple, *empty_str, *format_exception;
} Names;
static Names N;

static int names_init(void)
{
    if (N.ready) return 1;
    Names n;
    memset(&n, 0, sizeof n);
#define INTERN(field, text)                                                                \
    if (!(n.field = py.PyUnicode_InternFromString(text))) return 0;
    INTERN(setup_experiment, "setup_experiment")
    INTERN(enter_initialization_mode, "enter_initialization_mode")
    INTERN(exit_initialization_mode, "exit_initialization_mode")
    INTERN(do_step, "do_step")
    INTERN(terminate, "terminate")
    INTERN(get_real, "get_real")
    INTERN(set_real, "set_real")
    INTERN(get_integer, "get_integer")
    INTERN(set_integer, "set_integer")
    INTERN(get_boolean, "get_boolean")
    INTERN(set_boolean, "set_boolean")
    INTERN(get_string, "get_string")
    INTERN(set_string, "set_string")
    INTERN(get_fmu_state, "_get_fmu_state")
    INTERN(set_fmu_state, "_set_fmu_state")
    INTERN(fmu_state_to_bytes, "_fmu_state_to_bytes")
    INTERN(fmu_state_from_bytes, "_fmu_state_from_bytes")
    INTERN(get_log_queue, "_get_log_queue")
    INTERN(status, "status")
    INTERN(category, "category")
    INTERN(msg, "msg")
    INTERN(module, "__module__")
    INTERN(empty_str, "")
#undef INTERN
    if (!(n.empty_tuple = py.PyTuple_New(0))) return 0;
    PyObject *tb = py.PyImport_ImportModule("traceback");
    if (!tb) return 0;
    n.format_exception = py.PyObject_GetAttrString(tb, "format_exception");
    DECREF(tb);
    if (!n.format_exception) return 0;
    n.ready = 1;
    N = n;
    return 1;
}

/* ------------------------------------------------------------------ instance */
typedef struct {
    unsigned magic;
    PyObject *cls;     /* the slave class */
    PyObject *slave;   /* the slave object */
    PyObject *kwargs;  /* constructor keyword arguments (for fmi2Reset) */
    PyObject *strings; /* result of the last fmi2GetString: keeps its char* alive */
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
    int debug;
    char **categories;
    size_t n_categories;
    fmi2Status worst; /* worst status logged during the current call */
    char name[256];
} Inst;

typedef struct {
    unsigned magic;
    PyObject *obj; /* what _get_fmu_state() / _fmu_state_from_bytes() returned */
    PyObject *ser; /* bytes from _fmu_state_to_bytes(obj), computed on first need */
} State;

static int category_enabled(const Inst *w, const char *category)
{
    if (!w->debug) return 0;
    if (w->n_categories == 0) return 1;
    for (size_t i = 0; i < w->n_categories; ++i) {
        if (strcmp(w->categories[i], "logAll") == 0) return 1;
        if (category && strcmp(category, w->categories[i]) == 0) return 1;
    }
    return 0;
}

static const char *status_category(fmi2Status s)
{
    switch (s) {
    case fmi2Warning: return "logStatusWarning";
    case fmi2Discard: return "logStatusDiscard";
    case fmi2Error: return "logStatusError";
    default: return "logAll";
    }
}

/* One message to the host (text passed as an argument of "%s", never as the format). */
static void deliver(Inst *w, long status, const char *category, const char *text)
{
    fmi2Status s = status <= 0 ? fmi2OK : status >= fmi2Error ? fmi2Error : (fmi2Status)status;
    if (s > w->worst) w->worst = s;
    if (s >= fmi2Warning || category_enabled(w, category))
        w->logger(w->env, w->name, s, category && category[0] ? category : status_category(s),
                  "%s", text ? text : "");
}

static void inst_logf(Inst *w, fmi2Status status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void inst_logf(Inst *w, fmi2Status status, const char *fmt, ...)
{
    char buf[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    deliver(w, status, NULL, buf);
}

/* Log the pending Python exception (with traceback) at fmi2Error and clear it. */
static void report_exception(Inst *w, const char *where)
{
    PyObject *type = NULL, *value = NULL, *tb = NULL;
    py.PyErr_Fetch(&type, &value, &tb);
    if (!type) {
        inst_logf(w, fmi2Error, "%s failed without a Python exception", where);
        return;
    }
    py.PyErr_NormalizeException(&type, &value, &tb);
    PyObject *text = NULL;
    if (N.ready) { /* "".join(traceback.format_exception(type, value, tb)) */
        PyObject *targs = py.PyTuple_New(3), *lines = NULL;
        if (targs) {
            PyObject *items[3] = {type, value ? value : py.None, tb ? tb : py.None};
            for (int i = 0; i < 3; ++i) {
                INCREF(items[i]);
                PyTuple_SET_ITEM(targs, i, items[i]); /* steals the new reference */
            }
            lines = py.PyObject_Call(N.format_exception, targs, NULL);
            DECREF(targs);
        }
        if (lines) {
            text = py.PyUnicode_Join(N.empty_str, lines);
            DECREF(lines);
        }
        if (!text) py.PyErr_Clear();
    }
    if (!text && value) {
        text = py.PyObject_Str(value);
        if (!text) py.PyErr_Clear();
    }
    const char *s = text ? py.PyUnicode_AsUTF8AndSize(text, NULL) : NULL;
    if (!s) py.PyErr_Clear();
    size_t n = strlen(where) + (s ? strlen(s) : 0) + 64;
    char *buf = (char *)malloc(n);
    if (buf) {
        snprintf(buf, n, "%s: the Python slave raised an exception:\n%s", where,
                 s ? s : ((PyTypeObject *)type)->tp_name);
        size_t k = strlen(buf);
        while (k && buf[k - 1] == '\n') buf[--k] = 0;
        deliver(w, fmi2Error, "logStatusError", buf);
        free(buf);
    } else {
        deliver(w, fmi2Error, "logStatusError", where);
    }
    DECREF(text);
    DECREF(type);
    DECREF(value);
    DECREF(tb);
}

/* Pass every queued LogMsg of the slave to the host and empty the queue. */
static void drain(Inst *w)
{
    if (!w->slave) return;
    PyObject *self[2] = {NULL, w->slave};
    PyObject *q = py.PyObject_VectorcallMethod(N.get_log_queue, self + 1,
                                               1 | PY_VECTORCALL_ARGUMENTS_OFFSET, NULL);
    if (!q) {
        report_exception(w, "_get_log_queue()");
        return;
    }
    if (!PyList_Check(q)) {
        DECREF(q);
        inst_logf(w, fmi2Error, "_get_log_queue() did not return a list");
        return;
    }
    Py_ssize_t n = PyList_GET_SIZE(q);
    for (Py_ssize_t i = 0; i < n; ++i) {
        PyObject *m = PyList_GET_ITEM(q, i); /* borrowed: q holds it */
        long status = fmi2Error;
        const char *cat = NULL, *text = NULL;
        PyObject *st = py.PyObject_GetAttr(m, N.status);
        if (st) {
            status = py.PyLong_AsLong(st);
            if (status == -1 && py.PyErr_Occurred()) {
                py.PyErr_Clear();
                status = fmi2Error;
            }
        } else {
            py.PyErr_Clear();
        }
        PyObject *ca = py.PyObject_GetAttr(m, N.category);
        if (!ca) py.PyErr_Clear();
        if (ca && PyUnicode_Check(ca)) {
            cat = py.PyUnicode_AsUTF8AndSize(ca, NULL);
            if (!cat) py.PyErr_Clear();
        }
        PyObject *ms = py.PyObject_GetAttr(m, N.msg);
        PyObject *mstr = ms ? py.PyObject_Str(ms) : NULL;
        if (!mstr) py.PyErr_Clear();
        if (mstr) {
            text = py.PyUnicode_AsUTF8AndSize(mstr, NULL);
            if (!text) py.PyErr_Clear();
        }
        deliver(w, status, cat, text ? text : "(log message without text)");
        DECREF(mstr);
        DECREF(ms);
        DECREF(ca);
        DECREF(st);
    }
    if (n > 0 && py.PyList_SetSlice(q, 0, n, NULL) != 0) report_exception(w, "log queue");
    DECREF(q);
}

/* Worst status among the queued messages (fmi2OK if none or on any failure). */
static long queue_worst(Inst *w)
{
    PyObject *self[2] = {NULL, w->slave};
    PyObject *q = py.PyObject_VectorcallMethod(N.get_log_queue, self + 1,
                                               1 | PY_VECTORCALL_ARGUMENTS_OFFSET, NULL);
    long worst = fmi2OK;
    if (q && PyList_Check(q)) {
        for (Py_ssize_t i = 0; i < PyList_GET_SIZE(q); ++i) {
            PyObject *st = py.PyObject_GetAttr(PyList_GET_ITEM(q, i), N.status);
            long s = st ? py.PyLong_AsLong(st) : fmi2Error;
            DECREF(st);
            if (s == -1) s = fmi2Error;
            if (s > worst) worst = s;
        }
    }
    if (py.PyErr_Occurred()) py.PyErr_Clear();
    DECREF(q);
    return worst;
}

/* self.<name>(*argv): argv are borrowed; returns a new reference or NULL (exception). */
static PyObject *call(PyObject *self, PyObject *name, PyObject **argv, size_t nargs)
{
    PyObject *args[MAX_ARGS + 2];
    args[0] = NULL; /* spare slot for PY_VECTORCALL_ARGUMENTS_OFFSET */
    args[1] = self;
    for (size_t i = 0; i < nargs; ++i) args[2 + i] = argv[i];
    return py.PyObject_VectorcallMethod(name, args + 1,
                                        (1 + nargs) | PY_VECTORCALL_ARGUMENTS_OFFSET, NULL);
}

/* Call a method whose result is not needed; 1 on success, 0 (logged) on exception. */
static int call_void(Inst *w, PyObject *name, PyObject **argv, size_t nargs, const char *where)
{
    PyObject *r = call(w->slave, name, argv, nargs);
    if (!r) {
        report_exception(w, where);
        return 0;
    }
    DECREF(r);
    return 1;
}

static Inst *inst_of(fmi2Component c)
{
    Inst *w = (Inst *)c;
    return (w && w->magic == INST_MAGIC) ? w : NULL;
}

static fmi2Status finish(Inst *w, fmi2Status s)
{
    fmi2Status logged = w->worst > fmi2Error ? fmi2Error : w->worst;
    s = logged > s ? logged : s;
    return s > fmi2Error ? fmi2Error : s;
}

/* Enter a call: NULL if the instance is invalid or Python is shutting down. */
#define ENTER(where)                                                                       \
    Inst *w = inst_of(c);                                                                  \
    if (!w || py._Py_IsFinalizing()) return fmi2Error;                                     \
    PyGILState_STATE gil_ = py.PyGILState_Ensure();                                        \
    w->worst = fmi2OK;                                                                     \
    fmi2Status st_ = fmi2OK;                                                               \
    const char *where_ = where;                                                            \
    (void)where_;

#define LEAVE                                                                              \
    drain(w);                                                                              \
    py.PyGILState_Release(gil_);                                                           \
    return finish(w, st_);

static PyObject *vr_list(const fmi2ValueReference vr[], size_t n)
{
    PyObject *l = py.PyList_New((Py_ssize_t)n);
    if (!l) return NULL;
    for (size_t i = 0; i < n; ++i) {
        PyObject *o = py.PyLong_FromUnsignedLong(vr[i]);
        if (!o) {
            DECREF(l);
            return NULL;
        }
        PyList_SET_ITEM(l, (Py_ssize_t)i, o); /* steals o */
    }
    return l;
}

/* ------------------------------------------------------------------ FMI: set-up */
EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

static void pre_log(const fmi2CallbackFunctions *f, fmi2String name, const char *msg)
{
    f->logger(f->componentEnvironment, name ? name : "", fmi2Error, "logStatusError", "%s",
              msg);
}

static int read_module_name(const char *resources, char *out, size_t n)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/slavemodule.txt", resources);
    FILE *fp = fopen(path, "r");
    if (!fp) return 0;
    int ok = fgets(out, (int)n, fp) != NULL;
    fclose(fp);
    if (!ok) return 0;
    loader_strip(out);
    return out[0] != 0;
}

/* The one class defined in module `mod` (named `modname`) deriving from Fmi2Slave.
   Returns a new reference, or NULL with a message in err (Python error cleared). */
static PyObject *find_slave_class(PyObject *mod, PyObject *modname, char *err, size_t errlen,
                                  Inst *w)
{
    PyObject *m = py.PyImport_ImportModule("pythonfmu.fmi2slave");
    if (!m) {
        report_exception(w, "import pythonfmu.fmi2slave");
        snprintf(err, errlen, "cannot import pythonfmu (the slave's base class)");
        return NULL;
    }
    PyObject *base = py.PyObject_GetAttrString(m, "Fmi2Slave");
    DECREF(m);
    if (!base) {
        report_exception(w, "pythonfmu.fmi2slave.Fmi2Slave");
        snprintf(err, errlen, "pythonfmu has no Fmi2Slave class");
        return NULL;
    }
    PyObject *dict = py.PyModule_GetDict(mod); /* borrowed */
    PyObject *key, *value, *found = NULL;
    Py_ssize_t pos = 0;
    int count = 0;
    char names[512] = "";
    while (dict && py.PyDict_Next(dict, &pos, &key, &value)) { /* borrowed */
        if (!PyType_Check(value) || value == base) continue;
        int sub = py.PyObject_IsSubclass(value, base);
        if (sub < 0) py.PyErr_Clear();
        if (sub != 1) continue;
        PyObject *owner = py.PyObject_GetAttr(value, N.module);
        int here = owner ? py.PyObject_RichCompareBool(owner, modname, Py_EQ) : -1;
        DECREF(owner);
        if (here < 0) py.PyErr_Clear();
        if (here != 1) continue; /* imported into the module (e.g. ModelSlave) */
        ++count;
        found = value;
        size_t k = strlen(names);
        snprintf(names + k, sizeof names - k, "%s%s", k ? ", " : "",
                 ((PyTypeObject *)value)->tp_name);
    }
    DECREF(base);
    if (count != 1) {
        snprintf(err, errlen, "the slave module must define exactly one subclass of "
                 "pythonfmu.Fmi2Slave, found %d (%s)", count, names);
        return NULL;
    }
    INCREF(found);
    return found;
}

static void inst_free_c(Inst *w)
{
    for (size_t i = 0; i < w->n_categories; ++i) free(w->categories[i]);
    free(w->categories);
    w->magic = 0;
    free(w);
}

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                     fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                     const fmi2CallbackFunctions *functions,
                                     fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)fmuGUID;
    char err[8192] = "", resources[4096], modname[512];
    if (!functions || !functions->logger) return NULL;
    if (fmuType != fmi2CoSimulation) {
        snprintf(err, sizeof err, "this FMU supports co-simulation only (fmi2Instantiate "
                 "with fmuType=%d)", (int)fmuType);
        pre_log(functions, instanceName, err);
        return NULL;
    }
    if (!fmuResourceLocation || !fmuResourceLocation[0]) {
        pre_log(functions, instanceName, "fmi2Instantiate: no fmuResourceLocation given");
        return NULL;
    }
    loader_uri_to_path(fmuResourceLocation, resources, sizeof resources);
    if (!loader_ensure_python(resources, err, sizeof err)) {
        char msg[8300];
        snprintf(msg, sizeof msg, "seatmodel FMU loader: %s", err);
        pre_log(functions, instanceName, msg);
        return NULL;
    }
    if (!read_module_name(resources, modname, sizeof modname)) {
        snprintf(err, sizeof err, "cannot read the slave module name from %s/slavemodule.txt",
                 resources);
        pre_log(functions, instanceName, err);
        return NULL;
    }
    if (py._Py_IsFinalizing()) {
        pre_log(functions, instanceName, "fmi2Instantiate: the Python interpreter is "
                "shutting down");
        return NULL;
    }
    Inst *w = (Inst *)calloc(1, sizeof(Inst));
    if (!w) return NULL;
    w->magic = INST_MAGIC;
    snprintf(w->name, sizeof w->name, "%s", instanceName ? instanceName : "");
    w->logger = functions->logger;
    w->env = functions->componentEnvironment;
    w->debug = loggingOn ? 1 : 0;

    PyGILState_STATE gil = py.PyGILState_Ensure();
    PyObject *path_item = NULL, *mod = NULL, *modname_obj = NULL;
    int ok = 0;
    if (!names_init()) {
        report_exception(w, "fmi2Instantiate (bridge set-up)");
        goto done;
    }
    /* resources/ first on sys.path, once */
    PyObject *sys_path = py.PySys_GetObject("path"); /* borrowed */
    path_item = py.PyUnicode_DecodeFSDefault(resources);
    if (!sys_path || !PyList_Check(sys_path) || !path_item) {
        if (py.PyErr_Occurred()) report_exception(w, "fmi2Instantiate (sys.path)");
        else inst_logf(w, fmi2Error, "fmi2Instantiate: sys.path is not a list");
        goto done;
    }
    int has = py.PySequence_Contains(sys_path, path_item);
    if (has < 0 || (has == 0 && py.PyList_Insert(sys_path, 0, path_item) != 0)) {
        report_exception(w, "fmi2Instantiate (sys.path)");
        goto done;
    }
    mod = py.PyImport_ImportModule(modname);
    if (!mod) {
        snprintf(err, sizeof err, "fmi2Instantiate: importing the slave module '%s' from %s",
                 modname, resources);
        report_exception(w, err);
        goto done;
    }
    modname_obj = py.PyUnicode_FromString(modname);
    if (!modname_obj) {
        report_exception(w, "fmi2Instantiate");
        goto done;
    }
    w->cls = find_slave_class(mod, modname_obj, err, sizeof err, w);
    if (!w->cls) {
        inst_logf(w, fmi2Error, "fmi2Instantiate: %s in %s/%s.py", err, resources, modname);
        goto done;
    }
    w->kwargs = py.PyDict_New();
    if (!w->kwargs) {
        report_exception(w, "fmi2Instantiate");
        goto done;
    }
    PyObject *v_name = py.PyUnicode_FromString(w->name);
    PyObject *v_visible = py.PyBool_FromLong(visible ? 1 : 0);
    int bad = !v_name || !v_visible ||
              py.PyDict_SetItemString(w->kwargs, "instance_name", v_name) != 0 ||
              py.PyDict_SetItemString(w->kwargs, "resources", path_item) != 0 ||
              py.PyDict_SetItemString(w->kwargs, "visible", v_visible) != 0;
    DECREF(v_name); /* the dict holds its own references */
    DECREF(v_visible);
    if (bad) {
        report_exception(w, "fmi2Instantiate");
        goto done;
    }
    w->slave = py.PyObject_Call(w->cls, N.empty_tuple, w->kwargs);
    if (!w->slave) {
        snprintf(err, sizeof err, "fmi2Instantiate: creating %s(instance_name=%s)",
                 ((PyTypeObject *)w->cls)->tp_name, w->name);
        report_exception(w, err);
        goto done;
    }
    /* Messages of __init__: delivered now when debug logging is on or one of them is a
       warning or worse; otherwise (fmi2OK messages only) they stay queued for the next
       call, so a host that enables debug logging right after fmi2Instantiate (ecos with
       --debugLogging) still sees them. */
    if (w->debug || queue_worst(w) >= fmi2Warning) drain(w);
    ok = w->worst < fmi2Error;
    if (!ok) inst_logf(w, fmi2Error, "fmi2Instantiate: the slave logged an error while it "
                       "was created");
done:
    DECREF(modname_obj);
    DECREF(mod);
    DECREF(path_item);
    if (!ok) {
        DECREF(w->slave);
        DECREF(w->kwargs);
        DECREF(w->cls);
    }
    py.PyGILState_Release(gil);
    if (!ok) {
        inst_free_c(w);
        return NULL;
    }
    return w;
}

EXPORT void fmi2FreeInstance(fmi2Component c)
{
    Inst *w = inst_of(c);
    if (!w) return;
    if (!py._Py_IsFinalizing()) { /* during interpreter shutdown the objects are leaked */
        PyGILState_STATE gil = py.PyGILState_Ensure();
        drain(w);
        DECREF(w->strings);
        DECREF(w->slave);
        DECREF(w->kwargs);
        DECREF(w->cls);
        py.PyGILState_Release(gil);
    }
    inst_free_c(w);
}

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                      size_t nCategories, const fmi2String categories[])
{
    Inst *w = inst_of(c);
    if (!w) return fmi2Error;
    for (size_t i = 0; i < w->n_categories; ++i) free(w->categories[i]);
    free(w->categories);
    w->categories = NULL;
    w->n_categories = 0;
    w->debug = loggingOn ? 1 : 0;
    if (nCategories > 0 && categories) {
        w->categories = (char **)calloc(nCategories, sizeof(char *));
        if (!w->categories) return fmi2Error;
        for (size_t i = 0; i < nCategories; ++i)
            w->categories[i] = strdup(categories[i] ? categories[i] : "");
        w->n_categories = nCategories;
    }
    if (!w->debug || py._Py_IsFinalizing()) return fmi2OK;
    /* deliver what fmi2Instantiate left queued (see there) */
    PyGILState_STATE gil = py.PyGILState_Ensure();
    w->worst = fmi2OK;
    drain(w);
    py.PyGILState_Release(gil);
    return finish(w, fmi2OK);
}

/* ------------------------------------------------------------------ FMI: life cycle */
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                      fmi2Real tolerance, fmi2Real startTime,
                                      fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    ENTER("fmi2SetupExperiment")
    PyObject *a[3] = {py.PyFloat_FromDouble(startTime),
                      stopTimeDefined ? py.PyFloat_FromDouble(stopTime) : py.None,
                      toleranceDefined ? py.PyFloat_FromDouble(tolerance) : py.None};
    if (!stopTimeDefined) INCREF(py.None);
    if (!toleranceDefined) INCREF(py.None);
    if (!a[0] || !a[1] || !a[2]) {
        report_exception(w, where_);
        st_ = fmi2Error;
    } else if (!call_void(w, N.setup_experiment, a, 3, where_)) {
        st_ = fmi2Error;
    }
    for (int i = 0; i < 3; ++i) DECREF(a[i]);
    LEAVE
}

static fmi2Status simple_call(fmi2Component c, PyObject *const *name, const char *where)
{
    ENTER(where)
    if (!call_void(w, *name, NULL, 0, where_)) st_ = fmi2Error;
    LEAVE
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    return simple_call(c, &N.enter_initialization_mode, "fmi2EnterInitializationMode");
}
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    return simple_call(c, &N.exit_initialization_mode, "fmi2ExitInitializationMode");
}
EXPORT fmi2Status fmi2Terminate(fmi2Component c)
{
    return simple_call(c, &N.terminate, "fmi2Terminate");
}

EXPORT fmi2Status fmi2Reset(fmi2Component c)
{
    ENTER("fmi2Reset")
    PyObject *fresh = py.PyObject_Call(w->cls, N.empty_tuple, w->kwargs);
    if (!fresh) {
        report_exception(w, "fmi2Reset (creating a new slave object; the old one is kept)");
        st_ = fmi2Error;
    } else {
        drain(w); /* anything left in the old object's queue */
        PyObject *old = w->slave;
        w->slave = fresh; /* owned */
        DECREF(old);
    }
    LEAVE
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                             fmi2Real communicationStepSize,
                             fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    ENTER("fmi2DoStep")
    PyObject *a[2] = {py.PyFloat_FromDouble(currentCommunicationPoint),
                      py.PyFloat_FromDouble(communicationStepSize)};
    PyObject *r = (a[0] && a[1]) ? call(w->slave, N.do_step, a, 2) : NULL;
    if (!r) {
        report_exception(w, where_);
        st_ = fmi2Error;
    } else {
        int t = py.PyObject_IsTrue(r);
        if (t < 0) {
            report_exception(w, "fmi2DoStep (truth value of do_step's result)");
            st_ = fmi2Error;
        } else if (t == 0) {
            st_ = fmi2Discard; /* do_step returned False */
        }
        DECREF(r);
    }
    DECREF(a[0]);
    DECREF(a[1]);
    LEAVE
}

/* ------------------------------------------------------------------ FMI: values */
#define CHECK_ARRAYS(ptr)                                                                  \
    if (nvr == 0) return inst_of(c) ? fmi2OK : fmi2Error;                                  \
    if (!vr || !(ptr)) {                                                                   \
        Inst *w0 = inst_of(c);                                                             \
        if (w0) inst_logf(w0, fmi2Error, "%s: NULL value reference or value array", fn);   \
        return fmi2Error;                                                                  \
    }

/* slave.<getter>(vrs) as a fast sequence of exactly nvr items (new reference) or NULL. */
static PyObject *get_values(Inst *w, PyObject *getter, const fmi2ValueReference vr[],
                            size_t nvr, const char *fn)
{
    PyObject *vrs = vr_list(vr, nvr);
    PyObject *r = vrs ? call(w->slave, getter, &vrs, 1) : NULL;
    DECREF(vrs);
    if (!r) {
        report_exception(w, fn);
        return NULL;
    }
    PyObject *seq = py.PySequence_Fast(r, "the slave's getter must return a sequence");
    DECREF(r);
    if (!seq) {
        report_exception(w, fn);
        return NULL;
    }
    if ((size_t)PySequence_Fast_GET_SIZE(seq) != nvr) {
        inst_logf(w, fmi2Error, "%s: the slave returned %zd values for %zu value references",
                  fn, PySequence_Fast_GET_SIZE(seq), nvr);
        DECREF(seq);
        return NULL;
    }
    return seq;
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                              fmi2Real value[])
{
    const char *fn = "fmi2GetReal";
    CHECK_ARRAYS(value)
    ENTER(fn)
    PyObject *seq = get_values(w, N.get_real, vr, nvr, fn);
    if (!seq) {
        st_ = fmi2Error;
    } else {
        PyObject **items = PySequence_Fast_ITEMS(seq); /* borrowed */
        for (size_t i = 0; i < nvr; ++i) {
            double d = py.PyFloat_AsDouble(items[i]);
            if (d == -1.0 && py.PyErr_Occurred()) {
                report_exception(w, "fmi2GetReal (value is not a float)");
                st_ = fmi2Error;
                break;
            }
            value[i] = d;
        }
        DECREF(seq);
    }
    LEAVE
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 fmi2Integer value[])
{
    const char *fn = "fmi2GetInteger";
    CHECK_ARRAYS(value)
    ENTER(fn)
    PyObject *seq = get_values(w, N.get_integer, vr, nvr, fn);
    if (!seq) {
        st_ = fmi2Error;
    } else {
        PyObject **items = PySequence_Fast_ITEMS(seq);
        for (size_t i = 0; i < nvr; ++i) {
            long k = py.PyLong_AsLong(items[i]);
            if (k == -1 && py.PyErr_Occurred()) {
                report_exception(w, "fmi2GetInteger (value is not an int)");
                st_ = fmi2Error;
                break;
            }
            if (k < INT_MIN || k > INT_MAX) {
                inst_logf(w, fmi2Error, "fmi2GetInteger: value %ld of vr %u does not fit "
                          "fmi2Integer", k, vr[i]);
                st_ = fmi2Error;
                break;
            }
            value[i] = (fmi2Integer)k;
        }
        DECREF(seq);
    }
    LEAVE
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 fmi2Boolean value[])
{
    const char *fn = "fmi2GetBoolean";
    CHECK_ARRAYS(value)
    ENTER(fn)
    PyObject *seq = get_values(w, N.get_boolean, vr, nvr, fn);
    if (!seq) {
        st_ = fmi2Error;
    } else {
        PyObject **items = PySequence_Fast_ITEMS(seq);
        for (size_t i = 0; i < nvr; ++i) {
            int t = py.PyObject_IsTrue(items[i]);
            if (t < 0) {
                report_exception(w, fn);
                st_ = fmi2Error;
                break;
            }
            value[i] = t ? fmi2True : fmi2False;
        }
        DECREF(seq);
    }
    LEAVE
}

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                fmi2String value[])
{
    const char *fn = "fmi2GetString";
    CHECK_ARRAYS(value)
    ENTER(fn)
    PyObject *seq = get_values(w, N.get_string, vr, nvr, fn);
    if (!seq) {
        st_ = fmi2Error;
    } else {
        PyObject **items = PySequence_Fast_ITEMS(seq);
        for (size_t i = 0; i < nvr; ++i) {
            const char *s = PyUnicode_Check(items[i])
                                ? py.PyUnicode_AsUTF8AndSize(items[i], NULL) : NULL;
            if (!s) {
                if (py.PyErr_Occurred()) report_exception(w, fn);
                else inst_logf(w, fmi2Error, "%s: value of vr %u is not a str", fn, vr[i]);
                st_ = fmi2Error;
                break;
            }
            value[i] = s; /* valid while w->strings holds seq (until the next call) */
        }
        DECREF(w->strings);
        w->strings = seq; /* owned */
    }
    LEAVE
}

/* slave.<setter>(vrs, values) with values made by make(i) (new references). */
#define SET_VALUES(setter, MAKE)                                                           \
    PyObject *vrs = vr_list(vr, nvr);                                                      \
    PyObject *vals = vrs ? py.PyList_New((Py_ssize_t)nvr) : NULL;                          \
    int ok_ = vals != NULL;                                                                \
    for (size_t i = 0; ok_ && i < nvr; ++i) {                                              \
        PyObject *o = MAKE;                                                                \
        if (!o) ok_ = 0;                                                                   \
        else PyList_SET_ITEM(vals, (Py_ssize_t)i, o); /* steals o */                        \
    }                                                                                      \
    if (!ok_) {                                                                            \
        report_exception(w, fn);                                                           \
        st_ = fmi2Error;                                                                   \
    } else {                                                                               \
        PyObject *a[2] = {vrs, vals};                                                      \
        if (!call_void(w, setter, a, 2, fn)) st_ = fmi2Error;                              \
    }                                                                                      \
    DECREF(vals); /* a partly filled list holds NULL items: list_dealloc skips them */    \
    DECREF(vrs);

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                              const fmi2Real value[])
{
    const char *fn = "fmi2SetReal";
    CHECK_ARRAYS(value)
    ENTER(fn)
    SET_VALUES(N.set_real, py.PyFloat_FromDouble(value[i]))
    LEAVE
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 const fmi2Integer value[])
{
    const char *fn = "fmi2SetInteger";
    CHECK_ARRAYS(value)
    ENTER(fn)
    SET_VALUES(N.set_integer, py.PyLong_FromLong(value[i]))
    LEAVE
}

EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                 const fmi2Boolean value[])
{
    const char *fn = "fmi2SetBoolean";
    CHECK_ARRAYS(value)
    ENTER(fn)
    SET_VALUES(N.set_boolean, py.PyBool_FromLong(value[i] ? 1 : 0))
    LEAVE
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                const fmi2String value[])
{
    const char *fn = "fmi2SetString";
    CHECK_ARRAYS(value)
    ENTER(fn)
    SET_VALUES(N.set_string, py.PyUnicode_FromString(value[i] ? value[i] : ""))
    LEAVE
}

/* ------------------------------------------------------------------ FMI: FMU state */
static State *state_of(fmi2FMUstate s)
{
    State *p = (State *)s;
    return (p && p->magic == STATE_MAGIC) ? p : NULL;
}

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    ENTER("fmi2GetFMUstate")
    PyObject *obj = NULL;
    if (!state) {
        inst_logf(w, fmi2Error, "fmi2GetFMUstate: NULL state pointer");
        st_ = fmi2Error;
    } else if (!(obj = call(w->slave, N.get_fmu_state, NULL, 0))) {
        report_exception(w, where_);
        st_ = fmi2Error;
    } else {
        drain(w);
        if (w->worst >= fmi2Error) { /* the slave reported failure: no state */
            DECREF(obj);
        } else {
            /* a non-NULL *state is a state returned earlier: updated in place */
            State *p = *state ? state_of(*state) : NULL;
            if (*state && !p) {
                inst_logf(w, fmi2Error, "fmi2GetFMUstate: *FMUstate is neither NULL nor a "
                          "state of this FMU");
                DECREF(obj);
                st_ = fmi2Error;
            } else {
                if (!p) p = (State *)calloc(1, sizeof(State));
                if (!p) {
                    DECREF(obj);
                    inst_logf(w, fmi2Error, "fmi2GetFMUstate: out of memory");
                    st_ = fmi2Error;
                } else {
                    DECREF(p->obj);
                    DECREF(p->ser);
                    p->magic = STATE_MAGIC;
                    p->obj = obj; /* owned */
                    p->ser = NULL;
                    *state = p;
                }
            }
        }
    }
    LEAVE
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    ENTER("fmi2SetFMUstate")
    State *p = state_of(state);
    if (!p) {
        inst_logf(w, fmi2Error, "fmi2SetFMUstate: not a state of this FMU");
        st_ = fmi2Error;
    } else if (!call_void(w, N.set_fmu_state, &p->obj, 1, where_)) {
        st_ = fmi2Error;
    }
    LEAVE
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    if (!state || !*state) return inst_of(c) ? fmi2OK : fmi2Error;
    ENTER("fmi2FreeFMUstate")
    State *p = state_of(*state);
    if (!p) {
        inst_logf(w, fmi2Error, "fmi2FreeFMUstate: not a state of this FMU");
        st_ = fmi2Error;
    } else {
        DECREF(p->obj);
        DECREF(p->ser);
        p->magic = 0;
        free(p);
        *state = NULL;
    }
    LEAVE
}

/* p->ser = cls._fmu_state_to_bytes(p->obj) if not yet computed; 0 (logged) on failure. */
static int serialized(Inst *w, State *p, const char *fn)
{
    if (p->ser) return 1;
    PyObject *b = call(w->cls, N.fmu_state_to_bytes, &p->obj, 1);
    if (!b) {
        report_exception(w, fn);
        return 0;
    }
    if (!PyBytes_Check(b)) {
        DECREF(b);
        inst_logf(w, fmi2Error, "%s: _fmu_state_to_bytes did not return bytes", fn);
        return 0;
    }
    p->ser = b; /* owned */
    return 1;
}

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    ENTER("fmi2SerializedFMUstateSize")
    State *p = state_of(state);
    if (!p || !size) {
        inst_logf(w, fmi2Error, "%s: not a state of this FMU or NULL size", where_);
        st_ = fmi2Error;
    } else if (!serialized(w, p, where_)) {
        st_ = fmi2Error;
    } else {
        *size = (size_t)PyBytes_GET_SIZE(p->ser);
    }
    LEAVE
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state,
                                        fmi2Byte serializedState[], size_t size)
{
    ENTER("fmi2SerializeFMUstate")
    State *p = state_of(state);
    if (!p || !serializedState) {
        inst_logf(w, fmi2Error, "%s: not a state of this FMU or NULL buffer", where_);
        st_ = fmi2Error;
    } else if (!serialized(w, p, where_)) {
        st_ = fmi2Error;
    } else if ((size_t)PyBytes_GET_SIZE(p->ser) > size) {
        inst_logf(w, fmi2Error, "%s: buffer of %zu bytes, the state needs %zd", where_, size,
                  PyBytes_GET_SIZE(p->ser));
        st_ = fmi2Error;
    } else {
        memcpy(serializedState, PyBytes_AS_STRING(p->ser), (size_t)PyBytes_GET_SIZE(p->ser));
    }
    LEAVE
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                          size_t size, fmi2FMUstate *state)
{
    ENTER("fmi2DeSerializeFMUstate")
    PyObject *b = NULL, *obj = NULL;
    if (!state || (!serializedState && size)) {
        inst_logf(w, fmi2Error, "%s: NULL argument", where_);
        st_ = fmi2Error;
    } else if (!(b = py.PyBytes_FromStringAndSize(serializedState, (Py_ssize_t)size)) ||
               !(obj = call(w->cls, N.fmu_state_from_bytes, &b, 1))) {
        report_exception(w, where_);
        st_ = fmi2Error;
    } else {
        State *p = (State *)calloc(1, sizeof(State));
        if (!p) {
            DECREF(obj);
            inst_logf(w, fmi2Error, "%s: out of memory", where_);
            st_ = fmi2Error;
        } else {
            p->magic = STATE_MAGIC;
            p->obj = obj; /* owned */
            *state = p;
        }
    }
    DECREF(b);
    LEAVE
}

/* ------------------------------------------------------------------ FMI: not supported */
static fmi2Status refuse(fmi2Component c, fmi2Status s, const char *what)
{
    Inst *w = inst_of(c);
    if (!w) return fmi2Error;
    w->worst = fmi2OK;
    inst_logf(w, s, "%s is not supported by this FMU", what);
    return s;
}

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                               size_t nu, const fmi2ValueReference z[],
                                               size_t nz, const fmi2Real dv[], fmi2Real dz[])
{
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return refuse(c, fmi2Error, "fmi2GetDirectionalDerivative "
                  "(providesDirectionalDerivative=false)");
}
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                              size_t nvr, const fmi2Integer order[],
                                              const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return refuse(c, fmi2Error, "fmi2SetRealInputDerivatives (canInterpolateInputs=false)");
}
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                               size_t nvr, const fmi2Integer order[],
                                               fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return refuse(c, fmi2Error, "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder=0)");
}
EXPORT fmi2Status fmi2CancelStep(fmi2Component c)
{
    return refuse(c, fmi2Error, "fmi2CancelStep (fmi2DoStep is synchronous, never pending)");
}
/* Status queries: the standard lets a slave decline with fmi2Discard. */
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s; (void)value;
    return refuse(c, fmi2Discard, "fmi2GetStatus (fmi2DoStep is never pending)");
}
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    (void)s; (void)value;
    return refuse(c, fmi2Discard, "fmi2GetRealStatus");
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                       fmi2Integer *value)
{
    (void)s; (void)value;
    return refuse(c, fmi2Discard, "fmi2GetIntegerStatus");
}
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                       fmi2Boolean *value)
{
    if (inst_of(c) && s == fmi2Terminated && value) { /* the slave never asks to stop */
        *value = fmi2False;
        return fmi2OK;
    }
    return refuse(c, fmi2Discard, "fmi2GetBooleanStatus for this status kind");
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                      fmi2String *value)
{
    (void)s; (void)value;
    return refuse(c, fmi2Discard, "fmi2GetStringStatus");
}
