/* Plain C FMI 2.0 co-simulation host: proves an FMU loads and runs outside any Python.
 *
 * usage: test_host [-i <instances>] <unzipped FMU dir> <model identifier> <n steps>
 *                  <step size s> <input vr> <input value> <switch time s> <output vr>...
 * The input is 0 for steps starting before <switch time> and <input value> after.
 * With -i N (default 1) N instances live at the same time and are stepped in lockstep;
 * instance k gets (k + 1) times the input. Prints "t y1 y2 ..." lines (%.17g) of
 * instance 0 after initialisation and after every step ("I<k> t y1 ..." for instance
 * k > 0), and "STATUS <name> <code>" for every call that did not return fmi2OK. Exit
 * code 0 when every call returned fmi2OK, 2 when fmi2Instantiate failed, 3 on another
 * failure.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_host.h"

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

#define CALL(expr, label)                                                                  \
    do {                                                                                   \
        fmi2Status s_ = (expr);                                                            \
        if (s_ != fmi2OK) {                                                                \
            printf("STATUS %s %d\n", label, (int)s_);                                      \
            failed = 1;                                                                    \
        }                                                                                  \
    } while (0)

int main(int argc, char **argv)
{
    int ninst = 1;
    if (argc > 2 && strcmp(argv[1], "-i") == 0) {
        ninst = atoi(argv[2]);
        argv += 2;
        argc -= 2;
    }
    if (argc < 9 || ninst < 1 || ninst > 8) {
        fprintf(stderr, "usage: test_host [-i 1..8] dir id nsteps h vr_in u t_switch "
                "vr_out...\n");
        return 1;
    }
    const char *dir = argv[1], *id = argv[2];
    int nsteps = atoi(argv[3]);
    double h = atof(argv[4]);
    fmi2ValueReference vr_in = (fmi2ValueReference)atoi(argv[5]);
    double u = atof(argv[6]), t_switch = atof(argv[7]);
    size_t nout = (size_t)(argc - 8);
    fmi2ValueReference vr_out[64];
    double y[64];
    if (nout > 64) nout = 64;
    for (size_t i = 0; i < nout; ++i) vr_out[i] = (fmi2ValueReference)atoi(argv[8 + i]);

    char uri[4200];
    Fmi2Host fmi;
    if (!fmi2_host_load(&fmi, dir, id, uri, sizeof uri)) return 3;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component inst[8];
    for (int j = 0; j < ninst; ++j) {
        char name[32];
        snprintf(name, sizeof name, j ? "host%d" : "host", j);
        inst[j] = fmi.fmi2Instantiate(name, fmi2CoSimulation, "", uri, &cb, fmi2False,
                                      fmi2False);
        if (!inst[j]) {
            printf("INSTANTIATE FAILED\n");
            for (int i = 0; i < j; ++i) fmi.fmi2FreeInstance(inst[i]);
            dlclose(fmi.lib);
            return 2;
        }
    }
    int failed = 0;
    double t = 0.0;
    for (int j = 0; j < ninst; ++j) {
        fmi2Component c = inst[j];
        CALL(fmi.fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup");
        CALL(fmi.fmi2EnterInitializationMode(c), "enter");
        CALL(fmi.fmi2ExitInitializationMode(c), "exit");
        CALL(fmi.fmi2GetReal(c, vr_out, nout, y), "getReal");
        if (j) printf("I%d ", j);
        printf("%.17g", t);
        for (size_t i = 0; i < nout; ++i) printf(" %.17g", y[i]);
        printf("\n");
    }
    for (int k = 0; k < nsteps; ++k) {
        for (int j = 0; j < ninst; ++j) {
            fmi2Component c = inst[j];
            double val = (t >= t_switch - 1e-12) ? u * (j + 1) : 0.0;
            CALL(fmi.fmi2SetReal(c, &vr_in, 1, &val), "setReal");
            CALL(fmi.fmi2DoStep(c, t, h, fmi2True), "doStep");
            CALL(fmi.fmi2GetReal(c, vr_out, nout, y), "getReal");
            if (j) printf("I%d ", j);
            printf("%.17g", (k + 1) * h);
            for (size_t i = 0; i < nout; ++i) printf(" %.17g", y[i]);
            printf("\n");
        }
        t = (k + 1) * h;
    }
    for (int j = 0; j < ninst; ++j) {
        CALL(fmi.fmi2Terminate(inst[j]), "terminate");
        fmi.fmi2FreeInstance(inst[j]);
    }
    dlclose(fmi.lib);
    fflush(stdout);
    return failed ? 3 : 0;
}
