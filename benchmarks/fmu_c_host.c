/* Timing host for benchmarks/bench_fmu.py: the SeatedHuman FMU driven from plain C, as a
 * native tool (Simulink, CarMaker, a C master) drives it.
 *
 * usage: fmu_c_host [-r <vr> <value>] <unzipped FMU dir> <contact model enum> <inputs.f64>
 *                   <n steps> <h s> <vr contact_model> <vr in 1..6> <vr out>...
 * <inputs.f64> holds n steps x 6 little-endian doubles (row k: inputs of step k). -r sets a
 * Real parameter in initialisation mode (e.g. body.mass: a non-default occupant). Each step
 * is fmi.fmi2SetReal(6 inputs), fmi.fmi2DoStep(h), fmi.fmi2GetReal(all given outputs). Prints
 * "init_us <value>" (fmi2Instantiate to fmi2ExitInitializationMode), "us_per_step <value>"
 * (wall clock of the loop only) and "checksum <sum of the last outputs>"; exit code 0 when
 * every call returned fmi2OK.
 */
#define _POSIX_C_SOURCE 199309L
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <dlfcn.h>

#include "fmi2FunctionTypes.h" /* fmpy's c-code folder (bench_fmu.py passes -I) */

typedef struct {
    fmi2InstantiateTYPE *fmi2Instantiate;
    fmi2SetupExperimentTYPE *fmi2SetupExperiment;
    fmi2EnterInitializationModeTYPE *fmi2EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *fmi2ExitInitializationMode;
    fmi2SetIntegerTYPE *fmi2SetInteger;
    fmi2GetRealTYPE *fmi2GetReal;
    fmi2SetRealTYPE *fmi2SetReal;
    fmi2DoStepTYPE *fmi2DoStep;
    fmi2TerminateTYPE *fmi2Terminate;
    fmi2FreeInstanceTYPE *fmi2FreeInstance;
} Fmi2Host;

/* Load <dir>/binaries/linux64/<id>.so and look up the functions; 0 (message on stderr) if
 * the library or a function is missing. Fills uri with the resources URI for Instantiate. */
static int fmi2_host_load(Fmi2Host *h, const char *dir, const char *id, char *uri,
                          size_t uri_len)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    snprintf(uri, uri_len, "file://%s/resources", dir);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 0;
    }
#define FMI2_HOST_SYM(name)                                                                \
    *(void **)(&h->name) = dlsym(lib, #name);                                              \
    if (!h->name) {                                                                        \
        fprintf(stderr, "missing %s\n", #name);                                            \
        return 0;                                                                          \
    }
    FMI2_HOST_SYM(fmi2Instantiate)
    FMI2_HOST_SYM(fmi2SetupExperiment)
    FMI2_HOST_SYM(fmi2EnterInitializationMode)
    FMI2_HOST_SYM(fmi2ExitInitializationMode)
    FMI2_HOST_SYM(fmi2SetInteger)
    FMI2_HOST_SYM(fmi2GetReal)
    FMI2_HOST_SYM(fmi2SetReal)
    FMI2_HOST_SYM(fmi2DoStep)
    FMI2_HOST_SYM(fmi2Terminate)
    FMI2_HOST_SYM(fmi2FreeInstance)
#undef FMI2_HOST_SYM
    return 1;
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env;
    (void)category;
    if (status == fmi2OK) return;
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "FMU %s (%d): ", name ? name : "", (int)status);
    vfprintf(stderr, message, ap);
    fprintf(stderr, "\n");
    va_end(ap);
}

static double seconds_between(const struct timespec *a, const struct timespec *b)
{
    return (double)(b->tv_sec - a->tv_sec) + 1e-9 * (double)(b->tv_nsec - a->tv_nsec);
}

int main(int argc, char **argv)
{
    fmi2ValueReference vr_par = 0;
    fmi2Real par = 0.0;
    int has_par = 0;
    if (argc > 3 && strcmp(argv[1], "-r") == 0) {
        vr_par = (fmi2ValueReference)atoi(argv[2]);
        par = atof(argv[3]);
        has_par = 1;
        argv += 3;
        argc -= 3;
    }
    if (argc < 14) {
        fprintf(stderr, "usage: fmu_c_host dir cm inputs.f64 nsteps h vr_cm vr_in*6 vr_out...\n");
        return 1;
    }
    const char *dir = argv[1];
    fmi2Integer cm = atoi(argv[2]);
    long n = atol(argv[4]);
    double h = atof(argv[5]);
    fmi2ValueReference vr_cm = (fmi2ValueReference)atoi(argv[6]), vr_in[6];
    for (int i = 0; i < 6; ++i) vr_in[i] = (fmi2ValueReference)atoi(argv[7 + i]);
    size_t nout = (size_t)(argc - 13);
    fmi2ValueReference *vr_out = malloc(nout * sizeof *vr_out);
    double *y = malloc(nout * sizeof *y), *u = malloc((size_t)n * 6 * sizeof *u);
    for (size_t i = 0; i < nout; ++i) vr_out[i] = (fmi2ValueReference)atoi(argv[13 + i]);
    FILE *f = fopen(argv[3], "rb");
    if (!f || fread(u, sizeof *u, (size_t)n * 6, f) != (size_t)n * 6) {
        fprintf(stderr, "cannot read %ld x 6 doubles from %s\n", n, argv[3]);
        return 1;
    }
    fclose(f);

    char uri[4200];
    Fmi2Host fmi;
    if (!fmi2_host_load(&fmi, dir, "SeatedHuman", uri, sizeof uri)) return 3;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    struct timespec ti, t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &ti);
    fmi2Component c = fmi.fmi2Instantiate("bench", fmi2CoSimulation, "", uri, &cb, fmi2False,
                                      fmi2False);
    if (!c) return 2;
    int bad = fmi.fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK;
    bad |= fmi.fmi2EnterInitializationMode(c) != fmi2OK;
    bad |= fmi.fmi2SetInteger(c, &vr_cm, 1, &cm) != fmi2OK;
    if (has_par) bad |= fmi.fmi2SetReal(c, &vr_par, 1, &par) != fmi2OK;
    bad |= fmi.fmi2ExitInitializationMode(c) != fmi2OK;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long k = 0; k < n && !bad; ++k) {
        bad |= fmi.fmi2SetReal(c, vr_in, 6, u + 6 * k) != fmi2OK;
        bad |= fmi.fmi2DoStep(c, k * h, h, fmi2True) != fmi2OK;
        bad |= fmi.fmi2GetReal(c, vr_out, nout, y) != fmi2OK;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double us = seconds_between(&t0, &t1) * 1e6 / (double)n;
    double sum = 0.0;
    for (size_t i = 0; i < nout; ++i) sum += y[i];
    printf("init_us %.1f\nus_per_step %.3f\nchecksum %.17g\n", seconds_between(&ti, &t0) * 1e6,
           us, sum);
    fmi.fmi2Terminate(c);
    fmi.fmi2FreeInstance(c);
    free(vr_out);
    free(y);
    free(u);
    return bad ? 3 : 0;
}
