/* Baseline for benchmarks/bench_fmu.py: a bare mj_step loop of one MJCF in plain C.
 *
 * usage: bare_step <model.xml> <state.f64> <inputs.f64> <n steps> <substeps>
 * <state.f64>: mjSTATE_INTEGRATION of the settled occupant, then ctrl (nu) and the six
 * drive biases, little-endian doubles; <inputs.f64>: n x 6 seat accelerations. Each
 * communication step sets ctrl[0..5] = input + bias and calls mj_step <substeps> times:
 * the physics of the FMU without any FMI, output or state bookkeeping. Prints
 * "us_per_step <value>" (per communication step, loop only).
 */
#define _POSIX_C_SOURCE 199309L
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double *read_doubles(const char *path, long n)
{
    double *buf = malloc((size_t)n * sizeof *buf);
    FILE *f = fopen(path, "rb");
    if (!buf || !f || fread(buf, sizeof *buf, (size_t)n, f) != (size_t)n) {
        fprintf(stderr, "cannot read %ld doubles from %s\n", n, path);
        exit(1);
    }
    fclose(f);
    return buf;
}

int main(int argc, char **argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: bare_step model.xml state.f64 inputs.f64 nsteps substeps\n");
        return 1;
    }
    char err[1000];
    mjModel *m = mj_loadXML(argv[1], NULL, err, sizeof err);
    if (!m) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    mjData *d = mj_makeData(m);
    long n = atol(argv[4]), sub = atol(argv[5]);
    int nstate = mj_stateSize(m, mjSTATE_INTEGRATION);
    double *state = read_doubles(argv[2], nstate + m->nu + 6);
    double *u = read_doubles(argv[3], 6 * n);
    mj_setState(m, d, state, mjSTATE_INTEGRATION);
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = state[nstate + i];
    const double *bias = state + nstate + m->nu;
    mj_forward(m, d);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long k = 0; k < n; ++k) {
        for (int i = 0; i < 6; ++i) d->ctrl[i] = u[6 * k + i] + bias[i];
        for (long s = 0; s < sub; ++s) mj_step(m, d);
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double us = ((double)(t1.tv_sec - t0.tv_sec) * 1e9 + (double)(t1.tv_nsec - t0.tv_nsec))
                / 1e3 / (double)n;
    printf("us_per_step %.3f\nqpos0 %.17g\n", us, d->qpos[0]);
    mj_deleteData(d);
    mj_deleteModel(m);
    free(state);
    free(u);
    return 0;
}
