/* Plain C FMI 2.0 co-simulation host for an unzipped SeatedHuman FMU (no Python anywhere).
 *
 * usage: c_host [-i <instances>] <unzipped FMU dir> <model identifier> <n steps>
 *               <step size s> <input vr> <input value> <switch time s> <output vr>...
 *        c_host -b <unzipped FMU dir> <model identifier> <n steps> [<contact_model>]
 *
 * Run mode (the command line of fmu_src/native/test_host.c): the input is 0 for steps
 * starting before <switch time> and <input value> after. With -i N (default 1) N instances
 * live at the same time and are stepped in lockstep; instance k gets (k + 1) times the
 * input. Prints "t y1 y2 ..." lines (%.17g) of instance 0 after initialisation and after
 * every step ("I<k> t y1 ..." for instance k > 0), "LOG ..." for every message and
 * "STATUS <name> <code>" for every call that did not return fmi2OK. Exit code 0 when every
 * call returned fmi2OK, 2 when fmi2Instantiate failed, 3 on another failure.
 *
 * Bench mode (-b): fmi2DoStep of 1 ms (a 7 Hz sine of 1.5 m/s2 on seat.a_x) against bare
 * mj_step calls of the same compiled model (seatmodel_save_model) started from the same
 * state (the FMU state's mjSTATE_INTEGRATION), through the FMU's own libmujoco; blocks
 * of both interleaved, <n steps> of each in all. Prints microseconds per step.
 *
 * Build: gcc -O2 -Wall -I<fmpy>/c-code -o c_host c_host.c -ldl
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2FunctionTypes.h"

#define MAX_INST 8
#define MAX_OUT 64

typedef struct {
    void *lib;
    fmi2InstantiateTYPE *instantiate;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2DoStepTYPE *do_step;
    fmi2TerminateTYPE *terminate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SerializedFMUstateSizeTYPE *state_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2FreeFMUstateTYPE *free_state;
} Api;

static void *sym(void *lib, const char *name, int *ok)
{
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "missing %s\n", name);
        *ok = 0;
    }
    return p;
}

/* Load <dir>/binaries/linux64/<id>.so; fills the resources URI. */
static int load(Api *a, const char *dir, const char *id, char *uri, size_t n)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    snprintf(uri, n, "file://%s/resources", dir);
    a->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!a->lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 0;
    }
    int ok = 1;
    *(void **)&a->instantiate = sym(a->lib, "fmi2Instantiate", &ok);
    *(void **)&a->setup = sym(a->lib, "fmi2SetupExperiment", &ok);
    *(void **)&a->enter = sym(a->lib, "fmi2EnterInitializationMode", &ok);
    *(void **)&a->exit_init = sym(a->lib, "fmi2ExitInitializationMode", &ok);
    *(void **)&a->set_integer = sym(a->lib, "fmi2SetInteger", &ok);
    *(void **)&a->get_real = sym(a->lib, "fmi2GetReal", &ok);
    *(void **)&a->set_real = sym(a->lib, "fmi2SetReal", &ok);
    *(void **)&a->do_step = sym(a->lib, "fmi2DoStep", &ok);
    *(void **)&a->terminate = sym(a->lib, "fmi2Terminate", &ok);
    *(void **)&a->free_instance = sym(a->lib, "fmi2FreeInstance", &ok);
    *(void **)&a->get_state = sym(a->lib, "fmi2GetFMUstate", &ok);
    *(void **)&a->state_size = sym(a->lib, "fmi2SerializedFMUstateSize", &ok);
    *(void **)&a->serialize = sym(a->lib, "fmi2SerializeFMUstate", &ok);
    *(void **)&a->free_state = sym(a->lib, "fmi2FreeFMUstate", &ok);
    return ok;
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env;
    char buf[8192];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    printf("LOG %s %d %s: %s\n", name ? name : "", (int)status, category ? category : "", buf);
    fflush(stdout);
}

static int failed;

static void check(fmi2Status s, const char *label)
{
    if (s != fmi2OK) {
        printf("STATUS %s %d\n", label, (int)s);
        failed = 1;
    }
}

static void print_row(int j, double t, const double *y, size_t n)
{
    if (j) printf("I%d ", j);
    printf("%.17g", t);
    for (size_t i = 0; i < n; ++i) printf(" %.17g", y[i]);
    printf("\n");
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

/* ------------------------------------------------------------------ run mode */
static int run(int argc, char **argv, int ninst)
{
    const char *dir = argv[1], *id = argv[2];
    const int nsteps = atoi(argv[3]);
    const double h = atof(argv[4]);
    const fmi2ValueReference vr_in = (fmi2ValueReference)atoi(argv[5]);
    const double u = atof(argv[6]), t_switch = atof(argv[7]);
    size_t nout = (size_t)(argc - 8);
    fmi2ValueReference vr_out[MAX_OUT];
    double y[MAX_OUT];
    if (nout > MAX_OUT) nout = MAX_OUT;
    for (size_t i = 0; i < nout; ++i) vr_out[i] = (fmi2ValueReference)atoi(argv[8 + i]);
    char uri[4200];
    Api fmi;
    if (!load(&fmi, dir, id, uri, sizeof uri)) return 3;
    fmi2Component inst[MAX_INST];
    for (int j = 0; j < ninst; ++j) {
        char name[32];
        snprintf(name, sizeof name, j ? "host%d" : "host", j);
        inst[j] = fmi.instantiate(name, fmi2CoSimulation, "", uri, &CALLBACKS, fmi2False,
                                  fmi2False);
        if (!inst[j]) {
            printf("INSTANTIATE FAILED\n");
            for (int i = 0; i < j; ++i) fmi.free_instance(inst[i]);
            dlclose(fmi.lib);
            return 2;
        }
    }
    double t = 0.0;
    for (int j = 0; j < ninst; ++j) {
        check(fmi.setup(inst[j], fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup");
        check(fmi.enter(inst[j]), "enter");
        check(fmi.exit_init(inst[j]), "exit");
        check(fmi.get_real(inst[j], vr_out, nout, y), "getReal");
        print_row(j, t, y, nout);
    }
    for (int k = 0; k < nsteps; ++k) {
        for (int j = 0; j < ninst; ++j) {
            double val = (t >= t_switch - 1e-12) ? u * (j + 1) : 0.0;
            check(fmi.set_real(inst[j], &vr_in, 1, &val), "setReal");
            check(fmi.do_step(inst[j], t, h, fmi2True), "doStep");
            check(fmi.get_real(inst[j], vr_out, nout, y), "getReal");
            print_row(j, (k + 1) * h, y, nout);
        }
        t = (k + 1) * h;
    }
    for (int j = 0; j < ninst; ++j) {
        check(fmi.terminate(inst[j]), "terminate");
        fmi.free_instance(inst[j]);
    }
    dlclose(fmi.lib);
    fflush(stdout);
    return failed ? 3 : 0;
}

/* ------------------------------------------------------------------ bench mode */
static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The libmujoco functions of the bare loop (opaque model and data). */
typedef struct {
    void *(*load_model)(const char *, const void *);
    void *(*make_data)(const void *);
    int (*state_size)(const void *, int);
    void (*set_state)(const void *, void *, const double *, int);
    void (*step)(const void *, void *);
    void (*delete_data)(void *);
    void (*delete_model)(void *);
} Mj;

#define MJ_STATE_INTEGRATION 0x7fff /* mjSTATE_INTEGRATION (all 15 state bits, MuJoCo 4.0) */

static int load_mj(Mj *mj, const char *dir)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/binaries/linux64/libmujoco.so.4.0.1", dir);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) lib = dlopen("libmujoco.so.4.0.1", RTLD_NOW | RTLD_NOLOAD);
    if (!lib) {
        fprintf(stderr, "dlopen libmujoco: %s\n", dlerror());
        return 0;
    }
    int ok = 1;
    *(void **)&mj->load_model = sym(lib, "mj_loadModel", &ok);
    *(void **)&mj->make_data = sym(lib, "mj_makeData", &ok);
    *(void **)&mj->state_size = sym(lib, "mj_stateSize", &ok);
    *(void **)&mj->set_state = sym(lib, "mj_setState", &ok);
    *(void **)&mj->step = sym(lib, "mj_step", &ok);
    *(void **)&mj->delete_data = sym(lib, "mj_deleteData", &ok);
    *(void **)&mj->delete_model = sym(lib, "mj_deleteModel", &ok);
    return ok;
}

/* The mjSTATE_INTEGRATION of the instance from its serialized FMU state (layout of
 * fmi2_glue.c and seated_human.c: 64-byte header, start time, 6 inputs, 2 x 9 parameters,
 * model size, then int64 nstate, nu, nsensordata and the state). Caller frees. */
static double *integration_state(Api *fmi, fmi2Component c, int64_t *nstate)
{
    fmi2FMUstate s = NULL;
    size_t size = 0;
    if (fmi->get_state(c, &s) != fmi2OK || fmi->state_size(c, s, &size) != fmi2OK) return NULL;
    char *blob = malloc(size);
    double *x = NULL;
    if (blob && fmi->serialize(c, s, blob, size) == fmi2OK) {
        const size_t model = 8 + 7 * 8 + 8 * (1 + 6 + 2 * 9) + 8;
        memcpy(nstate, blob + model, sizeof *nstate);
        x = malloc(sizeof(double) * (size_t)*nstate);
        if (x) memcpy(x, blob + model + 24, sizeof(double) * (size_t)*nstate);
    }
    free(blob);
    fmi->free_state(c, &s);
    return x;
}

/* A bare model and data of the FMU's compiled model (seatmodel_save_model), set to the
 * instance's current mjSTATE_INTEGRATION through the FMU's own libmujoco. */
static int bare_model(const char *dir, Api *fmi, fmi2Component c, Mj *mj, void **m, void **d)
{
    int64_t nstate = 0;
    int (*save)(fmi2Component, const char *);
    *(void **)&save = dlsym(fmi->lib, "seatmodel_save_model");
    char path[] = "/tmp/c_host_bench_model.mjb";
    double *x = integration_state(fmi, c, &nstate);
    int ok = save && x && load_mj(mj, dir) && save(c, path) == 0;
    *m = ok ? mj->load_model(path, NULL) : NULL;
    *d = *m ? mj->make_data(*m) : NULL;
    remove(path);
    ok = *d && mj->state_size(*m, MJ_STATE_INTEGRATION) == nstate;
    if (ok) mj->set_state(*m, *d, x, MJ_STATE_INTEGRATION); /* ctrl included: input held */
    else fprintf(stderr, "bench: cannot rebuild the FMU's model and state\n");
    free(x);
    return ok;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Interleaved blocks of FMU steps and bare mj_step calls (the machine's load drifts);
 * prints the minimum and the median block time per step of each. */
static int bench(const char *dir, const char *id, int nsteps, int contact_model)
{
    enum { BLOCKS = 20 };
    char uri[4200];
    Api fmi;
    Mj mj;
    void *m = NULL, *d = NULL;
    memset(&mj, 0, sizeof mj);
    if (!load(&fmi, dir, id, uri, sizeof uri)) return 3;
    fmi2Component c = fmi.instantiate("bench", fmi2CoSimulation, "", uri, &CALLBACKS,
                                      fmi2False, fmi2False);
    if (!c) return 2;
    /* SeatedHuman's value references: contact_model, seat.a_x; pelvis.a_x, head.a_x,
       seat.F_z */
    const fmi2ValueReference vr_cm = 6, vr_in = 0, vr_out[3] = {15, 21, 74};
    double y[3], t = 0.0, fmu_us[BLOCKS], bare_us[BLOCKS];
    const double h = 0.001;
    const int per_block = nsteps / BLOCKS > 0 ? nsteps / BLOCKS : 1;
    check(fmi.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup");
    check(fmi.enter(c), "enter");
    check(fmi.set_integer(c, &vr_cm, 1, &contact_model), "setInteger");
    check(fmi.exit_init(c), "exit");
    long k = 0;
    for (int b = -1; b < BLOCKS; ++b) { /* block -1: warm-up */
        const double t0 = now_s();
        for (int i = 0; i < per_block; ++i, ++k) {
            double u = 1.5 * sin(2.0 * M_PI * 7.0 * (double)k * h);
            check(fmi.set_real(c, &vr_in, 1, &u), "setReal");
            check(fmi.do_step(c, t, h, fmi2True), "doStep");
            check(fmi.get_real(c, vr_out, 3, y), "getReal");
            t = (double)(k + 1) * h;
        }
        const double t1 = now_s();
        if (b < 0) {
            if (!bare_model(dir, &fmi, c, &mj, &m, &d)) return 3;
            continue;
        }
        for (int i = 0; i < per_block; ++i) mj.step(m, d);
        fmu_us[b] = 1e6 * (t1 - t0) / per_block;
        bare_us[b] = 1e6 * (now_s() - t1) / per_block;
    }
    qsort(fmu_us, BLOCKS, sizeof(double), cmp_double);
    qsort(bare_us, BLOCKS, sizeof(double), cmp_double);
    printf("BENCH contact_model %d: %d blocks of %d steps of 1 ms; us/step min (median): "
           "FMU setReal+doStep+getReal(3) %.2f (%.2f), bare mj_step %.2f (%.2f)\n",
           contact_model, BLOCKS, per_block, fmu_us[0], fmu_us[BLOCKS / 2], bare_us[0],
           bare_us[BLOCKS / 2]);
    mj.delete_data(d);
    mj.delete_model(m);
    fmi.terminate(c);
    fmi.free_instance(c);
    dlclose(fmi.lib);
    return failed ? 3 : 0;
}

int main(int argc, char **argv)
{
    if (argc >= 5 && strcmp(argv[1], "-b") == 0)
        return bench(argv[2], argv[3], atoi(argv[4]), argc > 5 ? atoi(argv[5]) : 2);
    int ninst = 1;
    if (argc > 2 && strcmp(argv[1], "-i") == 0) {
        ninst = atoi(argv[2]);
        argv += 2;
        argc -= 2;
    }
    if (argc < 9 || ninst < 1 || ninst > MAX_INST) {
        fprintf(stderr, "usage: c_host [-i 1..8] dir id nsteps h vr_in u t_switch vr_out...\n"
                        "       c_host -b dir id nsteps [contact_model]\n");
        return 1;
    }
    return run(argc, argv, ninst);
}
