/* The model of the native RigidOccupant FMU (model.h): a rigid point mass sitting on the seat,
 * seatmodel.fmu.helpers.RigidOccupantModel in plain C (no Python, no MuJoCo, no resources).
 *
 * With the held seat acceleration a (gravity excluded) and angular acceleration alpha, the
 * mass at r from the seat reference point loads the seat with
 *     F = -m (a + alpha x r + g e_z),    M = r x F,
 * the same operations in the same order as the Python model (bit-identical outputs,
 * tests/fmu/test_helpers_native.py). The outputs follow the inputs held over the last step.
 */
#define _GNU_SOURCE
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1 /* mingw's correctly rounded printf and strtod */
#endif
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "platform.h"

#if SM_N_INPUTS != 6 || SM_N_OUTPUTS != 6
#error "RigidOccupant: 6 seat accelerations in, 6 seat loads out"
#endif

struct SmModel {
    double params[SM_N_PARAMETERS];
    double mass, r[3];
    double time, u[6]; /* state: time and the held inputs */
};

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

SmModel *sm_model_new(const char *resources, const double *params, const SmLog *log,
                      char *err, size_t n_err, int *code)
{
    (void)resources;
    (void)log;
    SmModel *sm = calloc(1, sizeof *sm);
    if (!sm) {
        snprintf(err, n_err, "out of memory");
        *code = SM_FAILED;
        return NULL;
    }
    memcpy(sm->params, params, sizeof sm->params);
    sm->mass = params[SM_PAR_BODY_MASS];
    sm->r[0] = params[SM_PAR_BODY_POS_X];
    sm->r[1] = params[SM_PAR_BODY_POS_Y];
    sm->r[2] = params[SM_PAR_BODY_POS_Z];
    *code = SM_OK;
    return sm;
}

void sm_model_free(SmModel *sm) { free(sm); }
const double *sm_model_params(const SmModel *sm) { return sm->params; }
const char *sm_model_origin(const SmModel *sm)
{
    (void)sm;
    return "rigid point mass";
}
double sm_model_time(const SmModel *sm) { return sm->time; }

int sm_model_reset(SmModel *sm, const SmLog *log, char *err, size_t n_err)
{
    (void)log;
    (void)err;
    (void)n_err;
    sm->time = 0.0;
    memset(sm->u, 0, sizeof sm->u);
    return SM_OK;
}

int sm_model_step(SmModel *sm, const double *inputs, double dt, const SmLog *log, char *err,
                  size_t n_err)
{
    (void)log;
    if (!(isfinite(dt) && dt > 0.0)) {
        snprintf(err, n_err, "dt_s must be finite and > 0");
        return SM_FAILED;
    }
    memcpy(sm->u, inputs, sizeof sm->u);
    sm->time += dt;
    return SM_OK;
}

void sm_model_outputs(const SmModel *sm, double *out)
{
    double axr[3], f[3], m[3];
    cross(sm->u + 3, sm->r, axr);
    const double g[3] = {0.0, 0.0, VR_G};
    for (int i = 0; i < 3; ++i) f[i] = -sm->mass * ((sm->u[i] + axr[i]) + g[i]);
    cross(sm->r, f, m);
    for (int i = 0; i < 3; ++i) {
        out[i] = f[i];
        out[3 + i] = m[i];
    }
}

/* State: 7 doubles, time and the held inputs (RigidOccupantModel.get_state's layout). */
size_t sm_plain_state_doubles(void) { return 7; }

void sm_plain_pack(const SmModel *sm, double *v)
{
    v[0] = sm->time;
    memcpy(v + 1, sm->u, sizeof sm->u);
}

void sm_plain_unpack(SmModel *sm, const double *v)
{
    sm->time = v[0];
    memcpy(sm->u, v + 1, sizeof sm->u);
}
