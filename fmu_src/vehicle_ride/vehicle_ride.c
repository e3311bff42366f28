/* The model of the native VehicleRide FMU (model.h): the linear 7-DOF full car of
 * seatmodel/vehicles/full_car.py on the ISO 8608 two-track road of seatmodel/vehicles/road.py,
 * in plain C (no Python, no MuJoCo, no resources). The Python model is the reference:
 * tests/fmu/test_vehicle_native.py compares both.
 *
 * The same numbers as the Python model:
 *   - the road: numpy's default_rng(seed) (SeedSequence -> PCG64, uniform doubles
 *     (next_uint64 >> 11) * 2^-53) for the phases, the same spectral lines, an inverse real
 *     FFT of n_samples points, np.interp's linear interpolation and np.mod's wrap;
 *   - the time integration: each internal step h is exact for the linear system, from the
 *     matrix exponential of the augmented system [[A, B, 0], [0, 0, I], [0, 0, 0]] h
 *     (scaling and squaring of a diagonal Pade approximant, Higham 2005, as scipy's expm),
 *     road heights first-order held and the seat load zero-order held; a communication step
 *     is whole internal steps plus one shorter last step (FullCarModel.advance), other step
 *     lengths discretised on demand and cached (up to 32, keyed by h rounded to 1e-12 s).
 * They agree with the Python model to rounding (the FFT, the matrix products and the Pade
 * scaling are summed in other orders), not bit for bit.
 */
#define _GNU_SOURCE
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1 /* mingw's correctly rounded printf and strtod */
#endif
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "platform.h"

#define NQ 7            /* z, phi, theta, zu_fl, zu_fr, zu_rl, zu_rr */
#define NX 14           /* [q, q'] */
#define NU 14           /* road (4), road rate (4), dF (3), M (3) */
#define NAUG (NX + 2 * NU)
#define N_CACHE 32
#define STATE_DOUBLES (1 + NX + 6 + 4 + 4) /* time, x, f, r, rdot */

#if SM_N_INPUTS != 6 || SM_N_OUTPUTS != 23
#error "the native VehicleRide model serves 6 inputs and 23 outputs (full_car.py)"
#endif

/* ==================================================================== numpy's default_rng */
/* SeedSequence (numpy/random/bit_generator.pyx) of a non-negative integer seed below 2^32
 * with no spawn key: its entropy is the one 32-bit word `seed`, the pool 4 words. */
#define SS_POOL 4
#define SS_INIT_A 0x43b0d7e5u
#define SS_MULT_A 0x931e8875u
#define SS_INIT_B 0x8b51f9ddu
#define SS_MULT_B 0x58f38dedu
#define SS_MIX_L 0xca01f9ddu
#define SS_MIX_R 0x4973f715u
#define SS_XSHIFT 16

static uint32_t ss_hashmix(uint32_t value, uint32_t *hash_const)
{
    value ^= *hash_const;
    *hash_const *= SS_MULT_A;
    value *= *hash_const;
    value ^= value >> SS_XSHIFT;
    return value;
}

static uint32_t ss_mix(uint32_t x, uint32_t y)
{
    uint32_t r = SS_MIX_L * x - SS_MIX_R * y;
    r ^= r >> SS_XSHIFT;
    return r;
}

/* generate_state(4, uint64) of SeedSequence(seed). */
static void seed_sequence_state(uint32_t seed, uint64_t out[4])
{
    uint32_t pool[SS_POOL], hash_const = SS_INIT_A;
    for (int i = 0; i < SS_POOL; ++i) pool[i] = ss_hashmix(i == 0 ? seed : 0u, &hash_const);
    for (int src = 0; src < SS_POOL; ++src)
        for (int dst = 0; dst < SS_POOL; ++dst)
            if (src != dst) pool[dst] = ss_mix(pool[dst], ss_hashmix(pool[src], &hash_const));
    uint32_t words[8], h = SS_INIT_B;
    for (int i = 0; i < 8; ++i) {
        uint32_t v = pool[i % SS_POOL];
        v ^= h;
        h *= SS_MULT_B;
        v *= h;
        v ^= v >> SS_XSHIFT;
        words[i] = v;
    }
    for (int i = 0; i < 4; ++i) out[i] = (uint64_t)words[2 * i] | ((uint64_t)words[2 * i + 1] << 32);
}

/* PCG64 (XSL-RR 128/64, numpy's default bit generator). */
typedef unsigned __int128 u128;
typedef struct {
    u128 state, inc;
} Pcg64;

static const u128 PCG_MULT = ((u128)0x2360ed051fc65da4ull << 64) | 0x4385df649fccf645ull;

static void pcg64_step(Pcg64 *g) { g->state = g->state * PCG_MULT + g->inc; }

static void pcg64_seed(Pcg64 *g, uint32_t seed)
{
    uint64_t v[4];
    seed_sequence_state(seed, v);
    const u128 initstate = ((u128)v[0] << 64) | v[1], initseq = ((u128)v[2] << 64) | v[3];
    g->state = 0;
    g->inc = (initseq << 1) | 1u;
    pcg64_step(g);
    g->state += initstate;
    pcg64_step(g);
}

static uint64_t pcg64_next(Pcg64 *g)
{
    pcg64_step(g);
    const uint64_t hi = (uint64_t)(g->state >> 64), lo = (uint64_t)g->state;
    const unsigned rot = (unsigned)(hi >> 58);
    const uint64_t x = hi ^ lo;
    return (x >> rot) | (x << ((64u - rot) & 63u));
}

/* Generator.uniform(low, high): low + (high - low) * next_double. */
static double pcg64_uniform(Pcg64 *g, double low, double high)
{
    const double u = (double)(pcg64_next(g) >> 11) * (1.0 / 9007199254740992.0);
    return low + (high - low) * u;
}

/* ==================================================================== road */
/* In-place radix-2 complex FFT of n = 2^k points (re, im), exp(+2 pi i j k / n) (inverse
 * direction, unnormalised). Twiddles from cos/sin of each angle. */
static void fft_inverse(double *re, double *im, size_t n)
{
    for (size_t i = 1, j = 0; i < n; ++i) {
        size_t bit = n >> 1;
        for (; j & bit; bit >>= 1) j ^= bit;
        j ^= bit;
        if (i < j) {
            double t = re[i]; re[i] = re[j]; re[j] = t;
            t = im[i]; im[i] = im[j]; im[j] = t;
        }
    }
    for (size_t len = 2; len <= n; len <<= 1) {
        const size_t half = len >> 1, stride = n / len;
        for (size_t k = 0; k < half; ++k) {
            const double ang = 2.0 * M_PI * (double)(k * stride) / (double)n;
            const double wr = cos(ang), wi = sin(ang);
            for (size_t s = k; s < n; s += len) {
                const size_t t = s + half;
                const double xr = re[t] * wr - im[t] * wi, xi = re[t] * wi + im[t] * wr;
                re[t] = re[s] - xr;
                im[t] = im[s] - xi;
                re[s] += xr;
                im[s] += xi;
            }
        }
    }
}

/* np.fft.irfft(X, n) of the n/2 + 1 lines X (imaginary parts of lines 0 and n/2 ignored),
 * into out[0..n-1]. 0 if out of memory. */
static int irfft(const double *xr, const double *xi, size_t n, double *out)
{
    double *re = malloc(sizeof(double) * n), *im = malloc(sizeof(double) * n);
    if (!re || !im) {
        free(re);
        free(im);
        return 0;
    }
    const size_t h = n / 2;
    re[0] = xr[0];
    im[0] = 0.0;
    re[h] = xr[h];
    im[h] = 0.0;
    for (size_t j = 1; j < h; ++j) {
        re[j] = xr[j];
        im[j] = xi[j];
        re[n - j] = xr[j];
        im[n - j] = -xi[j];
    }
    fft_inverse(re, im, n);
    const double f = 1.0 / (double)n;
    for (size_t k = 0; k < n; ++k) out[k] = re[k] * f;
    free(re);
    free(im);
    return 1;
}

typedef struct {
    double *left, *right; /* VR_N_SAMPLES + 1 heights: one period closed by its first sample */
    double period;        /* m */
} Road;

/* RoadProfile(RoadParams(road_class, seed, track_m, coherence_decay)). 0 if out of memory. */
static int road_make(Road *road, int road_class, uint32_t seed, double track, double decay)
{
    const size_t n = VR_N_SAMPLES, nl = n / 2 + 1;
    double *buf = calloc(6 * nl, sizeof(double));
    road->left = malloc(sizeof(double) * (n + 1));
    road->right = malloc(sizeof(double) * (n + 1));
    if (!buf || !road->left || !road->right) {
        free(buf);
        free(road->left);
        free(road->right);
        road->left = road->right = NULL;
        return 0;
    }
    double *lr = buf, *li = buf + nl, *rr = buf + 2 * nl, *ri = buf + 3 * nl;
    double *phase_l = buf + 4 * nl, *phase_w = buf + 5 * nl;
    const double dn = 1.0 / ((double)n * VR_DX), gd = VR_GD_N0[road_class - 1];
    Pcg64 g;
    pcg64_seed(&g, seed);
    for (size_t k = 0; k < nl; ++k) phase_l[k] = pcg64_uniform(&g, 0.0, 2.0 * M_PI);
    for (size_t k = 0; k < nl; ++k) phase_w[k] = pcg64_uniform(&g, 0.0, 2.0 * M_PI);
    const double scale = (double)n / 2.0;
    for (size_t k = 0; k < nl; ++k) {
        const double nk = (double)k * dn;
        double amp = 0.0;
        if (nk >= VR_N_MIN && nk <= VR_N_MAX)
            amp = sqrt(2.0 * (gd * pow(nk / VR_N0, -2.0)) * dn);
        const double xlr = amp * cos(phase_l[k]), xli = amp * sin(phase_l[k]);
        const double xwr = amp * cos(phase_w[k]), xwi = amp * sin(phase_w[k]);
        const double gamma = exp(-decay * nk * track), w = sqrt(1.0 - gamma * gamma);
        lr[k] = xlr * scale;
        li[k] = xli * scale;
        rr[k] = (gamma * xlr + w * xwr) * scale;
        ri[k] = (gamma * xli + w * xwi) * scale;
    }
    const int ok = irfft(lr, li, n, road->left) && irfft(rr, ri, n, road->right);
    free(buf);
    if (!ok) {
        free(road->left);
        free(road->right);
        road->left = road->right = NULL;
        return 0;
    }
    road->left[n] = road->left[0];
    road->right[n] = road->right[0];
    road->period = (double)n * VR_DX;
    return 1;
}

static void road_free(Road *road)
{
    free(road->left);
    free(road->right);
    road->left = road->right = NULL;
}

/* np.mod(a, b) for b > 0. */
static double py_mod(double a, double b)
{
    double m = fmod(a, b);
    if (m != 0.0) {
        if ((b < 0) != (m < 0)) m += b;
    } else {
        m = copysign(0.0, b);
    }
    return m;
}

/* RoadProfile.taper(s). */
static double road_taper(double s)
{
    if (VR_RAMP == 0.0) return s >= VR_LEAD_IN ? 1.0 : 0.0;
    double u = (s - VR_LEAD_IN) / VR_RAMP;
    u = u < 0.0 ? 0.0 : u > 1.0 ? 1.0 : u;
    return 0.5 - 0.5 * cos(M_PI * u);
}

/* np.interp(x, arange(n + 1) * dx (last: period), y) for x in [0, period]. */
static double road_interp(const Road *road, const double *y, double x)
{
    const size_t n = VR_N_SAMPLES;
    const double x_last = road->period;
    if (x >= x_last) return y[n];
    if (x <= 0.0) return y[0];
    size_t j = (size_t)(x / VR_DX);
    if (j > n - 1) j = n - 1;
    while (j > 0 && (double)j * VR_DX > x) --j;
    while (j + 1 < n && (double)(j + 1) * VR_DX <= x) ++j;
    const double xj = (double)j * VR_DX, xj1 = j + 1 == n ? x_last : (double)(j + 1) * VR_DX;
    const double slope = (y[j + 1] - y[j]) / (xj1 - xj);
    double r = slope * (x - xj) + y[j];
    if (isnan(r)) r = slope * (x - xj1) + y[j + 1];
    return r;
}

/* ==================================================================== small linear algebra */
/* c = a b, all n x n row-major. */
static void mat_mul(const double *a, const double *b, double *c, int n)
{
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            double s = 0.0;
            for (int k = 0; k < n; ++k) s += a[i * n + k] * b[k * n + j];
            c[i * n + j] = s;
        }
}

/* Solve a x = b in place (a: n x n, b: n x m, row-major), LU with partial pivoting.
 * 0 if a is singular. */
static int lu_solve(double *a, double *b, int n, int m)
{
    for (int k = 0; k < n; ++k) {
        int p = k;
        for (int i = k + 1; i < n; ++i)
            if (fabs(a[i * n + k]) > fabs(a[p * n + k])) p = i;
        if (a[p * n + k] == 0.0) return 0;
        if (p != k) {
            for (int j = 0; j < n; ++j) {
                double t = a[k * n + j]; a[k * n + j] = a[p * n + j]; a[p * n + j] = t;
            }
            for (int j = 0; j < m; ++j) {
                double t = b[k * m + j]; b[k * m + j] = b[p * m + j]; b[p * m + j] = t;
            }
        }
        for (int i = k + 1; i < n; ++i) {
            const double f = a[i * n + k] / a[k * n + k];
            if (f == 0.0) continue;
            for (int j = k; j < n; ++j) a[i * n + j] -= f * a[k * n + j];
            for (int j = 0; j < m; ++j) b[i * m + j] -= f * b[k * m + j];
        }
    }
    for (int k = n - 1; k >= 0; --k)
        for (int j = 0; j < m; ++j) {
            double s = b[k * m + j];
            for (int i = k + 1; i < n; ++i) s -= a[k * n + i] * b[i * m + j];
            b[k * m + j] = s / a[k * n + k];
        }
    return 1;
}

/* expm(a), a: n x n (n <= NAUG), into e. Higham (2005), "The scaling and squaring method
 * for the matrix exponential revisited": the diagonal Pade approximant of degree 3, 5, 7, 9
 * or 13 chosen by the 1-norm, degree 13 after scaling by 2^-s, then s squarings.
 * 0 if out of memory or the denominator is singular (non-finite input). */
static int expm(const double *a, double *e, int n)
{
    static const int DEGREES[5] = {3, 5, 7, 9, 13};
    static const double THETA[5] = {1.495585217958292e-2, 2.539398330063230e-1,
                                    9.504178996162932e-1, 2.097847961257068e0,
                                    5.371920351148152e0};
    const size_t nn = (size_t)n * (size_t)n;
    double norm = 0.0;
    for (int j = 0; j < n; ++j) {
        double s = 0.0;
        for (int i = 0; i < n; ++i) s += fabs(a[i * n + j]);
        if (s > norm) norm = s;
    }
    if (!isfinite(norm)) return 0;
    int m = 13, sq = 0;
    for (int k = 0; k < 4; ++k)
        if (norm <= THETA[k]) {
            m = DEGREES[k];
            break;
        }
    if (m == 13 && norm > THETA[4]) sq = (int)ceil(log2(norm / THETA[4]));
    double *w = malloc(sizeof(double) * nn * 8);
    if (!w) return 0;
    double *x = w, *a2 = w + nn, *a4 = w + 2 * nn, *a6 = w + 3 * nn, *u = w + 4 * nn,
           *v = w + 5 * nn, *t = w + 6 * nn, *t2 = w + 7 * nn;
    const double scale = ldexp(1.0, -sq);
    for (size_t i = 0; i < nn; ++i) x[i] = a[i] * scale;
    /* Pade coefficients b_j = (2m - j)! m! / ((2m)! j! (m - j)!), b_0 = 1 */
    double b[14];
    b[0] = 1.0;
    for (int j = 0; j < m; ++j) b[j + 1] = b[j] * (double)(m - j) / ((double)(2 * m - j) * (j + 1.0));
    mat_mul(x, x, a2, n);
    mat_mul(a2, a2, a4, n);
    mat_mul(a4, a2, a6, n);
    memset(u, 0, sizeof(double) * nn);
    memset(v, 0, sizeof(double) * nn);
    if (m == 13) {
        /* U = X [A6 (b13 A6 + b11 A4 + b9 A2) + b7 A6 + b5 A4 + b3 A2 + b1 I]
         * V = A6 (b12 A6 + b10 A4 + b8 A2) + b6 A6 + b4 A4 + b2 A2 + b0 I */
        for (size_t i = 0; i < nn; ++i) t[i] = b[13] * a6[i] + b[11] * a4[i] + b[9] * a2[i];
        mat_mul(a6, t, t2, n);
        for (size_t i = 0; i < nn; ++i) t2[i] += b[7] * a6[i] + b[5] * a4[i] + b[3] * a2[i];
        for (int i = 0; i < n; ++i) t2[i * n + i] += b[1];
        mat_mul(x, t2, u, n);
        for (size_t i = 0; i < nn; ++i) t[i] = b[12] * a6[i] + b[10] * a4[i] + b[8] * a2[i];
        mat_mul(a6, t, v, n);
        for (size_t i = 0; i < nn; ++i) v[i] += b[6] * a6[i] + b[4] * a4[i] + b[2] * a2[i];
        for (int i = 0; i < n; ++i) v[i * n + i] += b[0];
    } else {
        /* powers A^0, A^2, A^4, A^6, A^8 */
        double *p8 = t;
        mat_mul(a4, a4, p8, n);
        const double *pw[5] = {NULL, a2, a4, a6, p8};
        for (size_t i = 0; i < nn; ++i) t2[i] = 0.0;
        for (int k = m / 2; k >= 1; --k)
            for (size_t i = 0; i < nn; ++i) {
                t2[i] += b[2 * k + 1] * pw[k][i];
                v[i] += b[2 * k] * pw[k][i];
            }
        for (int i = 0; i < n; ++i) {
            t2[i * n + i] += b[1];
            v[i * n + i] += b[0];
        }
        mat_mul(x, t2, u, n);
    }
    /* (V - U) E = (V + U) */
    for (size_t i = 0; i < nn; ++i) {
        t[i] = v[i] - u[i];
        e[i] = v[i] + u[i];
    }
    int ok = lu_solve(t, e, n, n);
    for (int k = 0; ok && k < sq; ++k) {
        mat_mul(e, e, t, n);
        memcpy(e, t, sizeof(double) * nn);
    }
    free(w);
    return ok;
}

/* ==================================================================== the full car */
typedef struct {
    double phi[NX][NX], g_r0[NX][4], g_r1[NX][4], g_f[NX][6];
} Disc;

struct SmModel {
    double params[SM_N_PARAMETERS];
    double a[NX][NX], b[NX][NU];
    double skin[6][3];
    double kt[4], ct[4], tyre_static[4], f_static[6];
    double speed, h, wheelbase, xs, ys, zs;
    Road road;
    Disc std;
    Disc *cache; /* N_CACHE entries */
    double cache_key[N_CACHE];
    int n_cache;
    /* state */
    double time, x[NX], f[6], r[4], rdot[4];
    char origin[160];
};

/* discretise(A, B, h) of full_car.py. 0 if out of memory. */
static int discretise(const SmModel *sm, double h, Disc *d)
{
    double *aug = calloc((size_t)NAUG * NAUG, sizeof(double));
    double *ex = malloc(sizeof(double) * NAUG * NAUG);
    if (!aug || !ex) {
        free(aug);
        free(ex);
        return 0;
    }
    for (int i = 0; i < NX; ++i) {
        for (int j = 0; j < NX; ++j) aug[i * NAUG + j] = sm->a[i][j] * h;
        for (int j = 0; j < NU; ++j) aug[i * NAUG + NX + j] = sm->b[i][j] * h;
    }
    for (int j = 0; j < NU; ++j) aug[(NX + j) * NAUG + NX + NU + j] = 1.0 * h;
    const int ok = expm(aug, ex, NAUG);
    if (ok) {
        for (int i = 0; i < NX; ++i) {
            const double *row = ex + i * NAUG;
            for (int j = 0; j < NX; ++j) d->phi[i][j] = row[j];
            for (int j = 0; j < 4; ++j) {
                const double rate = (row[NX + 4 + j] + row[NX + NU + j]) / h;
                d->g_r0[i][j] = row[NX + j] - rate;
                d->g_r1[i][j] = rate;
            }
            for (int j = 0; j < 6; ++j) d->g_f[i][j] = row[NX + 8 + j];
        }
    }
    free(aug);
    free(ex);
    return ok;
}

/* The road under the four wheels at time t (fl, fr, rl, rr). */
static void road_at(const SmModel *sm, double t, double out[4])
{
    const double s_front = VR_LEAD_IN + sm->speed * t;
    const double s[2] = {s_front, s_front - sm->wheelbase};
    for (int axle = 0; axle < 2; ++axle) {
        const double w = road_taper(s[axle]), sm_ = py_mod(s[axle], sm->road.period);
        out[2 * axle] = road_interp(&sm->road, sm->road.left, sm_) * w;
        out[2 * axle + 1] = road_interp(&sm->road, sm->road.right, sm_) * w;
    }
}

/* second_order_matrices, state_space, seat_kinematics and static_tyre_loads of full_car.py. */
static int build_matrices(SmModel *sm, char *err, size_t n_err)
{
    const double *p = sm->params;
    const double a_m = p[SM_PAR_VEHICLE_A], b_m = p[SM_PAR_VEHICLE_B];
    const double xc[4] = {a_m, a_m, -b_m, -b_m};
    const double yc[4] = {p[SM_PAR_VEHICLE_TRACK_FRONT] / 2.0, -p[SM_PAR_VEHICLE_TRACK_FRONT] / 2.0,
                          p[SM_PAR_VEHICLE_TRACK_REAR] / 2.0, -p[SM_PAR_VEHICLE_TRACK_REAR] / 2.0};
    const double ks[4] = {p[SM_PAR_VEHICLE_K_SUSP_FRONT], p[SM_PAR_VEHICLE_K_SUSP_FRONT],
                          p[SM_PAR_VEHICLE_K_SUSP_REAR], p[SM_PAR_VEHICLE_K_SUSP_REAR]};
    const double cs[4] = {p[SM_PAR_VEHICLE_C_SUSP_FRONT], p[SM_PAR_VEHICLE_C_SUSP_FRONT],
                          p[SM_PAR_VEHICLE_C_SUSP_REAR], p[SM_PAR_VEHICLE_C_SUSP_REAR]};
    const double kt[4] = {p[SM_PAR_VEHICLE_K_TYRE_FRONT], p[SM_PAR_VEHICLE_K_TYRE_FRONT],
                          p[SM_PAR_VEHICLE_K_TYRE_REAR], p[SM_PAR_VEHICLE_K_TYRE_REAR]};
    const double ct[4] = {p[SM_PAR_VEHICLE_C_TYRE_FRONT], p[SM_PAR_VEHICLE_C_TYRE_FRONT],
                          p[SM_PAR_VEHICLE_C_TYRE_REAR], p[SM_PAR_VEHICLE_C_TYRE_REAR]};
    const double mu[4] = {p[SM_PAR_VEHICLE_UNSPRUNG_MASS_FRONT], p[SM_PAR_VEHICLE_UNSPRUNG_MASS_FRONT],
                          p[SM_PAR_VEHICLE_UNSPRUNG_MASS_REAR], p[SM_PAR_VEHICLE_UNSPRUNG_MASS_REAR]};
    const double mass[NQ] = {p[SM_PAR_VEHICLE_SPRUNG_MASS], p[SM_PAR_VEHICLE_I_ROLL],
                             p[SM_PAR_VEHICLE_I_PITCH], mu[0], mu[1], mu[2], mu[3]};
    const double xs = p[SM_PAR_SEAT_POS_X], ys = p[SM_PAR_SEAT_POS_Y], zs = p[SM_PAR_SEAT_POS_Z];
    double t[4][3];
    for (int i = 0; i < 4; ++i) {
        t[i][0] = 1.0;
        t[i][1] = yc[i];
        t[i][2] = -xc[i];
    }
    double c[NQ][NQ], k[NQ][NQ], e[NQ][NU];
    const double *spring[2] = {cs, ks}, *tyre[2] = {ct, kt};
    for (int which = 0; which < 2; ++which) {
        double (*out)[NQ] = which == 0 ? c : k;
        const double *s = spring[which], *ty = tyre[which];
        memset(out, 0, sizeof(double) * NQ * NQ);
        for (int r = 0; r < 3; ++r)
            for (int col = 0; col < 3; ++col) {
                double v = 0.0;
                for (int i = 0; i < 4; ++i) v += (t[i][r] * s[i]) * t[i][col];
                out[r][col] = v;
            }
        for (int r = 0; r < 3; ++r)
            for (int i = 0; i < 4; ++i) {
                out[r][3 + i] = -t[i][r] * s[i];
                out[3 + i][r] = -s[i] * t[i][r];
            }
        for (int i = 0; i < 4; ++i) out[3 + i][3 + i] = s[i] + ty[i];
    }
    memset(e, 0, sizeof e);
    for (int i = 0; i < 4; ++i) {
        e[3 + i][i] = kt[i];
        e[3 + i][4 + i] = ct[i];
    }
    e[0][10] = 1.0;
    e[1][9] = -zs;
    e[1][10] = ys;
    e[1][11] = 1.0;
    e[2][8] = zs;
    e[2][10] = -xs;
    e[2][12] = 1.0;
    memset(sm->a, 0, sizeof sm->a);
    memset(sm->b, 0, sizeof sm->b);
    for (int i = 0; i < NQ; ++i) {
        const double minv = 1.0 / mass[i];
        sm->a[i][NQ + i] = 1.0;
        for (int j = 0; j < NQ; ++j) {
            sm->a[NQ + i][j] = -minv * k[i][j];
            sm->a[NQ + i][NQ + j] = -minv * c[i][j];
        }
        for (int j = 0; j < NU; ++j) sm->b[NQ + i][j] = minv * e[i][j];
    }
    const double skin[6][3] = {{0.0, 0.0, zs}, {0.0, -zs, 0.0}, {1.0, ys, -xs},
                               {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}, {0.0, 0.0, 0.0}};
    memcpy(sm->skin, skin, sizeof skin);
    /* static tyre loads: K q = -g [m_s, 0, 0, m_u...] + E u_static */
    const double fz = p[SM_PAR_SEAT_F_STATIC_Z];
    double kk[NQ * NQ], f[NQ];
    for (int i = 0; i < NQ; ++i) {
        for (int j = 0; j < NQ; ++j) kk[i * NQ + j] = k[i][j];
        f[i] = -VR_G * (i == 0 ? mass[0] : i < 3 ? 0.0 : mass[i]) + e[i][10] * fz;
    }
    if (!lu_solve(kk, f, NQ, 1)) {
        snprintf(err, n_err, "the stiffness matrix is singular");
        return 0;
    }
    for (int i = 0; i < 4; ++i) {
        const double kt_i = k[3 + i][3 + i] - ks[i];
        sm->tyre_static[i] = -kt_i * f[3 + i];
        sm->kt[i] = kt[i];
        sm->ct[i] = ct[i];
    }
    memset(sm->f_static, 0, sizeof sm->f_static);
    sm->f_static[2] = fz;
    sm->speed = p[SM_PAR_VEHICLE_SPEED];
    sm->h = p[SM_PAR_SOLVER_DT];
    sm->wheelbase = a_m + b_m;
    sm->xs = xs;
    sm->ys = ys;
    sm->zs = zs;
    return 1;
}

SmModel *sm_model_new(const char *resources, const double *params, const SmLog *log,
                      char *err, size_t n_err, int *code)
{
    (void)resources;
    (void)log;
    *code = SM_FAILED;
    SmModel *sm = calloc(1, sizeof *sm);
    if (!sm || !(sm->cache = malloc(sizeof(Disc) * N_CACHE))) {
        snprintf(err, n_err, "out of memory");
        if (sm) free(sm);
        return NULL;
    }
    memcpy(sm->params, params, sizeof sm->params);
    const int road_class = (int)params[SM_PAR_ROAD_CLASS];
    const double seed = params[SM_PAR_ROAD_SEED];
    if (road_class < 1 || road_class > VR_N_CLASSES || !(seed >= 0 && seed <= 4294967295.0)) {
        snprintf(err, n_err, "road.class %d or road.seed out of range", road_class);
        sm_model_free(sm);
        return NULL;
    }
    if (!build_matrices(sm, err, n_err)) {
        sm_model_free(sm);
        return NULL;
    }
    const double track = 0.5 * (params[SM_PAR_VEHICLE_TRACK_FRONT] + params[SM_PAR_VEHICLE_TRACK_REAR]);
    if (!road_make(&sm->road, road_class, (uint32_t)seed, track,
                   params[SM_PAR_ROAD_COHERENCE_DECAY])) {
        snprintf(err, n_err, "out of memory (road)");
        sm_model_free(sm);
        return NULL;
    }
    if (!discretise(sm, sm->h, &sm->std)) {
        snprintf(err, n_err, "cannot discretise the vehicle for solver.dt = %g s", sm->h);
        sm_model_free(sm);
        return NULL;
    }
    snprintf(sm->origin, sizeof sm->origin, "7-DOF full car, road class %c, seed %u",
             'A' + road_class - 1, (unsigned)seed);
    sm_model_reset(sm, log, err, n_err);
    *code = SM_OK;
    return sm;
}

void sm_model_free(SmModel *sm)
{
    if (!sm) return;
    road_free(&sm->road);
    free(sm->cache);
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
    memset(sm->x, 0, sizeof sm->x);
    memcpy(sm->f, sm->f_static, sizeof sm->f);
    road_at(sm, 0.0, sm->r);
    memset(sm->rdot, 0, sizeof sm->rdot);
    return SM_OK;
}

/* Python's round(h, 12) (correctly rounded both ways, as glibc's and mingw's printf and
 * strtod are). */
static double round12(double h)
{
    char buf[64];
    sm_fmt(buf, sizeof buf, "%.12f", h);
    return sm_strtod(buf, NULL);
}

/* FullCarModel._disc(h): the cached discretisation for a step other than solver.dt. */
static const Disc *disc_for(SmModel *sm, double h)
{
    const double key = round12(h);
    for (int i = 0; i < sm->n_cache; ++i)
        if (sm->cache_key[i] == key) return &sm->cache[i];
    if (sm->n_cache >= N_CACHE) sm->n_cache = 0;
    Disc *d = &sm->cache[sm->n_cache];
    if (!discretise(sm, h, d)) return NULL;
    sm->cache_key[sm->n_cache++] = key;
    return d;
}

int sm_model_step(SmModel *sm, const double *inputs, double dt, const SmLog *log, char *err,
                  size_t n_err)
{
    (void)log;
    if (!(isfinite(dt) && dt > 0.0)) {
        snprintf(err, n_err, "dt_s must be finite and > 0");
        return SM_FAILED;
    }
    double df[6];
    for (int i = 0; i < 6; ++i) df[i] = inputs[i] - sm->f_static[i];
    const double h = sm->h;
    const double n_full_d = floor(dt / h + 1e-9);
    long n_full = (long)n_full_d;
    double rest = dt - n_full_d * h;
    if (rest < 1e-9 * h && n_full > 0) rest = 0.0;
    const long n_steps = n_full + (rest > 0.0 ? 1 : 0);
    double x[NX], r0[4], rdot[4];
    memcpy(x, sm->x, sizeof x);
    memcpy(r0, sm->r, sizeof r0);
    memcpy(rdot, sm->rdot, sizeof rdot);
    const double t0 = sm->time;
    double cum = 0.0, t_end = t0;
    for (long i = 0; i < n_steps; ++i) {
        const double hi = i < n_full ? h : rest;
        cum += hi;
        const double ti = i == n_steps - 1 ? t0 + dt : t0 + cum;
        const Disc *d = hi == h ? &sm->std : disc_for(sm, hi);
        if (!d) {
            snprintf(err, n_err, "cannot discretise the vehicle for a step of %.17g s", hi);
            return SM_FAILED;
        }
        double r1[4], xn[NX];
        road_at(sm, ti, r1);
        for (int k = 0; k < NX; ++k) {
            double a = 0.0, b0 = 0.0, b1 = 0.0, bf = 0.0;
            for (int j = 0; j < NX; ++j) a += d->phi[k][j] * x[j];
            for (int j = 0; j < 4; ++j) {
                b0 += d->g_r0[k][j] * r0[j];
                b1 += d->g_r1[k][j] * r1[j];
            }
            for (int j = 0; j < 6; ++j) bf += d->g_f[k][j] * df[j];
            xn[k] = ((a + b0) + b1) + bf;
        }
        memcpy(x, xn, sizeof x);
        for (int j = 0; j < 4; ++j) {
            rdot[j] = (r1[j] - r0[j]) / hi;
            r0[j] = r1[j];
        }
        t_end = ti;
    }
    for (int k = 0; k < NX; ++k)
        if (!isfinite(x[k])) {
            char t[48];
            sm_fmt(t, sizeof t, "%.6g", t_end);
            snprintf(err, n_err, "vehicle state became non-finite at t = %s s", t);
            return SM_UNSTABLE;
        }
    memcpy(sm->f, inputs, sizeof sm->f);
    memcpy(sm->x, x, sizeof x);
    memcpy(sm->r, r0, sizeof r0);
    memcpy(sm->rdot, rdot, sizeof rdot);
    sm->time = t_end;
    return SM_OK;
}

void sm_model_outputs(const SmModel *sm, double *out)
{
    double u[NU], qdd[NQ];
    for (int j = 0; j < 4; ++j) {
        u[j] = sm->r[j];
        u[4 + j] = sm->rdot[j];
    }
    for (int j = 0; j < 6; ++j) u[8 + j] = sm->f[j] - sm->f_static[j];
    for (int i = 0; i < NQ; ++i) {
        double ax = 0.0, bu = 0.0;
        for (int j = 0; j < NX; ++j) ax += sm->a[NQ + i][j] * sm->x[j];
        for (int j = 0; j < NU; ++j) bu += sm->b[NQ + i][j] * u[j];
        qdd[i] = ax + bu;
    }
    const double *q = sm->x, *qd = sm->x + NQ;
    for (int i = 0; i < 6; ++i)
        out[i] = (sm->skin[i][0] * qdd[0] + sm->skin[i][1] * qdd[1]) + sm->skin[i][2] * qdd[2];
    out[6] = q[0];
    out[7] = q[1];
    out[8] = q[2];
    out[9] = qdd[0];
    for (int i = 0; i < 4; ++i) {
        out[10 + i] = q[3 + i];
        out[14 + i] = sm->r[i];
        out[18 + i] = sm->tyre_static[i] -
                      (sm->kt[i] * (q[3 + i] - sm->r[i]) + sm->ct[i] * (qd[3 + i] - sm->rdot[i]));
    }
    out[22] = (q[0] + sm->ys * q[1]) - sm->xs * q[2];
}

/* State: STATE_DOUBLES doubles, time, x (14), held seat load (6), road (4), road rate (4):
 * FullCarModel.get_state's layout. */
size_t sm_plain_state_doubles(void) { return STATE_DOUBLES; }

void sm_plain_pack(const SmModel *sm, double *v)
{
    v[0] = sm->time;
    memcpy(v + 1, sm->x, sizeof sm->x);
    memcpy(v + 1 + NX, sm->f, sizeof sm->f);
    memcpy(v + 7 + NX, sm->r, sizeof sm->r);
    memcpy(v + 11 + NX, sm->rdot, sizeof sm->rdot);
}

void sm_plain_unpack(SmModel *sm, const double *v)
{
    sm->time = v[0];
    memcpy(sm->x, v + 1, sizeof sm->x);
    memcpy(sm->f, v + 1 + NX, sizeof sm->f);
    memcpy(sm->r, v + 7 + NX, sizeof sm->r);
    memcpy(sm->rdot, v + 11 + NX, sizeof sm->rdot);
}

/* ==================================================================== test exports */
/* numpy.random.default_rng(seed).uniform(low, high, n) into out; 0 on success. */
SM_EXPORT int seatmodel_rng_uniform(uint32_t seed, double low, double high, size_t n,
                                    double *out)
{
    if (!out) return -1;
    Pcg64 g;
    pcg64_seed(&g, seed);
    for (size_t i = 0; i < n; ++i) out[i] = pcg64_uniform(&g, low, high);
    return 0;
}

/* The untapered periodic road tracks of RoadProfile (left, right: VR_N_SAMPLES values
 * each) for road class 1..8, seed, track width (m) and coherence decay; 0 on success. */
SM_EXPORT int seatmodel_road_tracks(int road_class, uint32_t seed, double track, double decay,
                                    double *left, double *right)
{
    if (road_class < 1 || road_class > VR_N_CLASSES || !left || !right) return -1;
    Road road;
    if (!road_make(&road, road_class, seed, track, decay)) return -1;
    memcpy(left, road.left, sizeof(double) * VR_N_SAMPLES);
    memcpy(right, road.right, sizeof(double) * VR_N_SAMPLES);
    road_free(&road);
    return 0;
}

/* expm of an n x n row-major matrix (n <= 42), 0 on success: compared with scipy. */
SM_EXPORT int seatmodel_expm(const double *a, double *e, int n)
{
    if (!a || !e || n < 1 || n > NAUG) return -1;
    return expm(a, e, n) ? 0 : -1;
}
