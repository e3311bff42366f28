/* Native step path of the seatmodel FMU bridge (see fmu_kernel.h). No Python here. */
#include "fmu_kernel.h"

#include <math.h>
#include <string.h>

int kernel_usable(const KernelSpec *k)
{
    if (!k || k->magic != KERNEL_MAGIC || k->version != KERNEL_VERSION ||
        k->size != sizeof(KernelSpec) || k->program_size != sizeof(KernelProgram))
        return 0;
    const KernelProgram *p = k->program;
    return p && p->magic == KERNEL_MAGIC && p->version == KERNEL_VERSION &&
           p->size == sizeof(KernelProgram) && p->mj_step1 && p->mj_step2 &&
           p->mj_getState && p->mj_setState && p->mju_mulQuat && p->mju_quat2Vel &&
           p->mju_quat2Mat && p->model && p->data && p->timestep > 0.0;
}

int kernel_set_real(const KernelSpec *k, const unsigned int vr[], size_t nvr,
                    const double value[])
{
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] >= (uint64_t)k->n_vars || k->in_pos[vr[i]] < 0) return 0;
        const int64_t j = k->in_pos[vr[i]];
        if (!(value[i] >= k->input_min[j] && value[i] <= k->input_max[j])) return 0; /* NaN too */
    }
    for (size_t i = 0; i < nvr; ++i) k->inputs[k->in_pos[vr[i]]] = value[i];
    return 1;
}

/* The contract outputs of the current state into out (OutputMap.outputs_row). */
static void compute_outputs(const KernelProgram *p, double *out)
{
    const double *pv = p->sensordata, *acc = p->acc_rows;
    for (int64_t i = 0; i < p->n_acc; ++i) out[p->acc_dst[i]] = acc[p->acc_src[i]] + p->acc_off[i];
    for (int64_t i = 0; i < p->n_pv; ++i) out[p->pv_dst[i]] = pv[p->pv_src[i]] + p->pv_off[i];
    for (int64_t r = 0; r < p->n_rot; ++r) {
        double q[4], dq[4], rv[3];
        for (int j = 0; j < 4; ++j) q[j] = pv[p->quat_src[4 * r + j]];
        p->mju_mulQuat(dq, q, p->quat0_conj + 4 * r);
        if (dq[0] < 0)
            for (int j = 0; j < 4; ++j) dq[j] = -dq[j];
        p->mju_quat2Vel(rv, dq, 1.0);
        for (int j = 0; j < 3; ++j) out[p->rot_dst[3 * r + j]] = rv[j];
    }
    double sq[4], rot[9], seat_pos[3], tot_f[3] = {0, 0, 0}, tot_m[3] = {0, 0, 0};
    for (int j = 0; j < 4; ++j) sq[j] = acc[p->seat_quat[j]];
    for (int j = 0; j < 3; ++j) seat_pos[j] = acc[p->seat_pos[j]];
    p->mju_quat2Mat(rot, sq);
    const int64_t nr = p->n_restraints;
    for (int64_t c = 0; c < p->n_parts; ++c) {
        double f[3], t[3], arm[3], m[3], fs[3], ms[3];
        for (int j = 0; j < 3; ++j) {
            f[j] = acc[p->f_src[3 * c + j]];
            t[j] = acc[p->t_src[3 * c + j]];
            arm[j] = acc[p->p_src[3 * c + j]] - seat_pos[j];
        }
        m[0] = t[0] + (arm[1] * f[2] - arm[2] * f[1]);
        m[1] = t[1] + (arm[2] * f[0] - arm[0] * f[2]);
        m[2] = t[2] + (arm[0] * f[1] - arm[1] * f[0]);
        for (int i = 0; i < 3; ++i) { /* world -> seat axes: v @ R */
            fs[i] = f[0] * rot[i] + f[1] * rot[3 + i] + f[2] * rot[6 + i];
            ms[i] = m[0] * rot[i] + m[1] * rot[3 + i] + m[2] * rot[6 + i];
            double rf = 0.0, rm = 0.0;
            for (int64_t j = 0; j < nr; ++j) {
                double fr = acc[p->r_src[j]];
                rf += p->r_fmat[(c * 3 + i) * nr + j] * fr;
                rm += p->r_mmat[(c * 3 + i) * nr + j] * fr;
            }
            if (nr) {
                fs[i] += rf;
                ms[i] += rm;
            }
            out[p->part_f[3 * c + i]] = fs[i];
            tot_f[i] += fs[i];
            tot_m[i] += ms[i];
        }
    }
    for (int i = 0; i < 3; ++i) {
        out[p->total_f[i]] = tot_f[i];
        out[p->total_m[i]] = tot_m[i];
    }
}

int kernel_get_real(const KernelSpec *k, const unsigned int vr[], size_t nvr, double value[])
{
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] >= (uint64_t)k->n_vars || (k->out_pos[vr[i]] < 0 && k->in_pos[vr[i]] < 0))
            return 0;
    }
    const KernelProgram *p = k->program;
    if (!*k->out_valid) {
        compute_outputs(p, k->out);
        for (int64_t i = 0; i < p->n_out; ++i)
            if (!isfinite(k->out[i])) return 0; /* Python reports it */
        *k->out_valid = 1;
    }
    for (size_t i = 0; i < nvr; ++i) {
        int64_t o = k->out_pos[vr[i]];
        value[i] = o >= 0 ? k->out[o] : k->inputs[k->in_pos[vr[i]]];
    }
    return 1;
}

static int state_ok(const KernelProgram *p)
{
    double sq = 0.0, sv = 0.0;
    for (int64_t i = 0; i < p->nq; ++i) sq += p->qpos[i] * p->qpos[i];
    for (int64_t i = 0; i < p->nv; ++i) sv += p->qvel[i] * p->qvel[i];
    if (!isfinite(sq) || !isfinite(sv)) return 0;
    for (int64_t i = 0; i < p->nsensordata; ++i) /* Simulator.check, SENSOR_LIMIT */
        if (!(fabs(p->acc_rows[i]) <= p->sensor_limit)) return 0; /* also NaN */
    return 1;
}

int kernel_do_step(const KernelSpec *k, double t, double dt)
{
    const KernelProgram *p = k->program;
    if (!(isfinite(dt) && dt > 0.0) || !isfinite(t)) return 0;
    double now;
    p->mj_getState(p->model, p->data, &now, (int)p->state_time);
    const double expected = k->start_time + now;
    const double scale = fmax(fabs(t), fabs(expected));
    if (!(fabs(t - expected) <= fmax(k->time_rtol * scale, k->time_atol))) return 0;
    const double h = p->timestep;
    long n = 1;
    if (!(fabs(dt - h) <= 1e-9 * h)) { /* whole number of physics steps only */
        double r = floor(dt / h + 0.5);
        if (!(r >= 1.0 && r <= (double)p->max_substeps)) return 0;
        n = (long)r;
        if (fabs(dt - (double)n * h) > 1e-9 * h) return 0;
    }
    for (int64_t i = 0; i < p->n_in; ++i)
        if (!isfinite(k->inputs[i])) return 0;
    const double target = now + dt;
    for (int64_t i = 0; i < p->n_in; ++i) p->ctrl[i] = k->inputs[i] + p->bias[i];
    const size_t bytes = (size_t)p->nsensordata * sizeof(double);
    for (long s = 0; s < n; ++s) {
        p->mj_step2(p->model, p->data);
        memcpy(p->acc_rows, p->sensordata, bytes);
        p->mj_step1(p->model, p->data);
    }
    p->mj_setState(p->model, p->data, &target, (int)p->state_time);
    *k->out_valid = 0;
    return state_ok(p) ? 1 : -1;
}
