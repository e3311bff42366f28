/* Plain C FMI 2.0 co-simulation host: proves an FMU loads and runs outside any Python.
 *
 * usage: test_host <unzipped FMU dir> <model identifier> <n steps> <step size s>
 *                  <input vr> <input value> <switch time s> <output vr>...
 * The input is 0 for steps starting before <switch time> and <input value> after.
 * Prints "t y1 y2 ..." lines (%.17g) after initialisation and after every step, and
 * "STATUS <name> <code>" for every call that did not return fmi2OK. Exit code 0 when
 * every call returned fmi2OK, 2 when fmi2Instantiate failed, 3 on another failure.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_abi.h"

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

#define SYM(type, name)                                                                    \
    type name = (type)dlsym(lib, #name);                                                   \
    if (!name) {                                                                           \
        fprintf(stderr, "missing %s\n", #name);                                            \
        return 3;                                                                          \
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
    if (argc < 9) {
        fprintf(stderr, "usage: %s dir id nsteps h vr_in u t_switch vr_out...\n", argv[0]);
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

    char path[4096], uri[4200];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 3;
    }
    typedef fmi2Component (*inst_t)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                    const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    typedef fmi2Status (*setup_t)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                                  fmi2Real);
    typedef fmi2Status (*c_t)(fmi2Component);
    typedef fmi2Status (*getr_t)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    typedef fmi2Status (*setr_t)(fmi2Component, const fmi2ValueReference[], size_t,
                                 const fmi2Real[]);
    typedef fmi2Status (*step_t)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    typedef void (*free_t)(fmi2Component);
    SYM(inst_t, fmi2Instantiate)
    SYM(setup_t, fmi2SetupExperiment)
    SYM(c_t, fmi2EnterInitializationMode)
    SYM(c_t, fmi2ExitInitializationMode)
    SYM(getr_t, fmi2GetReal)
    SYM(setr_t, fmi2SetReal)
    SYM(step_t, fmi2DoStep)
    SYM(c_t, fmi2Terminate)
    SYM(free_t, fmi2FreeInstance)

    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("host", fmi2CoSimulation, "", uri, &cb, fmi2False,
                                      fmi2False);
    if (!c) {
        printf("INSTANTIATE FAILED\n");
        dlclose(lib);
        return 2;
    }
    int failed = 0;
    CALL(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setup");
    CALL(fmi2EnterInitializationMode(c), "enter");
    CALL(fmi2ExitInitializationMode(c), "exit");
    CALL(fmi2GetReal(c, vr_out, nout, y), "getReal");
    double t = 0.0;
    printf("%.17g", t);
    for (size_t i = 0; i < nout; ++i) printf(" %.17g", y[i]);
    printf("\n");
    for (int k = 0; k < nsteps; ++k) {
        double val = (t >= t_switch - 1e-12) ? u : 0.0;
        CALL(fmi2SetReal(c, &vr_in, 1, &val), "setReal");
        CALL(fmi2DoStep(c, t, h, fmi2True), "doStep");
        t = (k + 1) * h;
        CALL(fmi2GetReal(c, vr_out, nout, y), "getReal");
        printf("%.17g", t);
        for (size_t i = 0; i < nout; ++i) printf(" %.17g", y[i]);
        printf("\n");
    }
    CALL(fmi2Terminate(c), "terminate");
    fmi2FreeInstance(c);
    dlclose(lib);
    fflush(stdout);
    return failed ? 3 : 0;
}
