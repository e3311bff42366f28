/* Plain C FMI 2.0 co-simulation host for an unzipped SeatedHuman FMU (no Python anywhere).
 * The same source builds for Linux (dlopen) and Windows (LoadLibraryW); it loads
 * binaries/linux64/<id>.so or binaries/win64/<id>.dll.
 *
 * usage: c_host [-L <locale>] [-i <instances>] <unzipped FMU dir> <model identifier>
 *               <n steps> <step size s> <input vr> <input value> <switch time s> <output vr>...
 *        c_host [-L <locale>] -s <unzipped FMU dir> <model identifier> <step size s>
 *               <inputs file> <input vr>[,<input vr>...] <parameter vr> <values> <output vr>...
 *        c_host [-L <locale>] -e <unzipped FMU dir> <model identifier> <input vr> <value>
 *        c_host [-L <locale>] -x <unzipped FMU dir> <model identifier> <vr>=<value>...
 *
 * -L: setlocale(LC_ALL, <locale>) in the host first (prints "LOCALE <name or (failed)>
 * <decimal point>"); the host prints its numbers with '.' in any case, the FMU must give
 * the same numbers whatever the locale.
 *
 * Run mode (also for the bridge's Python FMUs in tests/fmu): the input is 0 for steps
 * starting before <switch time> and <input value> after. With -i N (default 1) N instances
 * live at the same time and are stepped in lockstep; instance k gets (k + 1) times the
 * input. Prints "t y1 y2 ..." lines (%.17g) of instance 0 after initialisation and after
 * every step ("I<k> t y1 ..." for instance k > 0), "LOG ..." for every message and
 * "STATUS <name> <code>" for every call that did not return fmi2OK. Exit code 0 when every
 * call returned fmi2OK, 2 when fmi2Instantiate failed, 3 on another failure.
 *
 * Sweep mode (-s): one run per value of the Integer (or Enumeration) parameter <parameter
 * vr>, <values> comma-separated (e.g. the three contact models: 1,2,3), one after the other
 * in this process. Each run instantiates, sets the parameter in initialization mode, then
 * makes one fmi2DoStep of <step size> per line of <inputs file> (one number per input on
 * each line, the inputs held over that step). Prints "RUN <value>" and then the rows of run mode.
 *
 * Error mode (-e): the error paths a host meets, each call reported as "STATUS <name>
 * <code>" (fmi2OK included): <input vr> set to <value> (e.g. out of range: fmi2Error with
 * its message, the old value kept, "VALUE <x>" read back), a step, the MuJoCo error of the
 * test hook seatmodel_provoke_mujoco_error (fmi2Error, then fmi2DoStep refused), fmi2Reset
 * and 10 steps again, a second instance with 10 steps; then "SURVIVED". Exit code 0 if the
 * process got there.
 *
 * Model mode (-x): "<vr>=<value>" pairs set Real parameters (Integer ones if the value has
 * no '.', 'e' or 'n') in initialization mode; prints the MJCF text the instance's model was
 * compiled from (seatmodel_model_xml) between "XML" and "END".
 *
 * Build: gcc -O2 -Wall -I<fmpy>/c-code -o c_host c_host.c -ldl -lm
 *        x86_64-w64-mingw32-gcc -O2 -Wall -I<fmpy>/c-code -o c_host.exe c_host.c -lshell32
 *            -static-libgcc
 */
#define _GNU_SOURCE
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1 /* mingw's correctly rounded printf and strtod */
#endif
#include <locale.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#endif

#include "fmi2FunctionTypes.h"
#include "c_host_common.h" /* lib_open, sym, put_num, put_row, parse_list, read_inputs, main */

#define MAX_INST 8
#define MAX_OUT 128
#define MAX_VALUES 16

static int usage(void);

/* ------------------------------------------------------------------ platform */
#ifdef _WIN32
#define PLATFORM "win64"
#define SEP "\\"
#define LIB_SUFFIX ".dll"
#else
#define PLATFORM "linux64"
#define SEP "/"
#define LIB_SUFFIX ".so"
#endif

/* ------------------------------------------------------------------ the FMU */
typedef struct {
    Lib lib;
    fmi2InstantiateTYPE *instantiate;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2DoStepTYPE *do_step;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2FreeInstanceTYPE *free_instance;
} Api;

/* file:// URI of a path: '\' as '/', bytes other than unreserved ones and '/' ':'
 * percent-encoded (UTF-8), "file:///C:/..." for a drive path. */
static void file_uri(const char *path, char *uri, size_t n)
{
    static const char hex[] = "0123456789ABCDEF";
    size_t k = (size_t)snprintf(uri, n, "file://%s", path[0] == '/' ? "" : "/");
    for (const unsigned char *p = (const unsigned char *)path; *p && k + 4 < n; ++p) {
        const unsigned char c = *p == '\\' ? '/' : *p;
        if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
            strchr("-._~/:", c)) {
            uri[k++] = (char)c;
        } else {
            uri[k++] = '%';
            uri[k++] = hex[c >> 4];
            uri[k++] = hex[c & 15];
        }
    }
    uri[k] = 0;
}

/* Load <dir>/binaries/<platform>/<id><suffix>; fills the resources URI. */
static int load(Api *a, const char *dir, const char *id, char *uri, size_t n)
{
    char path[8192], resources[8192], absolute[4096];
    /* fmuResourceLocation must be an absolute file:// URI, also for a relative dir */
#ifdef _WIN32
    if (_fullpath(absolute, dir, sizeof absolute)) dir = absolute;
#else
    if (realpath(dir, absolute)) dir = absolute;
#endif
    snprintf(path, sizeof path, "%s" SEP "binaries" SEP PLATFORM SEP "%s" LIB_SUFFIX, dir, id);
    snprintf(resources, sizeof resources, "%s" SEP "resources", dir);
    file_uri(resources, uri, n);
    a->lib = lib_open(path);
    if (!a->lib) return 0;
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
    *(void **)&a->reset = sym(a->lib, "fmi2Reset", &ok);
    *(void **)&a->free_instance = sym(a->lib, "fmi2FreeInstance", &ok);
    return ok;
}

/* ------------------------------------------------------------------ output */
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
static int report_all; /* error mode: report fmi2OK too */

static void check(fmi2Status s, const char *label)
{
    if (s != fmi2OK || report_all) printf("STATUS %s %d\n", label, (int)s);
    if (s != fmi2OK) failed = 1;
}

static void print_row(int j, double t, const double *y, size_t n)
{
    if (j) printf("I%d ", j);
    put_row(t, y, n);
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static size_t output_vrs(int argc, char **argv, int first, fmi2ValueReference *vr)
{
    size_t n = argc > first ? (size_t)(argc - first) : 0;
    if (n > MAX_OUT) n = MAX_OUT;
    for (size_t i = 0; i < n; ++i) vr[i] = (fmi2ValueReference)atoi(argv[first + (int)i]);
    return n;
}

/* ------------------------------------------------------------------ run mode */
static int run(int argc, char **argv, int ninst)
{
    const char *dir = argv[1], *id = argv[2];
    const int nsteps = atoi(argv[3]);
    const double h = num(argv[4]);
    const fmi2ValueReference vr_in = (fmi2ValueReference)atoi(argv[5]);
    const double u = num(argv[6]), t_switch = num(argv[7]);
    fmi2ValueReference vr_out[MAX_OUT];
    double y[MAX_OUT];
    const size_t nout = output_vrs(argc, argv, 8, vr_out);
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
            lib_close(fmi.lib);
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
    lib_close(fmi.lib);
    fflush(stdout);
    return failed ? 3 : 0;
}

/* ------------------------------------------------------------------ sweep mode */
static int sweep(int argc, char **argv)
{
    if (argc < 9) return 1;
    const char *dir = argv[1], *id = argv[2];
    const double h = num(argv[3]);
    long long list[MAX_VALUES];
    fmi2ValueReference vr_in[6];
    const int n_in = parse_list(argv[5], list, 6); /* the input value references */
    for (int i = 0; i < n_in; ++i) vr_in[i] = (fmi2ValueReference)list[i];
    const fmi2ValueReference vr_par = (fmi2ValueReference)atoi(argv[6]);
    int values[MAX_VALUES];
    const int nval = parse_list(argv[7], list, MAX_VALUES);
    for (int i = 0; i < nval; ++i) values[i] = (int)list[i];
    fmi2ValueReference vr_out[MAX_OUT];
    double y[MAX_OUT];
    const size_t nout = output_vrs(argc, argv, 8, vr_out);
    int n_numbers = 0;
    double *u = read_inputs(argv[4], &n_numbers);
    const int nsteps = n_numbers / n_in; /* a line per step: one number per input */
    char uri[4200];
    Api fmi;
    if (!u || !load(&fmi, dir, id, uri, sizeof uri)) return 3;
    for (int r = 0; r < nval; ++r) {
        fmi2Component c = fmi.instantiate("sweep", fmi2CoSimulation, "", uri, &CALLBACKS,
                                          fmi2False, fmi2False);
        if (!c) {
            printf("INSTANTIATE FAILED\n");
            return 2;
        }
        printf("RUN %d\n", values[r]);
        check(fmi.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup");
        check(fmi.enter(c), "enter");
        check(fmi.set_integer(c, &vr_par, 1, &values[r]), "setInteger");
        check(fmi.exit_init(c), "exit");
        check(fmi.get_real(c, vr_out, nout, y), "getReal");
        print_row(0, 0.0, y, nout);
        for (int k = 0; k < nsteps; ++k) {
            check(fmi.set_real(c, vr_in, (size_t)n_in, &u[k * n_in]), "setReal");
            check(fmi.do_step(c, k * h, h, fmi2True), "doStep");
            check(fmi.get_real(c, vr_out, nout, y), "getReal");
            print_row(0, (k + 1) * h, y, nout);
        }
        check(fmi.terminate(c), "terminate");
        fmi.free_instance(c);
    }
    free(u);
    lib_close(fmi.lib);
    fflush(stdout);
    return failed ? 3 : 0;
}

/* ------------------------------------------------------------------ error mode */
static void steps(Api *fmi, fmi2Component c, int n, const char *label)
{
    const fmi2ValueReference vr_out = 15; /* pelvis.a_x */
    double y = NAN;
    int ok = 1;
    for (int k = 0; k < n; ++k) {
        ok &= fmi->do_step(c, k * 0.001, 0.001, fmi2True) == fmi2OK;
        ok &= fmi->get_real(c, &vr_out, 1, &y) == fmi2OK && isfinite(y);
    }
    printf("STEPS %s %d %s\n", label, n, ok ? "ok" : "failed");
}

/* Load the FMU, look up the native FMU's test hook ``hook`` into ``*fn`` and instantiate
 * ``name``: 0, or the mode's exit code (3: not loaded, 2: no instance or no hook). */
static int open_with_hook(Api *fmi, const char *dir, const char *id, const char *name,
                          const char *hook, void **fn, char *uri, size_t n, fmi2Component *c)
{
    if (!load(fmi, dir, id, uri, n)) return 3;
    *fn = lib_sym(fmi->lib, hook);
    *c = fmi->instantiate(name, fmi2CoSimulation, "", uri, &CALLBACKS, fmi2False, fmi2False);
    if (!*c || !*fn) {
        printf("INSTANTIATE FAILED\n");
        return 2;
    }
    return 0;
}

static int errors(int argc, char **argv)
{
    if (argc < 5) return 1;
    const char *dir = argv[1], *id = argv[2];
    const fmi2ValueReference vr_in = (fmi2ValueReference)atoi(argv[3]);
    const double value = num(argv[4]);
    char uri[4200];
    Api fmi;
    report_all = 1;
    int (*provoke)(fmi2Component);
    fmi2Component c;
    const int failed = open_with_hook(&fmi, dir, id, "errors", "seatmodel_provoke_mujoco_error",
                                      (void **)&provoke, uri, sizeof uri, &c);
    if (failed) return failed;
    check(fmi.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup");
    check(fmi.enter(c), "enter");
    check(fmi.exit_init(c), "exit");
    check(fmi.set_real(c, &vr_in, 1, &value), "setReal");
    double back = NAN;
    check(fmi.get_real(c, &vr_in, 1, &back), "getReal");
    printf("VALUE ");
    put_num(back);
    putchar('\n');
    check(fmi.do_step(c, 0.0, 0.001, fmi2True), "doStep");
    check((fmi2Status)provoke(c), "provoke");
    check(fmi.do_step(c, 0.001, 0.001, fmi2True), "doStepAfterError");
    check(fmi.reset(c), "reset");
    check(fmi.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup2");
    check(fmi.enter(c), "enter2");
    check(fmi.exit_init(c), "exit2");
    steps(&fmi, c, 10, "afterReset");
    fmi2Component c2 = fmi.instantiate("second", fmi2CoSimulation, "", uri, &CALLBACKS,
                                       fmi2False, fmi2False);
    if (c2) {
        check(fmi.setup(c2, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setupSecond");
        check(fmi.enter(c2), "enterSecond");
        check(fmi.exit_init(c2), "exitSecond");
        steps(&fmi, c2, 10, "second");
        fmi.free_instance(c2);
    } else {
        printf("INSTANTIATE FAILED second\n");
    }
    fmi.free_instance(c);
    lib_close(fmi.lib);
    printf("SURVIVED\n");
    fflush(stdout);
    return 0;
}

/* ------------------------------------------------------------------ model mode */
static int model_text(int argc, char **argv)
{
    const char *dir = argv[1], *id = argv[2];
    char uri[4200];
    Api fmi;
    const char *(*xml)(fmi2Component);
    fmi2Component c;
    const int failed = open_with_hook(&fmi, dir, id, "model", "seatmodel_model_xml",
                                      (void **)&xml, uri, sizeof uri, &c);
    if (failed) return failed;
    check(fmi.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup");
    check(fmi.enter(c), "enter");
    for (int i = 3; i < argc; ++i) {
        const char *eq = strchr(argv[i], '=');
        if (!eq) return usage();
        const fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[i]);
        if (strpbrk(eq + 1, ".eEnN")) {
            const double x = num(eq + 1);
            check(fmi.set_real(c, &vr, 1, &x), "setReal");
        } else {
            const int k = atoi(eq + 1);
            check(fmi.set_integer(c, &vr, 1, &k), "setInteger");
        }
    }
    check(fmi.exit_init(c), "exit");
    const char *text = xml(c);
    printf("XML\n%s\nEND\n", text ? text : "(none)"); /* the text has no final newline */
    fmi.free_instance(c);
    lib_close(fmi.lib);
    fflush(stdout);
    return failed ? 3 : 0;
}

/* ------------------------------------------------------------------ main */
static int usage(void)
{
    fprintf(stderr,
            "usage: c_host [-L locale] [-i 1..8] dir id nsteps h vr_in u t_switch vr_out...\n"
            "       c_host [-L locale] -s dir id h inputs_file vr_in vr_par v1,v2,.. vr_out...\n"
            "       c_host [-L locale] -e dir id vr_in value\n"
            "       c_host [-L locale] -x dir id vr=value...\n");
    return 1;
}

static int host_main(int argc, char **argv)
{
    if (argc > 2 && strcmp(argv[1], "-L") == 0) {
        const char *name = setlocale(LC_ALL, argv[2]);
        decimal_point = localeconv()->decimal_point[0];
        printf("LOCALE %s %c\n", name ? name : "(failed)", decimal_point);
        argv += 2;
        argc -= 2;
    }
    if (argc >= 2 && strcmp(argv[1], "-s") == 0)
        return argc >= 10 ? sweep(argc - 1, argv + 1) : usage();
    if (argc >= 2 && strcmp(argv[1], "-e") == 0)
        return argc >= 6 ? errors(argc - 1, argv + 1) : usage();
    if (argc >= 2 && strcmp(argv[1], "-x") == 0)
        return argc >= 4 ? model_text(argc - 1, argv + 1) : usage();
    int ninst = 1;
    if (argc > 2 && strcmp(argv[1], "-i") == 0) {
        ninst = atoi(argv[2]);
        argv += 2;
        argc -= 2;
    }
    if (argc < 9 || ninst < 1 || ninst > MAX_INST) return usage();
    return run(argc, argv, ninst);
}

