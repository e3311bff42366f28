/* Native step path of the seatmodel FMU bridge: fmi2SetReal of inputs, fmi2DoStep and
 * fmi2GetReal of outputs and inputs without entering Python.
 *
 * A slave may offer a kernel (ModelSlave._native_kernel(): None or (address, keepalive)),
 * the address of a KernelSpec that the slave keeps alive and describes: where its input
 * and output buffers are, which value reference maps to which of them, and the program
 * of the model - the MuJoCo model and data, the libmujoco functions to call, and how the
 * contract outputs follow from MuJoCo's sensor data (the same arithmetic as
 * seatmodel.simulator.OutputMap.outputs_row). The buffers are the slave's own numpy
 * arrays, so the Python side always sees what the native path did.
 *
 * The native path handles only the ordinary case; anything else (a step that is not a
 * whole number of physics steps, a time mismatch, a non-finite value, an unknown value
 * reference, a non-finite output) goes to the Python slave, which then produces its
 * usual result and message. The bridge asks for a new kernel after every call that went
 * to Python, so the kernel always matches the slave's mode and model.
 *
 * The layouts below are mirrored by ctypes structures in seatmodel/fmu/native.py; the
 * magic, version and struct sizes are checked before a kernel is used.
 */
#ifndef SEATMODEL_FMU_KERNEL_H
#define SEATMODEL_FMU_KERNEL_H

#include <stddef.h>
#include <stdint.h>

#define KERNEL_MAGIC 0x4c4e524b4d53ull /* "SMKRNL" */
#define KERNEL_VERSION 1

typedef void (*mj_step_fn)(const void *m, void *d);
typedef void (*mj_state_get_fn)(const void *m, const void *d, double *state, int sig);
typedef void (*mj_state_set_fn)(const void *m, void *d, const double *state, int sig);
typedef void (*mju_mulquat_fn)(double res[4], const double a[4], const double b[4]);
typedef void (*mju_quat2vel_fn)(double res[3], const double q[4], double dt);
typedef void (*mju_quat2mat_fn)(double res[9], const double q[4]);

/* The model: MuJoCo model/data, stepping and the output program (seatmodel Simulator). */
typedef struct {
    uint64_t magic, version, size;
    mj_step_fn mj_step1, mj_step2;
    mj_state_get_fn mj_getState;
    mj_state_set_fn mj_setState;
    mju_mulquat_fn mju_mulQuat;
    mju_quat2vel_fn mju_quat2Vel;
    mju_quat2mat_fn mju_quat2Mat;
    const void *model;
    void *data;
    int64_t state_time;      /* mjSTATE_TIME */
    double timestep;         /* physics step (s) */
    double sensor_limit;     /* |acc_rows| above this (or a non-finite state): unstable */
    int64_t max_substeps;    /* longer communication steps go to Python */
    int64_t n_in;            /* ctrl[k] = inputs[k] + bias[k], k < n_in */
    const double *bias;
    double *ctrl;
    int64_t nsensordata;
    const double *sensordata; /* positions/velocities at the communication point */
    double *acc_rows;         /* sensordata of the last physics step (accelerations, forces) */
    int64_t nq, nv;
    const double *qpos, *qvel;
    /* outputs */
    int64_t n_out;
    int64_t n_acc;
    const int64_t *acc_src, *acc_dst;
    const double *acc_off;
    int64_t n_pv;
    const int64_t *pv_src, *pv_dst;
    const double *pv_off;
    int64_t n_rot;
    const int64_t *quat_src;   /* n_rot x 4 */
    const double *quat0_conj;  /* n_rot x 4 */
    const int64_t *rot_dst;    /* n_rot x 3 */
    const int64_t *seat_quat;  /* 4 */
    const int64_t *seat_pos;   /* 3 */
    int64_t n_parts;
    const int64_t *f_src, *t_src, *p_src, *part_f; /* n_parts x 3 */
    int64_t n_restraints;
    const int64_t *r_src;      /* n_restraints */
    const double *r_fmat, *r_mmat; /* n_parts x 3 x n_restraints */
    const int64_t *total_f, *total_m; /* 3 */
} KernelProgram;

/* The slave: value references, buffers, times. */
typedef struct {
    uint64_t magic, version, size, program_size;
    const KernelProgram *program;
    double start_time;        /* s */
    double time_rtol, time_atol;
    int64_t n_vars;           /* value references 0 .. n_vars-1 */
    const int64_t *in_pos;    /* per vr: index into inputs, or -1 */
    const int64_t *out_pos;   /* per vr: index into out, or -1 */
    double *inputs;
    const double *input_min, *input_max; /* per input: accepted range */
    double *out;
    int64_t *out_valid;       /* 1: out holds the outputs of the current state */
} KernelSpec;

/* 1 if spec is a kernel this bridge can run, else 0. */
int kernel_usable(const KernelSpec *spec);

/* Set inputs; 1 if done, 0 to hand the call to Python. */
int kernel_set_real(const KernelSpec *k, const unsigned int vr[], size_t nvr,
                    const double value[]);

/* Get outputs/inputs; 1 if done, 0 to hand the call to Python. */
int kernel_get_real(const KernelSpec *k, const unsigned int vr[], size_t nvr, double value[]);

/* One communication step: 1 done, 0 not handled (nothing changed; hand it to Python),
 * -1 stepped but the model went unstable (Python reports it). */
int kernel_do_step(const KernelSpec *k, double t, double dt);

#endif
