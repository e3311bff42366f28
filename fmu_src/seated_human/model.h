/* The model side of a native FMU: what the version-neutral FMU core (instance.c, under the
 * FMI 2.0 and 3.0 glues) calls. Implemented for SeatedHuman in seated_human.c over libmujoco
 * (config.h: SM_USES_MUJOCO 1) and for VehicleRide in ../vehicle_ride/vehicle_ride.c in
 * plain C (SM_USES_MUJOCO 0: no resources, no MuJoCo); no Python anywhere.
 *
 * Units: times in s, inputs in m/s2 and rad/s2, outputs as in modelDescription.xml.
 * Parameters are passed as one array of SM_N_PARAMETERS doubles in variable-table order
 * (config.h, SM_PAR_*); enumeration parameters hold their 1-based item value.
 *
 * Every function that calls into MuJoCo installs MuJoCo's thread-local log handler for the
 * duration of the call: a MuJoCo error jumps back and is returned as SM_MUJOCO_ERROR with
 * MuJoCo's message in `err`, a MuJoCo warning goes to `log` (never to stderr or a file).
 * The previous thread-local handler is restored before returning.
 */
#ifndef SEATMODEL_MODEL_H
#define SEATMODEL_MODEL_H

#include <stddef.h>

#include "config.h"

/* Results of the model functions. */
enum {
    SM_OK = 0,
    SM_FAILED = 1,        /* a problem described in err (files, parameters, settling) */
    SM_UNSTABLE = 2,      /* doStep: the state went non-finite or beyond SM_SENSOR_LIMIT */
    SM_MUJOCO_ERROR = 3,  /* MuJoCo reported an error (message in err) */
};

#define SM_ERR_LEN 2048 /* size of the err buffers passed to the model */

/* Where the model sends warnings (status as FMI 2.0 / 3.0 number it: 1 = Warning). */
typedef struct {
    void (*log)(void *ctx, int status, const char *text);
    void *ctx;
} SmLog;

typedef struct SmModel SmModel;

/* Compile the occupant for `params` from <resources>/models and bring it to the settled
 * state at t = 0 with zero input: the shipped <base>.settled when all continuous parameters
 * equal their start values, else settled here (Simulator._settle). NULL on failure. */
SmModel *sm_model_new(const char *resources, const double *params, const SmLog *log,
                      char *err, size_t n_err, int *code);

/* Like sm_model_new, but the settled block (state at t = 0, ctrl0, bias, sd0) is taken
 * from a model state written by sm_model_get_state: no settling. */
SmModel *sm_model_from_state(const char *resources, const double *params, const void *state,
                             size_t size, const SmLog *log, char *err, size_t n_err, int *code);

/* The seatmodel API's way in (fmu_src/seated_human/core_api.c): the occupant compiled from
 * the MJCF text `xml` with the output program `out_text` (a <base>.out), named `name` in
 * messages; settled here, or the settled block taken from `state` (a model state written
 * by sm_model_get_state of the same text) when not NULL. */
SmModel *sm_model_from_text(const char *name, const char *xml, const char *out_text,
                            const void *state, size_t size, const SmLog *log, char *err,
                            size_t n_err, int *code);

/* The MJCF text sm_model_new would compile for `params` (malloc'd; NULL and err on failure):
 * the settled-state cache of the Python API keys on it. */
char *sm_model_text(const char *resources, const double *params, char *err, size_t n_err);

void sm_model_free(SmModel *sm);

/* The parameters the model was compiled for (SM_N_PARAMETERS values). */
const double *sm_model_params(const SmModel *sm);

#if SM_USES_MUJOCO /* config.h: what only a model over MuJoCo has */
/* The MJCF text the model was compiled from. */
const char *sm_model_xml(const SmModel *sm);

#endif

/* "<base>.xml, settled state from ...": for the log. */
const char *sm_model_origin(const SmModel *sm);

/* Back to the settled state at t = 0 (Simulator.reset). */
int sm_model_reset(SmModel *sm, const SmLog *log, char *err, size_t n_err);

/* Model time since t = 0 (s). */
double sm_model_time(const SmModel *sm);

/* Hold `inputs` (SM_N_INPUTS values) for dt s (Simulator.advance, then Simulator.check).
 * The state is advanced also when SM_UNSTABLE is returned; err then names the time. */
int sm_model_step(SmModel *sm, const double *inputs, double dt, const SmLog *log, char *err,
                  size_t n_err);

/* The SM_N_OUTPUTS contract outputs of the current state. */
void sm_model_outputs(const SmModel *sm, double *out);

#if SM_USES_MUJOCO
/* The output program (<base>.out) on given sensor rows: `sd` at a communication point,
 * `acc` after mj_step2 of the step before it (m->nsensordata values each). */
void sm_model_outputs_of(const SmModel *sm, const double *sd, const double *acc, double *out);
#endif

/* Model state: see seated_human.c for the layout (mjSTATE_INTEGRATION, the last step's
 * sensors, the settled block). */
size_t sm_model_state_size(const SmModel *sm);
int sm_model_get_state(SmModel *sm, void *buf, size_t size, const SmLog *log, char *err,
                       size_t n_err);
int sm_model_set_state(SmModel *sm, const void *buf, size_t size, const SmLog *log, char *err,
                       size_t n_err);

#if SM_USES_MUJOCO
/* mj_saveModel of the compiled model to `path`. */
int sm_model_save(SmModel *sm, const char *path, const SmLog *log, char *err, size_t n_err);

/* Test hook: mju_warning, then mju_error inside the guarded section (returns
 * SM_MUJOCO_ERROR; the warning goes to log). */
int sm_provoke_mujoco_error(const SmLog *log, char *err, size_t n_err);

/* "MuJoCo <version>" of the libmujoco in use. */
const char *sm_mujoco_version(void);
#endif

#if !SM_USES_MUJOCO
/* A plain C model (no MuJoCo) keeps its state as this many doubles (at most
 * SM_PLAIN_STATE_MAX) and packs and unpacks it; instance.c does the rest (sizes, finite
 * values, restore from a state). */
#define SM_PLAIN_STATE_MAX 64
size_t sm_plain_state_doubles(void);
void sm_plain_pack(const SmModel *sm, double *v);
void sm_plain_unpack(SmModel *sm, const double *v);
#endif

#endif
