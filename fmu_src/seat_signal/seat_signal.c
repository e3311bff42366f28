/* The model of the native SeatSignal FMU (model.h): replays the seat acceleration record
 * <resources>/signal.csv, seatmodel.fmu.helpers.SignalModel in plain C (no Python, no MuJoCo).
 *
 * The CSV has one header line (time,seat.a_x,...,seat.alpha_z) and at least two rows of 7
 * numbers, uniformly sampled; blank lines and lines starting with '#' are skipped, as
 * numpy.loadtxt does. At time t the output is the sample k = floor((t - t0) / dt + 1e-9),
 * clamped to the record, times signal.gain (zero-order hold). Bit-identical to the Python
 * model (tests/fmu/test_helpers_native.py).
 */
#define _GNU_SOURCE
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1 /* mingw's correctly rounded printf and strtod */
#endif
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "platform.h"

#if SM_N_INPUTS != 0 || SM_N_OUTPUTS != 6
#error "SeatSignal: no inputs, the 6 seat accelerations out"
#endif

#define N_COLS 7

struct SmModel {
    double params[SM_N_PARAMETERS];
    double t0, dt;
    double *values; /* n_rows x 6, times the gain */
    size_t n_rows;
    double time; /* state */
    char origin[96];
};

/* Parse "x0,x1,...,x6" (spaces around the numbers allowed) into v; 1 on success. */
static int parse_row(const char *line, double v[N_COLS])
{
    const char *p = line;
    for (int j = 0; j < N_COLS; ++j) {
        while (*p == ' ' || *p == '\t') ++p;
        char *end;
        v[j] = sm_strtod(p, &end);
        if (end == p) return 0;
        p = end;
        while (*p == ' ' || *p == '\t') ++p;
        if (j < N_COLS - 1) {
            if (*p != ',') return 0;
            ++p;
        }
    }
    while (*p && isspace((unsigned char)*p)) ++p;
    return *p == 0;
}

SmModel *sm_model_new(const char *resources, const double *params, const SmLog *log,
                      char *err, size_t n_err, int *code)
{
    (void)log;
    *code = SM_FAILED;
    char path[4096];
    snprintf(path, sizeof path, "%s/signal.csv", resources);
    FILE *fp = sm_fopen(path, "r");
    if (!fp) {
        snprintf(err, n_err, "cannot open %s", path);
        return NULL;
    }
    SmModel *sm = calloc(1, sizeof *sm);
    if (!sm) {
        fclose(fp);
        snprintf(err, n_err, "out of memory");
        return NULL;
    }
    memcpy(sm->params, params, sizeof sm->params);
    const double gain = params[SM_PAR_SIGNAL_GAIN];
    char line[4096];
    size_t cap = 0, lineno = 0;
    int ok = 1, header = 1;
    while (ok && fgets(line, sizeof line, fp)) {
        ++lineno;
        if (strlen(line) == sizeof line - 1 && line[sizeof line - 2] != '\n') {
            snprintf(err, n_err, "%s line %zu is too long", path, lineno);
            ok = 0;
            break;
        }
        if (header) {
            header = 0;
            continue;
        }
        const char *p = line;
        while (*p && isspace((unsigned char)*p)) ++p;
        if (*p == 0 || *p == '#') continue;
        double v[N_COLS];
        if (!parse_row(p, v)) {
            snprintf(err, n_err, "%s line %zu: need columns time + 6 seat accelerations", path,
                     lineno);
            ok = 0;
            break;
        }
        if (sm->n_rows == cap) {
            cap = cap ? 2 * cap : 1024;
            double *grown = realloc(sm->values, sizeof(double) * 6 * cap);
            if (!grown) {
                snprintf(err, n_err, "out of memory");
                ok = 0;
                break;
            }
            sm->values = grown;
        }
        if (sm->n_rows == 0) sm->t0 = v[0];
        if (sm->n_rows == 1) sm->dt = v[0] - sm->t0;
        for (int j = 0; j < 6; ++j) sm->values[6 * sm->n_rows + j] = v[1 + j] * gain;
        ++sm->n_rows;
    }
    fclose(fp);
    if (ok && sm->n_rows < 2) {
        snprintf(err, n_err, "%s: need columns time + 6 seat accelerations and 2 rows or more",
                 path);
        ok = 0;
    }
    if (!ok) {
        sm_model_free(sm);
        return NULL;
    }
    snprintf(sm->origin, sizeof sm->origin, "signal.csv, %zu rows", sm->n_rows);
    *code = SM_OK;
    return sm;
}

void sm_model_free(SmModel *sm)
{
    if (!sm) return;
    free(sm->values);
    free(sm);
}

const double *sm_model_params(const SmModel *sm) { return sm->params; }
const char *sm_model_origin(const SmModel *sm) { return sm->origin; }
double sm_model_time(const SmModel *sm) { return sm->time; }

int sm_model_reset(SmModel *sm, const SmLog *log, char *err, size_t n_err)
{
    (void)log;
    (void)err;
    (void)n_err;
    sm->time = 0.0;
    return SM_OK;
}

int sm_model_step(SmModel *sm, const double *inputs, double dt, const SmLog *log, char *err,
                  size_t n_err)
{
    (void)inputs;
    (void)log;
    if (!(isfinite(dt) && dt > 0.0)) {
        snprintf(err, n_err, "step size must be > 0");
        return SM_FAILED;
    }
    sm->time += dt;
    return SM_OK;
}

void sm_model_outputs(const SmModel *sm, double *out)
{
    const double k = floor((sm->time - sm->t0) / sm->dt + 1e-9);
    size_t i = 0;
    if (k >= (double)(sm->n_rows - 1)) i = sm->n_rows - 1;
    else if (k > 0.0) i = (size_t)k;
    memcpy(out, sm->values + 6 * i, sizeof(double) * 6);
}

/* State: the time (SignalModel.get_state's layout). */
size_t sm_plain_state_doubles(void) { return 1; }
void sm_plain_pack(const SmModel *sm, double *v) { v[0] = sm->time; }
void sm_plain_unpack(SmModel *sm, const double *v) { sm->time = v[0]; }
