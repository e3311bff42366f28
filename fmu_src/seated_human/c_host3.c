/* Plain C FMI 3.0 co-simulation host for an unzipped SeatedHuman FMU (no Python anywhere).
 * The same source builds for Linux (dlopen) and Windows (LoadLibraryW of the UTF-8 path);
 * it loads binaries/x86_64-linux/<id>.so or binaries/x86_64-windows/<id>.dll.
 *
 * usage: c_host3 <unzipped FMU dir> <model identifier> <n steps> <step size s>
 *                <contact_model> <input vr> <input value> <output vr>...
 *        c_host3 -s <unzipped FMU dir> <model identifier> <step size s>
 *                <inputs file> <input vr>[,<input vr>...] <parameter vr> <values> <output vr>...
 *
 * Run mode: instantiates with resourcePath <dir>/resources/, sets contact_model (Int64) in
 * initialization mode, then makes <n steps> fmi3DoStep calls with the input at <value>
 * (Float64). Prints "t y1 y2 ..." (%.17g) after initialisation and after every step.
 *
 * Sweep mode (-s), as c_host's (same arguments, same rows): one run per value of the Int64
 * (or Enumeration) parameter <parameter vr>, <values> comma-separated (e.g. the three
 * contact models: 1,2,3), one after the other in this process. Each run instantiates, sets
 * the parameter in initialization mode, then makes one fmi3DoStep of <step size> per line of
 * <inputs file> (one number per input on each line, the inputs held over that step). Prints
 * "RUN <value>" and then the rows of run mode.
 *
 * Both modes print "LOG <status> <message>" for every message and "STATUS <call> <code>" for
 * every call that did not return fmi3OK. Exit code 0 when every call returned fmi3OK, 2 when
 * the instantiation failed, 3 on another failure (1: usage).
 *
 * Build: gcc -O2 -Wall -I<fmpy>/c-code -o c_host3 c_host3.c -ldl
 *        x86_64-w64-mingw32-gcc -O2 -Wall -I<fmpy>/c-code -o c_host3.exe c_host3.c -lshell32
 *            -static-libgcc
 */
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1 /* mingw's correctly rounded printf and strtod */
#endif
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define PLATFORM "x86_64-windows"
#define SEP "\\"
#define EXT ".dll"
#else
#define PLATFORM "x86_64-linux"
#define SEP "/"
#define EXT ".so"
#endif

#include "fmi3FunctionTypes.h"
#include "c_host_common.h" /* lib_open, sym, put_num, put_row, parse_list, read_inputs, main */

#define MAX_OUT 128
#define MAX_IN 6
#define MAX_VALUES 16

static int failed = 0;

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                        fmi3String message)
{
    (void)env; (void)category;
    printf("LOG %d %s\n", (int)status, message);
}

static void check(const char *call, fmi3Status s)
{
    if (s == fmi3OK) return;
    printf("STATUS %s %d\n", call, (int)s);
    failed = 1;
}

/* ------------------------------------------------------------------ the FMU */
typedef struct {
    Lib lib;
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3SetInt64TYPE *set_int64;
    fmi3SetFloat64TYPE *set_float64;
    fmi3GetFloat64TYPE *get_float64;
    fmi3DoStepTYPE *do_step;
    fmi3TerminateTYPE *terminate;
    fmi3FreeInstanceTYPE *free_instance;
    char resources[4096];
} Api;

/* Load <dir>/binaries/<platform>/<id><ext>; 0: not loaded (or a function missing). */
static int load(Api *a, const char *dir, const char *id)
{
    char path[4096];
    snprintf(path, sizeof path, "%s" SEP "binaries" SEP PLATFORM SEP "%s" EXT, dir, id);
    snprintf(a->resources, sizeof a->resources, "%s" SEP "resources" SEP, dir);
    a->lib = lib_open(path);
    if (!a->lib) {
        fprintf(stderr, "cannot load %s\n", path);
        return 0;
    }
    int ok = 1;
    *(void **)&a->instantiate = sym(a->lib, "fmi3InstantiateCoSimulation", &ok);
    *(void **)&a->enter = sym(a->lib, "fmi3EnterInitializationMode", &ok);
    *(void **)&a->exit_init = sym(a->lib, "fmi3ExitInitializationMode", &ok);
    *(void **)&a->set_int64 = sym(a->lib, "fmi3SetInt64", &ok);
    *(void **)&a->set_float64 = sym(a->lib, "fmi3SetFloat64", &ok);
    *(void **)&a->get_float64 = sym(a->lib, "fmi3GetFloat64", &ok);
    *(void **)&a->do_step = sym(a->lib, "fmi3DoStep", &ok);
    *(void **)&a->terminate = sym(a->lib, "fmi3Terminate", &ok);
    *(void **)&a->free_instance = sym(a->lib, "fmi3FreeInstance", &ok);
    return ok;
}

static fmi3Instance instantiate(Api *a, const char *name)
{
    fmi3Instance c = a->instantiate(name, "", a->resources, fmi3False, fmi3False, fmi3False,
                                    fmi3False, NULL, 0, NULL, log_message, NULL);
    if (!c) printf("INSTANTIATE FAILED\n");
    return c;
}

/* Initialization mode with the Int64 parameter <vr_par> = <value>. */
static void initialize(Api *a, fmi3Instance c, fmi3ValueReference vr_par, fmi3Int64 value)
{
    check("fmi3EnterInitializationMode", a->enter(c, fmi3False, 0.0, 0.0, fmi3False, 0.0));
    check("fmi3SetInt64", a->set_int64(c, &vr_par, 1, &value, 1));
    check("fmi3ExitInitializationMode", a->exit_init(c));
}

static void step(Api *a, fmi3Instance c, double t, double h)
{
    fmi3Boolean event, stop, early;
    fmi3Float64 last;
    check("fmi3DoStep", a->do_step(c, t, h, fmi3True, &event, &stop, &early, &last));
}

/* "t y1 y2 ..." of the outputs now. */
static void print_row(Api *a, fmi3Instance c, double t, const fmi3ValueReference *vr,
                      size_t n)
{
    double y[MAX_OUT];
    check("fmi3GetFloat64", a->get_float64(c, vr, n, y, n));
    put_row(t, y, n);
}

static size_t output_vrs(int argc, char **argv, int first, fmi3ValueReference *vr)
{
    size_t n = 0;
    for (int i = first; i < argc && n < MAX_OUT; ++i)
        vr[n++] = (fmi3ValueReference)strtoul(argv[i], NULL, 10);
    return n;
}

static void finish(Api *a, fmi3Instance c)
{
    check("fmi3Terminate", a->terminate(c));
    a->free_instance(c);
}

/* ------------------------------------------------------------------ run mode */
static int run(int argc, char **argv)
{
    const char *dir = argv[1], *id = argv[2];
    const int n = atoi(argv[3]);
    const double h = num(argv[4]), u = num(argv[7]);
    const fmi3Int64 cm = atoll(argv[5]);
    const fmi3ValueReference vr_cm = 6; /* contact_model */
    const fmi3ValueReference vr_in = (fmi3ValueReference)strtoul(argv[6], NULL, 10);
    fmi3ValueReference outs[MAX_OUT];
    const size_t n_out = output_vrs(argc, argv, 8, outs);
    Api a;
    if (!load(&a, dir, id)) return a.lib ? 3 : 2;
    fmi3Instance c = instantiate(&a, "host3");
    if (!c) return 2;
    initialize(&a, c, vr_cm, cm);
    double t = 0.0;
    print_row(&a, c, t, outs, n_out);
    for (int k = 0; k < n; ++k) {
        check("fmi3SetFloat64", a.set_float64(c, &vr_in, 1, &u, 1));
        step(&a, c, t, h);
        t += h;
        print_row(&a, c, t, outs, n_out);
    }
    finish(&a, c);
    lib_close(a.lib);
    fflush(stdout);
    return failed ? 3 : 0;
}

/* ------------------------------------------------------------------ sweep mode */
static int sweep(int argc, char **argv)
{
    const char *dir = argv[1], *id = argv[2];
    const double h = num(argv[3]);
    long long list[MAX_VALUES];
    fmi3ValueReference vr_in[MAX_IN];
    const size_t n_in = (size_t)parse_list(argv[5], list, MAX_IN); /* the input vrs */
    for (size_t i = 0; i < n_in; ++i) vr_in[i] = (fmi3ValueReference)list[i];
    const fmi3ValueReference vr_par = (fmi3ValueReference)strtoul(argv[6], NULL, 10);
    fmi3Int64 values[MAX_VALUES];
    const int nval = parse_list(argv[7], list, MAX_VALUES);
    for (int i = 0; i < nval; ++i) values[i] = (fmi3Int64)list[i];
    fmi3ValueReference outs[MAX_OUT];
    const size_t n_out = output_vrs(argc, argv, 8, outs);
    int n_numbers = 0;
    double *u = read_inputs(argv[4], &n_numbers);
    const int nsteps = n_numbers / (int)n_in; /* a line per step: one number per input */
    Api a;
    if (!u || !load(&a, dir, id)) return 3;
    for (int r = 0; r < nval; ++r) {
        fmi3Instance c = instantiate(&a, "sweep");
        if (!c) return 2;
        printf("RUN %lld\n", (long long)values[r]);
        initialize(&a, c, vr_par, values[r]);
        print_row(&a, c, 0.0, outs, n_out);
        for (int k = 0; k < nsteps; ++k) {
            check("fmi3SetFloat64", a.set_float64(c, vr_in, n_in, &u[k * n_in], n_in));
            step(&a, c, k * h, h);
            print_row(&a, c, (k + 1) * h, outs, n_out);
        }
        finish(&a, c);
    }
    free(u);
    lib_close(a.lib);
    fflush(stdout);
    return failed ? 3 : 0;
}

/* ------------------------------------------------------------------ main */
static int host_main(int argc, char **argv)
{
    if (argc >= 2 && strcmp(argv[1], "-s") == 0 && argc >= 10)
        return sweep(argc - 1, argv + 1);
    if (argc < 9 || strcmp(argv[1], "-s") == 0) {
        fprintf(stderr, "usage: c_host3 dir id n h contact_model vr_in value vr_out...\n"
                        "       c_host3 -s dir id h inputs_file vr_in[,..] vr_par v1,v2,.. "
                        "vr_out...\n");
        return 1;
    }
    return run(argc, argv);
}
