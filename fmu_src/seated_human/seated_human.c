/* SeatedHuman: the seated occupant over libmujoco, the model side of the FMU (model.h).
 *
 * Reads the resource files of docs/native_fmu.md from <resources>/models: index.txt picks
 * <base> for the three enumeration parameters, <base>.par fills the "@@" slots of
 * <base>.xml, the text is compiled with mj_loadXML through a VFS buffer, <base>.out is the
 * output program and <base>.settled the settled state at the default parameters. Settling,
 * stepping, the instability check and the outputs repeat seatmodel/simulator.py
 * (Simulator._settle, advance, check, OutputMap.outputs_row) call for call, so that both
 * runtimes give bit-identical numbers (compiled with -ffp-contract=off: no fused
 * multiply-add).
 *
 * No allocation per step: everything is sized when the model is compiled.
 */
#define _GNU_SOURCE
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1 /* mingw's correctly rounded printf and strtod */
#endif
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "mujoco_api.h" /* <mujoco/mujoco.h>; on win64, MuJoCo through a table (platform.c) */
#include "platform.h"

#define N_DRIVE 6                 /* seat-base drive actuators = ctrl[0..5], one per input */
#define STATE_SPEC mjSTATE_INTEGRATION
#define SETTLED_MAGIC "SMSETTL1"

#if SM_N_INPUTS != N_DRIVE
#error "the six seat inputs drive the six dofs of the seat base"
#endif

/* Names in the MJCF the settling algorithm uses (config.h, from seatmodel/simulator.py). */
static const char SEAT_JOINT[] = SM_BASE_JOINT;
static const char OCCUPANT_JOINT[] = SM_OCCUPANT_JOINT;
static const char *const SETPOINT_PREFIXES[] = SM_SETPOINT_PREFIXES;

/* ==================================================================== MuJoCo errors */
/* A MuJoCo error longjmps from the log handler, through MuJoCo's frames, back to
 * run_guarded. linux64: glibc's longjmp restores the registers (as for any C library).
 * win64: mingw's setjmp is msvcrt's _setjmp with this frame, and its longjmp unwinds the
 * stack to it, the Windows way (RtlUnwindEx over the x64 unwind data that every function
 * has: MSVC's mujoco.dll frames and mingw's alike, GCC emits SEH unwind data), so MuJoCo's
 * frames are left as its own error handling would leave them. Tested under wine with the
 * MuJoCo-error test hook (tests/fmu/test_win64.py).
 * tls_guard is __thread: native TLS on Linux, GCC's emulated TLS (in the statically
 * linked libgcc, over TlsAlloc) with mingw. */
typedef struct Guard {
    jmp_buf jump;
    const SmLog *log;
    struct Guard *outer;    /* guard of an enclosing call on this thread, if any */
    mjfLogHandler previous; /* thread-local handler to restore */
    char message[sizeof(((mjLogMessage *)0)->subject) + 128]; /* func: subject */
} Guard;

static __thread Guard *tls_guard; /* innermost active guard of this thread */

/* "<func>: <subject>" as MuJoCo's own handlers print it (func unless already there). */
static void log_text(const mjLogMessage *msg, char *out, size_t n)
{
    const char *func = msg->func;
    const size_t k = func ? strlen(func) : 0;
    if (k && !(strncmp(msg->subject, func, k) == 0 && msg->subject[k] == ':'))
        snprintf(out, n, "%s: %s", func, msg->subject);
    else
        snprintf(out, n, "%s", msg->subject);
}

/* MuJoCo's log handler while a guard is active: an error jumps back to run_guarded (the
 * default handler would exit the process), a warning goes to the FMU's logger. */
static void guard_handler(const mjLogMessage *msg)
{
    Guard *g = tls_guard;
    if (!g || !msg) return;
    if (msg->level >= mjLOG_ERROR) {
        log_text(msg, g->message, sizeof g->message);
        longjmp(g->jump, 1);
    }
    if (msg->level == mjLOG_WARNING && g->log && g->log->log) {
        char text[sizeof g->message + 32];
        memcpy(text, "MuJoCo warning: ", 17);
        log_text(msg, text + 16, sizeof text - 16);
        g->log->log(g->log->ctx, 1 /* fmi2Warning */, text);
    }
}

typedef int (*GuardedFn)(void *arg, char *err, size_t n_err);

/* fn(arg) with the guard installed; SM_MUJOCO_ERROR (MuJoCo's message in err) if MuJoCo
 * reported an error. The caller repairs what the interrupted call left behind. */
static int run_guarded(const SmLog *log, GuardedFn fn, void *arg, char *err, size_t n_err)
{
    Guard g;
    g.log = log;
    g.outer = tls_guard;
    g.message[0] = 0;
    tls_guard = &g;
    g.previous = _mjPRIVATE_setTlsLogHandler(guard_handler);
    volatile int rc = SM_MUJOCO_ERROR;
    if (setjmp(g.jump) == 0)
        rc = fn(arg, err, n_err);
    else
        snprintf(err, n_err, "MuJoCo error: %s", g.message);
    _mjPRIVATE_setTlsLogHandler(g.previous);
    tls_guard = g.outer;
    return rc;
}

/* ==================================================================== text files */
/* The whole file, NUL-terminated (caller frees), or NULL with err set. */
static char *read_file(const char *path, size_t *size, char *err, size_t n_err)
{
    FILE *fp = sm_fopen(path, "rb");
    if (!fp) {
        snprintf(err, n_err, "cannot open %s: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, len = 0;
    char *buf = malloc(cap + 1);
    while (buf) {
        len += fread(buf + len, 1, cap - len, fp);
        if (len < cap) break;
        char *bigger = realloc(buf, 2 * cap + 1);
        if (!bigger) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = bigger;
        cap *= 2;
    }
    int failed = !buf || ferror(fp);
    fclose(fp);
    if (failed) {
        snprintf(err, n_err, "cannot read %s", path);
        free(buf);
        return NULL;
    }
    buf[len] = 0;
    if (size) *size = len;
    return buf;
}

/* Line reader over a text buffer (modified in place). */
typedef struct {
    char *next;
    const char *file; /* for messages */
    int line;
} Lines;

/* Next line that is neither blank nor a '#' comment, without leading blanks; NULL at end. */
static char *next_line(Lines *t)
{
    while (t->next && *t->next) {
        char *s = t->next, *e = strchr(s, '\n');
        if (e) {
            *e = 0;
            t->next = e + 1;
        } else {
            t->next = s + strlen(s);
        }
        t->line++;
        size_t k = strlen(s);
        while (k && (s[k - 1] == '\r' || s[k - 1] == ' ' || s[k - 1] == '\t')) s[--k] = 0;
        while (*s == ' ' || *s == '\t') ++s;
        if (*s && *s != '#') return s;
    }
    return NULL;
}

static int tok_long(char **s, long *v)
{
    char *e;
    errno = 0;
    *v = strtol(*s, &e, 10);
    if (e == *s || errno) return 0;
    *s = e;
    return 1;
}

static int tok_int(char **s, int *v)
{
    long x;
    if (!tok_long(s, &x) || x < INT32_MIN || x > INT32_MAX) return 0;
    *v = (int)x;
    return 1;
}

static int tok_double(char **s, double *v)
{
    char *e;
    *v = sm_strtod(*s, &e);
    if (e == *s) return 0;
    *s = e;
    return 1;
}

/* The word `w` (followed by a blank or the end of the line). */
static int tok_word(char **s, const char *w)
{
    char *p = *s;
    while (*p == ' ' || *p == '\t') ++p;
    size_t n = strlen(w);
    if (strncmp(p, w, n) != 0 || (p[n] && p[n] != ' ' && p[n] != '\t')) return 0;
    *s = p + n;
    return 1;
}

static int at_end(const char *s)
{
    while (*s == ' ' || *s == '\t') ++s;
    return *s == 0;
}

/* A line "<key> <n>" with 0 <= n <= max. */
static int keyed_count(Lines *t, const char *key, long max, long *n, char *err, size_t n_err)
{
    char *s = next_line(t);
    if (!s || !tok_word(&s, key) || !tok_long(&s, n) || *n < 0 || *n > max || !at_end(s)) {
        snprintf(err, n_err, "%s:%d: expected \"%s <count>\"", t->file, t->line, key);
        return 0;
    }
    return 1;
}

static char *dup_text(const char *s)
{
    const size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

/* ==================================================================== index.txt */
/* <base> of the model for the enumeration parameters (a name of [A-Za-z0-9_] only). */
static int find_base(const char *dir, const double *par, char *base, size_t n_base, char *err,
                     size_t n_err)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/index.txt", dir);
    char *text = read_file(path, NULL, err, n_err);
    if (!text) return 0;
    Lines t = {text, "index.txt", 0};
    char *s = next_line(&t);
    long version;
    int ok = 0;
    if (!s || !tok_word(&s, "seatmodel-models") || !tok_long(&s, &version) || version != 1) {
        snprintf(err, n_err, "%s: not a seatmodel-models 1 index", path);
        goto done;
    }
    const int want[3] = {(int)par[SM_PAR_CONTACT_MODEL], (int)par[SM_PAR_POSTURE],
                         (int)par[SM_PAR_BACKREST_SUPPORT]};
    while ((s = next_line(&t))) {
        int v[3];
        if (!tok_word(&s, "model") || !tok_int(&s, &v[0]) || !tok_int(&s, &v[1]) ||
            !tok_int(&s, &v[2])) {
            snprintf(err, n_err, "%s:%d: expected \"model <cm> <posture> <support> <base>\"",
                     path, t.line);
            goto done;
        }
        if (v[0] != want[0] || v[1] != want[1] || v[2] != want[2]) continue;
        while (*s == ' ' || *s == '\t') ++s;
        size_t k = strspn(s, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_");
        if (k == 0 || k >= n_base || !at_end(s + k)) {
            snprintf(err, n_err, "%s:%d: invalid model base name", path, t.line);
            goto done;
        }
        memcpy(base, s, k);
        base[k] = 0;
        ok = 1;
        goto done;
    }
    snprintf(err, n_err, "%s has no model for contact_model %d, posture %d, "
             "backrest_support %d", path, want[0], want[1], want[2]);
done:
    free(text);
    return ok;
}

/* ==================================================================== parameter program */
/* The features the builder's numbers are linear in (docs/native_fmu.md): a .par file names
 * the ones it uses, in the order of its coefficients. SM_FEATURE_NAMES (config.h) is the
 * table of seatmodel.parametric. */

/* The program's features: which[j] is the SM_FEATURE_NAMES index of its j-th feature. */
typedef struct {
    int n;
    int which[SM_N_FEATURES];
    double ref[SM_N_FEATURES]; /* feature values at the default parameters */
} Features;

/* All features of the parameters, in SM_FEATURE_NAMES order, with the operations of
 * seatmodel.parametric.features. A restraint parameter at SM_SHIPPED_VALUE takes the
 * program's reference value of its feature (the shipped value of this configuration); a
 * legacy restraint.stiffness / restraint.damping that is not SM_SHIPPED_VALUE sets every
 * translational restraint feature of its quantity (seatmodel.seat.restraints.resolve). */
static void features(const double *par, const Features *fe, double phi[SM_N_FEATURES])
{
    const double s = par[SM_PAR_BODY_STATURE], m = par[SM_PAR_BODY_MASS];
    const double f = par[SM_PAR_CONTACT_FRICTION];
    for (int k = 0; k < SM_N_FEATURES; ++k) phi[k] = 0.0;
    phi[SM_FEATURE_STATURE] = s;
    phi[SM_FEATURE_MASS] = m;
    phi[SM_FEATURE_MASS_STATURE2] = (m * s) * s;
    phi[SM_FEATURE_FRICTION] = f;
    phi[SM_FEATURE_FRICTION_FLOOR] = fmax(f, 1.0);
    phi[SM_FEATURE_DT] = par[SM_PAR_SOLVER_DT];
    for (int r = 0; r < SM_N_RESTRAINT_FEATURES; ++r) {
        const int k = SM_RESTRAINT_FEATURES[r][0], own = SM_RESTRAINT_FEATURES[r][1];
        const int legacy = SM_RESTRAINT_FEATURES[r][2];
        if (legacy >= 0 && par[legacy] != SM_SHIPPED_VALUE) {
            phi[k] = par[legacy];
        } else if (par[own] != SM_SHIPPED_VALUE) {
            phi[k] = par[own];
        } else {
            for (int j = 0; j < fe->n; ++j)
                if (fe->which[j] == k) phi[k] = fe->ref[j];
        }
    }
}

static int feature_index(char **s)
{
    for (int k = 0; k < SM_N_FEATURES; ++k)
        if (tok_word(s, SM_FEATURE_NAMES[k])) return k;
    return -1;
}

static int par_header(Lines *t, Features *fe, long *n_slots, char *err, size_t n_err)
{
    long version, n;
    char *s = next_line(t);
    if (!s || !tok_word(&s, "seatmodel-parametric") || !tok_long(&s, &version) ||
        version != 1) {
        snprintf(err, n_err, "%s: not a seatmodel-parametric 1 program", t->file);
        return 0;
    }
    s = next_line(t);
    int ok = s && tok_word(&s, "features") && tok_long(&s, &n) && n >= 1 && n <= SM_N_FEATURES;
    fe->n = ok ? (int)n : 0;
    for (int j = 0; ok && j < fe->n; ++j) ok = (fe->which[j] = feature_index(&s)) >= 0;
    if (!ok || !at_end(s)) {
        snprintf(err, n_err, "%s:%d: expected \"features <n>\" and n known feature names",
                 t->file, t->line);
        return 0;
    }
    s = next_line(t);
    ok = s && tok_word(&s, "reference");
    for (int j = 0; ok && j < fe->n; ++j) ok = tok_double(&s, &fe->ref[j]);
    if (!ok || !at_end(s)) {
        snprintf(err, n_err, "%s:%d: expected \"reference\" and %d numbers", t->file, t->line,
                 fe->n);
        return 0;
    }
    return keyed_count(t, "slots", 1000000, n_slots, err, n_err);
}

/* One slot line: v = v_ref, then v = v + c_j (phi_j - reference_j) for j in file order. */
static int slot_value(Lines *t, const Features *fe, const double phi[SM_N_FEATURES],
                      double *value, char *err, size_t n_err)
{
    char *s = next_line(t);
    double v, c;
    int ok = s && tok_double(&s, &v);
    for (int j = 0; ok && j < fe->n; ++j) {
        ok = tok_double(&s, &c);
        if (ok) v = v + c * (phi[fe->which[j]] - fe->ref[j]);
    }
    if (!ok || !at_end(s)) {
        snprintf(err, n_err, "%s:%d: a slot line needs v_ref and %d coefficients", t->file,
                 t->line, fe->n);
        return 0;
    }
    *value = v;
    return 1;
}

/* The "copies" section: slots that are sign * phi_j exactly (a parameter itself). An
 * absent section means no copies. */
static int apply_copies(Lines *t, const Features *fe, const double phi[SM_N_FEATURES],
                        double *values, long n_slots, char *err, size_t n_err)
{
    char *s = next_line(t);
    long n;
    if (!s) return 1;
    if (!tok_word(&s, "copies") || !tok_long(&s, &n) || n < 0 || n > n_slots || !at_end(s)) {
        snprintf(err, n_err, "%s:%d: expected \"copies <count>\" after the slots", t->file,
                 t->line);
        return 0;
    }
    for (long k = 0; k < n; ++k) {
        long slot, j, sign;
        s = next_line(t);
        if (!s || !tok_long(&s, &slot) || !tok_long(&s, &j) || !tok_long(&s, &sign) ||
            !at_end(s) || slot < 0 || slot >= n_slots || j < 0 || j >= fe->n ||
            (sign != 1 && sign != -1)) {
            snprintf(err, n_err, "%s:%d: a copies line is \"<slot> <feature> <1 or -1>\"",
                     t->file, t->line);
            return 0;
        }
        const double x = phi[fe->which[j]];
        values[slot] = sign < 0 ? -x : x;
    }
    if (next_line(t)) {
        snprintf(err, n_err, "%s:%d: unexpected line after the copies", t->file, t->line);
        return 0;
    }
    return 1;
}

/* The slot values of the program for the parameters (n_slots values, caller frees). */
static double *slot_values(char *par_text, const char *par_name, const double *par,
                           long *n_slots, char *err, size_t n_err)
{
    Lines t = {par_text, par_name, 0};
    Features fe;
    double phi[SM_N_FEATURES];
    if (!par_header(&t, &fe, n_slots, err, n_err)) return NULL;
    features(par, &fe, phi);
    double *values = malloc(sizeof(double) * (size_t)(*n_slots + 1));
    if (!values) {
        snprintf(err, n_err, "out of memory");
        return NULL;
    }
    int ok = 1;
    for (long k = 0; ok && k < *n_slots; ++k)
        ok = slot_value(&t, &fe, phi, &values[k], err, n_err);
    if (ok) ok = apply_copies(&t, &fe, phi, values, *n_slots, err, n_err);
    if (!ok) {
        free(values);
        return NULL;
    }
    return values;
}

/* <base>.xml with every "@@" replaced, in text order, by its slot value ("%.17g"). */
static char *instantiate_xml(const char *templ, char *par_text, const char *par_name,
                             const double *par, char *err, size_t n_err)
{
    long n_slots, n_at = 0;
    double *values = slot_values(par_text, par_name, par, &n_slots, err, n_err);
    if (!values) return NULL;
    for (const char *p = strstr(templ, "@@"); p; p = strstr(p + 2, "@@")) ++n_at;
    if (n_at != n_slots) {
        snprintf(err, n_err, "%s has %ld slots, the MJCF template %ld \"@@\"", par_name,
                 n_slots, n_at);
        free(values);
        return NULL;
    }
    /* a "%.17g" number has at most 24 characters */
    size_t cap = strlen(templ) + (size_t)n_slots * 32 + 1, len = 0;
    char *xml = malloc(cap);
    const char *p = templ;
    for (long k = 0; xml && k < n_slots; ++k) {
        const char *at = strstr(p, "@@");
        memcpy(xml + len, p, (size_t)(at - p));
        len += (size_t)(at - p);
        len += (size_t)sm_fmt(xml + len, cap - len, "%.17g", values[k]);
        p = at + 2;
    }
    if (xml) memcpy(xml + len, p, strlen(p) + 1);
    else snprintf(err, n_err, "out of memory");
    free(values);
    return xml;
}

/* ==================================================================== output program */
typedef struct { int src, dst; double off; } AccOut;      /* out[dst] = acc[src] + off */
typedef struct { int src, dst; double neg_sd0; } DispOut; /* out[dst] = sd[src] + -sd0[src] */
typedef struct { int src, dst; } VelOut;                  /* out[dst] = sd[src] + 0.0 */
typedef struct { int q, dst[3]; double q0_conj[4]; } RotOut;
typedef struct { int f, t, p, dst[3]; } PartOut;
typedef struct { int src, part, site, act; double fmat[3], mmat[3]; } RestraintOut;

typedef struct {
    int n_out, n_acc, n_disp, n_vel, n_rot, n_parts, n_restraints;
    AccOut *acc;
    DispOut *disp;
    VelOut *vel;
    RotOut *rot;
    PartOut *parts;
    RestraintOut *restraints;
    int seat_q, seat_p; /* acc[seat_q..+3] seat quaternion, acc[seat_p..+2] seat position */
    int totals[6];      /* dst of seat.F_x..z, seat.M_x..z */
} OutProgram;

static void program_free(OutProgram *p)
{
    free(p->acc);
    free(p->disp);
    free(p->vel);
    free(p->rot);
    free(p->parts);
    free(p->restraints);
    memset(p, 0, sizeof *p);
}

/* "<key> <n>" then n lines of `width` integers (and, for acc, one number): the
 * integers go to ints[k * width + i], the numbers to nums[k]. Arrays allocated here. */
static int read_rows(Lines *t, const char *key, int width, int with_number, int *n_rows,
                     int **ints, double **nums, char *err, size_t n_err)
{
    long n;
    if (!keyed_count(t, key, 100000, &n, err, n_err)) return 0;
    *n_rows = (int)n;
    *ints = calloc((size_t)n * (size_t)width + 1, sizeof(int));
    if (with_number) *nums = calloc((size_t)n + 1, sizeof(double));
    if (!*ints || (with_number && !*nums)) {
        snprintf(err, n_err, "out of memory");
        return 0;
    }
    for (long k = 0; k < n; ++k) {
        char *s = next_line(t);
        int ok = s != NULL;
        for (int i = 0; ok && i < width; ++i) ok = tok_int(&s, &(*ints)[k * width + i]);
        if (ok && with_number) ok = tok_double(&s, &(*nums)[k]);
        if (!ok || !at_end(s)) {
            snprintf(err, n_err, "%s:%d: a \"%s\" line needs %d integers%s", t->file, t->line,
                     key, width, with_number ? " and a number" : "");
            return 0;
        }
    }
    return 1;
}

/* A line "<key>" and `n` integers. */
static int read_fixed(Lines *t, const char *key, int n, int *v, char *err, size_t n_err)
{
    char *s = next_line(t);
    int ok = s && tok_word(&s, key);
    for (int i = 0; ok && i < n; ++i) ok = tok_int(&s, &v[i]);
    if (!ok || !at_end(s)) {
        snprintf(err, n_err, "%s:%d: expected \"%s\" and %d integers", t->file, t->line, key, n);
        return 0;
    }
    return 1;
}

typedef struct {
    int *acc, *disp, *vel, *rot, *parts, *restraints;
    double *acc_off;
} RawRows;

static void raw_free(RawRows *r)
{
    free(r->acc);
    free(r->disp);
    free(r->vel);
    free(r->rot);
    free(r->parts);
    free(r->restraints);
    free(r->acc_off);
}

static int parse_sections(Lines *t, OutProgram *p, RawRows *r, char *err, size_t n_err)
{
    long version, n_out;
    char *s = next_line(t);
    if (!s || !tok_word(&s, "seatmodel-outputs") || !tok_long(&s, &version) || version != 2) {
        snprintf(err, n_err, "%s: not a seatmodel-outputs 2 program", t->file);
        return 0;
    }
    if (!keyed_count(t, "n_out", 100000, &n_out, err, n_err)) return 0;
    p->n_out = (int)n_out;
    int seat[2];
    if (!read_rows(t, "acc", 2, 1, &p->n_acc, &r->acc, &r->acc_off, err, n_err) ||
        !read_rows(t, "disp", 2, 0, &p->n_disp, &r->disp, NULL, err, n_err) ||
        !read_rows(t, "vel", 2, 0, &p->n_vel, &r->vel, NULL, err, n_err) ||
        !read_rows(t, "rot", 4, 0, &p->n_rot, &r->rot, NULL, err, n_err) ||
        !read_fixed(t, "seat", 2, seat, err, n_err) ||
        !read_rows(t, "parts", 6, 0, &p->n_parts, &r->parts, NULL, err, n_err) ||
        !read_rows(t, "restraints", 4, 0, &p->n_restraints, &r->restraints, NULL, err,
                   n_err) ||
        !read_fixed(t, "totals", 6, p->totals, err, n_err))
        return 0;
    p->seat_q = seat[0];
    p->seat_p = seat[1];
    if (next_line(t)) {
        snprintf(err, n_err, "%s:%d: unexpected line after \"totals\"", t->file, t->line);
        return 0;
    }
    return 1;
}

/* Checks of one index against the compiled model; *bad names the first failure. */
typedef struct {
    const mjModel *m;
    int n_out;
    int *written; /* writes per output: each exactly once */
    const char *bad;
} Checker;

static void sd_range(Checker *c, int src, int width)
{
    if (src < 0 || (mjtSize)src + width > c->m->nsensordata) c->bad = "sensor index";
}

static void out_dst(Checker *c, int dst)
{
    if (dst < 0 || dst >= c->n_out) c->bad = "output index";
    else c->written[dst]++;
}

/* Fill the program's arrays from the raw rows, checking every index. */
static int program_fill(OutProgram *p, const RawRows *r, Checker *c)
{
    p->acc = calloc((size_t)p->n_acc + 1, sizeof *p->acc);
    p->disp = calloc((size_t)p->n_disp + 1, sizeof *p->disp);
    p->vel = calloc((size_t)p->n_vel + 1, sizeof *p->vel);
    p->rot = calloc((size_t)p->n_rot + 1, sizeof *p->rot);
    p->parts = calloc((size_t)p->n_parts + 1, sizeof *p->parts);
    p->restraints = calloc((size_t)p->n_restraints + 1, sizeof *p->restraints);
    if (!p->acc || !p->disp || !p->vel || !p->rot || !p->parts || !p->restraints) return 0;
    for (int k = 0; k < p->n_acc; ++k) {
        p->acc[k] = (AccOut){r->acc[2 * k], r->acc[2 * k + 1], r->acc_off[k]};
        sd_range(c, p->acc[k].src, 1);
        out_dst(c, p->acc[k].dst);
    }
    for (int k = 0; k < p->n_disp; ++k) {
        p->disp[k] = (DispOut){r->disp[2 * k], r->disp[2 * k + 1], 0.0};
        sd_range(c, p->disp[k].src, 1);
        out_dst(c, p->disp[k].dst);
    }
    for (int k = 0; k < p->n_vel; ++k) {
        p->vel[k] = (VelOut){r->vel[2 * k], r->vel[2 * k + 1]};
        sd_range(c, p->vel[k].src, 1);
        out_dst(c, p->vel[k].dst);
    }
    for (int k = 0; k < p->n_rot; ++k) {
        const int *v = r->rot + 4 * k;
        p->rot[k] = (RotOut){v[0], {v[1], v[2], v[3]}, {0, 0, 0, 0}};
        sd_range(c, v[0], 4);
        for (int i = 1; i < 4; ++i) out_dst(c, v[i]);
    }
    sd_range(c, p->seat_q, 4);
    sd_range(c, p->seat_p, 3);
    for (int k = 0; k < p->n_parts; ++k) {
        const int *v = r->parts + 6 * k;
        p->parts[k] = (PartOut){v[0], v[1], v[2], {v[3], v[4], v[5]}};
        for (int i = 0; i < 3; ++i) sd_range(c, v[i], 3);
        for (int i = 3; i < 6; ++i) out_dst(c, v[i]);
    }
    for (int k = 0; k < p->n_restraints; ++k) {
        const int *v = r->restraints + 4 * k;
        p->restraints[k] = (RestraintOut){v[0], v[1], v[2], v[3], {0, 0, 0}, {0, 0, 0}};
        sd_range(c, v[0], 1);
        if (v[1] < 0 || v[1] >= p->n_parts) c->bad = "restraint part";
        if (v[2] < 0 || v[2] >= c->m->nsite) c->bad = "restraint site";
        if (v[3] < 0 || v[3] >= c->m->nu) c->bad = "restraint actuator";
    }
    for (int i = 0; i < 6; ++i) out_dst(c, p->totals[i]);
    for (int i = 0; !c->bad && i < c->n_out; ++i)
        if (c->written[i] != 1) c->bad = "output coverage (every output exactly once)";
    return 1;
}

/* The pose of site `site` in the seat frame at qpos0: its own frame, composed with every body
 * between it and the world (the seat's parts lie at the seat frame; a backrest plate that
 * slides in-plane carries its back restraints' reference sites). Bodies at the identity are
 * skipped, so that a site on a seat part keeps its own numbers exactly. */
static void site_in_seat(const mjModel *m, int site, double pos[3], double quat[4])
{
    for (int i = 0; i < 3; ++i) pos[i] = m->site_pos[3 * site + i];
    for (int i = 0; i < 4; ++i) quat[i] = m->site_quat[4 * site + i];
    for (int b = m->site_bodyid[site]; b > 0; b = m->body_parentid[b]) {
        const mjtNum *bp = m->body_pos + 3 * b, *bq = m->body_quat + 4 * b;
        if (bp[0] == 0 && bp[1] == 0 && bp[2] == 0 && bq[0] == 1 && bq[1] == 0 && bq[2] == 0 &&
            bq[3] == 0)
            continue;
        double rot[9], moved[3], q[4];
        mju_quat2Mat(rot, bq);
        for (int i = 0; i < 3; ++i)
            moved[i] = (rot[3 * i] * pos[0] + rot[3 * i + 1] * pos[1]) + rot[3 * i + 2] * pos[2];
        for (int i = 0; i < 3; ++i) pos[i] = moved[i] + bp[i];
        mju_mulQuat(q, bq, quat);
        for (int i = 0; i < 4; ++i) quat[i] = q[i];
    }
}

/* Restraint fields from the compiled model (docs/native_fmu.md): the actuator's gear in the reference site's frame
 * (in the seat frame at t = 0); force on the seat -R gear[0:3], moment the site position
 * (t = 0) cross that force plus the torque -R gear[3:6]. */
static void program_restraints(OutProgram *p, const mjModel *m)
{
    for (int k = 0; k < p->n_restraints; ++k) {
        RestraintOut *r = &p->restraints[k];
        double rot[9], nax[3], ntq[3], pos0[3], quat0[4];
        const mjtNum *g = m->actuator_gear + 6 * r->act;
        site_in_seat(m, r->site, pos0, quat0);
        mju_quat2Mat(rot, quat0);
        for (int i = 0; i < 3; ++i) {
            nax[i] = -((rot[3 * i] * g[0] + rot[3 * i + 1] * g[1]) + rot[3 * i + 2] * g[2]);
            ntq[i] = -((rot[3 * i] * g[3] + rot[3 * i + 1] * g[4]) + rot[3 * i + 2] * g[5]);
        }
        for (int i = 0; i < 3; ++i) r->fmat[i] = nax[i];
        r->mmat[0] = (pos0[1] * nax[2] - pos0[2] * nax[1]) + ntq[0];
        r->mmat[1] = (pos0[2] * nax[0] - pos0[0] * nax[2]) + ntq[1];
        r->mmat[2] = (pos0[0] * nax[1] - pos0[1] * nax[0]) + ntq[2];
    }
}

/* The parts of the program that depend on the sensors at t = 0. */
static void program_bind_sd0(OutProgram *p, const double *sd0)
{
    for (int k = 0; k < p->n_disp; ++k) p->disp[k].neg_sd0 = -sd0[p->disp[k].src];
    for (int k = 0; k < p->n_rot; ++k) {
        const double *q0 = sd0 + p->rot[k].q;
        p->rot[k].q0_conj[0] = q0[0] * 1.0;
        for (int i = 1; i < 4; ++i) p->rot[k].q0_conj[i] = q0[i] * -1.0;
    }
}

/* Parse <base>.out and check it against the model. */
static int program_load(OutProgram *p, char *text, const char *name, const mjModel *m,
                        char *err, size_t n_err)
{
    Lines t = {text, name, 0};
    RawRows r;
    memset(&r, 0, sizeof r);
    int ok = parse_sections(&t, p, &r, err, n_err);
    if (ok && p->n_out != SM_N_OUTPUTS) {
        snprintf(err, n_err, "%s: n_out %d, the FMU has %d outputs", name, p->n_out,
                 SM_N_OUTPUTS);
        ok = 0;
    }
    if (ok) {
        Checker c = {m, p->n_out, calloc((size_t)p->n_out + 1, sizeof(int)), NULL};
        ok = c.written && program_fill(p, &r, &c);
        if (!ok) snprintf(err, n_err, "out of memory");
        else if (c.bad) {
            snprintf(err, n_err, "%s: invalid %s for the compiled model", name, c.bad);
            ok = 0;
        }
        free(c.written);
    }
    raw_free(&r);
    if (ok) program_restraints(p, m);
    return ok;
}

/* ==================================================================== the model */
struct SmModel {
    double params[SM_N_PARAMETERS];
    char dir[4096];  /* <resources>/models */
    char base[256];  /* <contact_model>_<posture>_<backrest_support> */
    char origin[640]; /* where the settled state came from (for the log) */
    char *xml;       /* the instantiated MJCF */
    char *out_text;  /* <base>.out (parsed once the model is compiled) */
    mjVFS vfs;
    int vfs_live;
    mjModel *m;
    mjData *d;
    double h;   /* physics time step opt.timestep (s), restored after a shorter last step */
    int dirty;  /* a MuJoCo error interrupted a call: mj_resetData before the data is used */
    int nstate; /* mj_stateSize(m, mjSTATE_INTEGRATION) */
    double *acc;     /* sensordata after mj_step2 of the last physics step */
    double *state0;  /* settled state at t = 0 */
    double *ctrl0;   /* ctrl at t = 0 (drive controls included) */
    double *sd0;     /* sensordata at t = 0 */
    double *scratch; /* nstate values: state in transit (aligned copy) */
    double bias[N_DRIVE]; /* drive-control bias: the occupant's static load on the base */
    int qa, va, qo, vo;   /* qpos / qvel addresses of the seat base and occupant free joints */
    OutProgram out;
    int from_text; /* compiled from a given text (sm_model_from_text): settled here or
                      from a state, never from a .settled file */
};

void sm_model_free(SmModel *sm)
{
    if (!sm) return;
    if (sm->d) mj_deleteData(sm->d);
    if (sm->m) mj_deleteModel(sm->m);
    if (sm->vfs_live) mj_deleteVFS(&sm->vfs);
    program_free(&sm->out);
    free(sm->xml);
    free(sm->out_text);
    free(sm->acc);
    free(sm->state0);
    free(sm->ctrl0);
    free(sm->sd0);
    free(sm->scratch);
    free(sm);
}

const double *sm_model_params(const SmModel *sm) { return sm->params; }
const char *sm_model_xml(const SmModel *sm) { return sm->xml; }
const char *sm_model_origin(const SmModel *sm) { return sm->origin; }
double sm_model_time(const SmModel *sm) { return sm->d->time; }
const char *sm_mujoco_version(void) { return mj_versionString(); }

/* Read index.txt, <base>.xml, <base>.par and <base>.out; instantiate the MJCF. */
static int load_texts(SmModel *sm, char *err, size_t n_err)
{
    if (!find_base(sm->dir, sm->params, sm->base, sizeof sm->base, err, n_err)) return 0;
    char path[4400], name[300];
    snprintf(path, sizeof path, "%s/%s.xml", sm->dir, sm->base);
    char *templ = read_file(path, NULL, err, n_err);
    snprintf(path, sizeof path, "%s/%s.par", sm->dir, sm->base);
    char *par = templ ? read_file(path, NULL, err, n_err) : NULL;
    snprintf(name, sizeof name, "%s.par", sm->base);
    if (par) sm->xml = instantiate_xml(templ, par, name, sm->params, err, n_err);
    free(templ);
    free(par);
    if (!sm->xml) return 0;
    snprintf(path, sizeof path, "%s/%s.out", sm->dir, sm->base);
    sm->out_text = read_file(path, NULL, err, n_err);
    return sm->out_text != NULL;
}

/* Compile the MJCF text through a VFS buffer (named as the file it stands for). */
static int compile_xml(SmModel *sm, char *err, size_t n_err)
{
    char name[4400], error[1024] = "";
    snprintf(name, sizeof name, "%s/%s.xml", sm->dir, sm->base);
    mj_defaultVFS(&sm->vfs);
    sm->vfs_live = 1;
    if (mj_addBufferVFS(&sm->vfs, name, sm->xml, (int)strlen(sm->xml)) != 0) {
        snprintf(err, n_err, "cannot add %s.xml to the MuJoCo VFS", sm->base);
        return 0;
    }
    sm->m = mj_loadXML(name, &sm->vfs, error, sizeof error);
    mj_deleteVFS(&sm->vfs);
    sm->vfs_live = 0;
    if (!sm->m) {
        snprintf(err, n_err, "MuJoCo cannot compile %s.xml: %s", sm->base, error);
        return 0;
    }
    return 1;
}

static int joint_addresses(SmModel *sm, char *err, size_t n_err)
{
    const mjModel *m = sm->m;
    int a = mj_name2id(m, mjOBJ_JOINT, SEAT_JOINT), o = mj_name2id(m, mjOBJ_JOINT, OCCUPANT_JOINT);
    if (a < 0 || o < 0) {
        snprintf(err, n_err, "%s.xml has no joint %s or %s", sm->base, SEAT_JOINT,
                 OCCUPANT_JOINT);
        return 0;
    }
    sm->qa = m->jnt_qposadr[a];
    sm->va = m->jnt_dofadr[a];
    sm->qo = m->jnt_qposadr[o];
    sm->vo = m->jnt_dofadr[o];
    return 1;
}

/* mjData and the arrays sized by the model. */
static int allocate(SmModel *sm, char *err, size_t n_err)
{
    const mjModel *m = sm->m;
    if (m->nu < N_DRIVE || m->nu != m->nactuator || m->nout != m->nactuator) {
        snprintf(err, n_err, "%s.xml: %lld controls, %lld actuators, %lld force outputs; one "
                 "control and one output per actuator, the %d drives first, expected",
                 sm->base, (long long)m->nu, (long long)m->nactuator, (long long)m->nout,
                 N_DRIVE);
        return 0;
    }
    sm->d = mj_makeData(m);
    sm->nstate = mj_stateSize(m, STATE_SPEC);
    const size_t ns = (size_t)m->nsensordata + 1, nx = (size_t)sm->nstate + 1;
    sm->acc = calloc(ns, sizeof(double));
    sm->sd0 = calloc(ns, sizeof(double));
    sm->state0 = calloc(nx, sizeof(double));
    sm->scratch = calloc(nx, sizeof(double));
    sm->ctrl0 = calloc((size_t)m->nu + 1, sizeof(double));
    if (!sm->d || !sm->acc || !sm->sd0 || !sm->state0 || !sm->scratch || !sm->ctrl0) {
        snprintf(err, n_err, "out of memory");
        return 0;
    }
    return 1;
}

/* ---------------------------------------------------------------- settling */
/* Simulator._recentre_base: seat base back to the origin at rest, the occupant moved
 * with it; the drive bias compensates the occupant's static load on the base. */
static void recentre_base(SmModel *sm)
{
    const mjModel *m = sm->m;
    mjData *d = sm->d;
    static const double origin[7] = {0, 0, 0, 1, 0, 0, 0}; /* position, unit quaternion */
    for (int i = 0; i < 3; ++i) d->qpos[sm->qo + i] -= d->qpos[sm->qa + i];
    for (int i = 0; i < 3; ++i) d->qvel[sm->vo + i] -= d->qvel[sm->va + i];
    for (int i = 0; i < 7; ++i) d->qpos[sm->qa + i] = origin[i];
    for (int i = 0; i < 6; ++i) d->qvel[sm->va + i] = 0.0;
    for (int i = 0; i < N_DRIVE; ++i) d->ctrl[i] = 0.0;
    mj_forward(m, d);
    /* with zero drive the base accelerates by (occupant's force) / (base mass, inertia) */
    for (int i = 0; i < N_DRIVE; ++i) sm->bias[i] = -d->qacc[sm->va + i];
    for (int i = 0; i < N_DRIVE; ++i) d->ctrl[i] = sm->bias[i];
}

static int is_setpoint_actuator(const char *name)
{
    if (!name) return 0;
    for (size_t k = 0; k < sizeof SETPOINT_PREFIXES / sizeof *SETPOINT_PREFIXES; ++k)
        if (strncmp(name, SETPOINT_PREFIXES[k], strlen(SETPOINT_PREFIXES[k])) == 0) return 1;
    return 0;
}

/* Simulator._freeze_setpoints: each reflex controller's setpoint moves to the joint angle
 * reached, its integrator holds the torque it delivers. */
static int freeze_setpoints(SmModel *sm, char *err, size_t n_err)
{
    const mjModel *m = sm->m;
    mjData *d = sm->d;
    mj_forward(m, d);
    for (int i = 0; i < (int)m->nu; ++i) {
        if (!is_setpoint_actuator(mj_id2name(m, mjOBJ_ACTUATOR, i))) continue;
        const double force = d->actuator_force[i];
        const double kp = m->actuator_gainprm[i * mjNGAIN + 4];
        const double ki = m->actuator_gainprm[i * mjNGAIN + 5];
        const double length = d->actuator_length[i];
        const int adr = m->actuator_actadr[i];
        if (ki > 0) {
            if (adr < 0) {
                snprintf(err, n_err, "actuator %s has an integral gain but no activation",
                         mj_id2name(m, mjOBJ_ACTUATOR, i));
                return 0;
            }
            d->ctrl[i] = length;
            d->act[adr] = force / ki;
        } else {
            d->ctrl[i] = length + force / kp;
        }
    }
    mj_forward(m, d);
    return 1;
}

/* ------------------------------------------------- floor loads while sinking in */
/* A model may name static floor loads for settling (MB_shear: FE's, seatmodel.scene): a
 * custom numeric SM_SETTLE_FLOOR_PREFIX<geom> = {F_x, F_y} (N, seat frame). While sinking
 * in, that geom's contact pairs are frictionless (condim 1) and the geom carries the force
 * at its contacts' centre of pressure; then its friction returns and, with noslip, holds
 * the same force, so that the occupant comes to rest on the load path it names. */
#define MAX_FLOOR_LOADS 8
typedef struct {
    int geom, body;
    double force[2];
} FloorLoad;

static int floor_loads(const mjModel *m, FloorLoad *loads, char *err, size_t n_err)
{
    const size_t np = strlen(SM_SETTLE_FLOOR_PREFIX);
    int n = 0;
    for (int i = 0; i < (int)m->nnumeric; ++i) {
        const char *name = m->names + m->name_numericadr[i];
        if (strncmp(name, SM_SETTLE_FLOOR_PREFIX, np) != 0) continue;
        const int g = mj_name2id(m, mjOBJ_GEOM, name + np);
        if (g < 0 || m->numeric_size[i] != 2 || n == MAX_FLOOR_LOADS) {
            snprintf(err, n_err, "custom numeric %s: expected two values (N) for a geom of "
                     "the model, at most %d such loads", name, MAX_FLOOR_LOADS);
            return -1;
        }
        loads[n].geom = g;
        loads[n].body = m->geom_bodyid[g];
        loads[n].force[0] = m->numeric_data[m->numeric_adr[i]];
        loads[n].force[1] = m->numeric_data[m->numeric_adr[i] + 1];
        ++n;
    }
    return n;
}

/* Each load's force at its geom's centre of pressure over the current contacts (none
 * before the geom touches). */
static void apply_floor_loads(const mjModel *m, mjData *d, const FloorLoad *loads, int n)
{
    for (int k = 0; k < n; ++k) {
        double point[3] = {0, 0, 0}, total = 0.0, f6[6];
        for (int i = 0; i < d->ncon; ++i) {
            const mjContact *c = d->contact + i;
            if (c->geom[0] != loads[k].geom && c->geom[1] != loads[k].geom) continue;
            mj_contactForce(m, d, i, f6);
            for (int j = 0; j < 3; ++j) point[j] += f6[0] * c->pos[j];
            total += f6[0];
        }
        double *xfrc = d->xfrc_applied + 6 * loads[k].body;
        for (int j = 0; j < 6; ++j) xfrc[j] = 0.0;
        if (total <= 0.0) continue;
        const double force[3] = {loads[k].force[0], loads[k].force[1], 0.0};
        double arm[3];
        for (int j = 0; j < 3; ++j) arm[j] = point[j] / total - d->xipos[3 * loads[k].body + j];
        for (int j = 0; j < 3; ++j) xfrc[j] = force[j];
        mju_cross(xfrc + 3, arm, force);
    }
}

/* condim 1 (sinking in) or back to the model's own on every pair of the loads' geoms. */
static void floor_pairs_frictionless(mjModel *m, const FloorLoad *loads, int n,
                                     int *saved_dim, int frictionless)
{
    for (int p = 0; p < (int)m->npair; ++p) {
        int hit = 0;
        for (int k = 0; k < n; ++k)
            hit |= m->pair_geom1[p] == loads[k].geom || m->pair_geom2[p] == loads[k].geom;
        if (!hit) continue;
        if (frictionless) {
            saved_dim[p] = m->pair_dim[p];
            m->pair_dim[p] = 1;
        } else {
            m->pair_dim[p] = saved_dim[p];
        }
    }
}

/* Simulator._settle: released 1 mm above the seat, SETTLE_S s of sinking in (the base
 * recentred every simulated second; floor loads, if the model names any, applied and
 * the velocities zeroed at the end), setpoints frozen twice with one second each. */
static int settle(SmModel *sm, char *err, size_t n_err)
{
    mjModel *m = sm->m;
    mjData *d = sm->d;
    FloorLoad loads[MAX_FLOOR_LOADS];
    const int n_loads = floor_loads(m, loads, err, n_err);
    if (n_loads < 0) return 0;
    int *saved_dim = n_loads ? calloc((size_t)m->npair + 1, sizeof(int)) : NULL;
    if (n_loads && !saved_dim) {
        snprintf(err, n_err, "out of memory");
        return 0;
    }
    mj_resetData(m, d);
    for (int i = 0; i < N_DRIVE; ++i) sm->bias[i] = 0.0;
    mj_forward(m, d);
    const long per_second = (long)rint(1.0 / m->opt.timestep);
    const long n = (long)rint(SM_SETTLE_S) * per_second;
    if (n_loads) floor_pairs_frictionless(m, loads, n_loads, saved_dim, 1);
    for (long k = 0; k < n; ++k) {
        if (n_loads) apply_floor_loads(m, d, loads, n_loads);
        mj_step(m, d);
        if ((k + 1) % per_second == 0) recentre_base(sm);
    }
    if (n_loads) {
        /* friction takes the loads over; the velocities go so that no limit cycle that
         * sinking in may have started (a back plate's one-sided contact) carries on */
        floor_pairs_frictionless(m, loads, n_loads, saved_dim, 0);
        free(saved_dim);
        mju_zero(d->xfrc_applied, 6 * m->nbody);
        mju_zero(d->qvel, m->nv);
        mj_forward(m, d);
    }
    for (int i = 0; i < (int)m->nq; ++i) {
        if (!isfinite(d->qpos[i])) {
            snprintf(err, n_err, "the occupant did not settle (non-finite state)");
            return 0;
        }
    }
    for (int r = 0; r < 2; ++r) {
        if (!freeze_setpoints(sm, err, n_err)) return 0;
        for (long k = 0; k < per_second; ++k) mj_step(m, d);
        recentre_base(sm);
    }
    d->time = 0.0;
    mj_forward(m, d);
    memcpy(sm->ctrl0, d->ctrl, sizeof(double) * (size_t)m->nu);
    mj_getState(m, d, sm->state0, STATE_SPEC);
    memcpy(sm->sd0, d->sensordata, sizeof(double) * (size_t)m->nsensordata);
    return 1;
}

/* ---------------------------------------------------------------- settled block */
/* Settled block from a little-endian record: state0, ctrl0, bias, sd0 (in this order). */
static void settled_from(SmModel *sm, const char *p)
{
    const size_t nx = (size_t)sm->nstate, nu = (size_t)sm->m->nu;
    memcpy(sm->state0, p, nx * sizeof(double));
    p += nx * sizeof(double);
    memcpy(sm->ctrl0, p, nu * sizeof(double));
    p += nu * sizeof(double);
    memcpy(sm->bias, p, N_DRIVE * sizeof(double));
    p += N_DRIVE * sizeof(double);
    memcpy(sm->sd0, p, (size_t)sm->m->nsensordata * sizeof(double));
}

static size_t settled_bytes(const SmModel *sm)
{
    return sizeof(double) *
           ((size_t)sm->nstate + (size_t)sm->m->nu + N_DRIVE + (size_t)sm->m->nsensordata);
}

/* The three sizes that open a .settled file and a model state. */
static int sizes_match(const SmModel *sm, const char *p)
{
    int64_t v[3];
    memcpy(v, p, sizeof v);
    return v[0] == sm->nstate && v[1] == (int64_t)sm->m->nu &&
           v[2] == (int64_t)sm->m->nsensordata;
}

static void put_sizes(const SmModel *sm, char *p)
{
    int64_t v[3] = {sm->nstate, (int64_t)sm->m->nu, (int64_t)sm->m->nsensordata};
    memcpy(p, v, sizeof v);
}

static int load_settled_file(SmModel *sm, char *err, size_t n_err)
{
    char path[4400];
    size_t size;
    snprintf(path, sizeof path, "%s/%s.settled", sm->dir, sm->base);
    char *data = read_file(path, &size, err, n_err);
    if (!data) return 0;
    const size_t head = 8 + 3 * sizeof(int64_t);
    int ok = size == head + settled_bytes(sm) && memcmp(data, SETTLED_MAGIC, 8) == 0 &&
             sizes_match(sm, data + 8);
    if (ok) settled_from(sm, data + head);
    else snprintf(err, n_err, "%s does not belong to %s.xml (header or size)", path, sm->base);
    free(data);
    return ok;
}

/* Are the continuous (Real) parameters exactly their start values? */
static int default_continuous(const double *par)
{
    for (int vr = 0; vr < SM_N_VARIABLES; ++vr) {
        const SmVariable *v = &SM_VARIABLES[vr];
        if (v->causality == SM_PARAMETER && v->kind == SM_REAL && par[v->pos] != v->start)
            return 0;
    }
    return 1;
}

/* ---------------------------------------------------------------- build */
typedef struct {
    SmModel *sm;
    const char *state; /* model state to take the settled block from, or NULL */
    size_t state_size;
} BuildArgs;

static void reset_body(SmModel *sm);

static int build_body(void *arg, char *err, size_t n_err)
{
    BuildArgs *a = arg;
    SmModel *sm = a->sm;
    if (!compile_xml(sm, err, n_err) || !allocate(sm, err, n_err) ||
        !joint_addresses(sm, err, n_err))
        return SM_FAILED;
    char name[300];
    snprintf(name, sizeof name, "%s.out", sm->base);
    if (!program_load(&sm->out, sm->out_text, name, sm->m, err, n_err)) return SM_FAILED;
    sm->h = sm->m->opt.timestep;
    if (a->state) {
        if (a->state_size != sm_model_state_size(sm) || !sizes_match(sm, a->state)) {
            snprintf(err, n_err, "the state does not fit the model %s (sizes)", sm->base);
            return SM_FAILED;
        }
        const size_t dyn = 3 * sizeof(int64_t) +
                           sizeof(double) * ((size_t)sm->nstate + (size_t)sm->m->nsensordata);
        settled_from(sm, a->state + dyn);
        snprintf(sm->origin, sizeof sm->origin, "%s.xml, settled state from the FMU state",
                 sm->base);
    } else if (!sm->from_text && default_continuous(sm->params)) {
        if (!load_settled_file(sm, err, n_err)) return SM_FAILED;
        snprintf(sm->origin, sizeof sm->origin, "%s.xml, settled state from %s.settled",
                 sm->base, sm->base);
    } else {
        if (!settle(sm, err, n_err)) return SM_FAILED;
        char num[32];
        sm_fmt(num, sizeof num, "%g", SM_SETTLE_S + 2.0);
        snprintf(sm->origin, sizeof sm->origin, "%s.xml, settled here (%s s simulated: %s)",
                 sm->base, num, sm->from_text ? "a given model text"
                                              : "non-default continuous parameters");
    }
    program_bind_sd0(&sm->out, sm->sd0);
    reset_body(sm);
    return SM_OK;
}

/* The build once the texts are in sm (xml, out_text): compile, settle or restore. */
static SmModel *finish(SmModel *sm, int texts_ok, const char *state, size_t state_size,
                       const SmLog *log, char *err, size_t n_err, int *code)
{
    if (texts_ok) {
        BuildArgs a = {sm, state, state_size};
        *code = run_guarded(log, build_body, &a, err, n_err);
    }
    if (*code != SM_OK) {
        sm_model_free(sm); /* also what an interrupted build left (VFS, model, data) */
        return NULL;
    }
    free(sm->out_text);
    sm->out_text = NULL;
    return sm;
}

/* A model not yet compiled, for `params` from <resources>/models; NULL if out of memory. */
static SmModel *blank(const char *resources, const double *params, char *err, size_t n_err)
{
    SmModel *sm = calloc(1, sizeof *sm);
    if (!sm) {
        snprintf(err, n_err, "out of memory");
        return NULL;
    }
    memcpy(sm->params, params, sizeof sm->params);
    snprintf(sm->dir, sizeof sm->dir, "%s/models", resources);
    return sm;
}

static SmModel *build(const char *resources, const double *params, const char *state,
                      size_t state_size, const SmLog *log, char *err, size_t n_err, int *code)
{
    *code = SM_FAILED;
    SmModel *sm = blank(resources, params, err, n_err);
    if (!sm) return NULL;
    return finish(sm, load_texts(sm, err, n_err), state, state_size, log, err, n_err, code);
}

char *sm_model_text(const char *resources, const double *params, char *err, size_t n_err)
{
    SmModel *sm = blank(resources, params, err, n_err);
    if (!sm) return NULL;
    char *xml = NULL;
    if (load_texts(sm, err, n_err)) {
        xml = sm->xml;
        sm->xml = NULL;
    }
    sm_model_free(sm);
    return xml;
}

SmModel *sm_model_from_text(const char *name, const char *xml, const char *out_text,
                            const void *state, size_t state_size, const SmLog *log, char *err,
                            size_t n_err, int *code)
{
    *code = SM_FAILED;
    if (state && state_size < 3 * sizeof(int64_t)) {
        snprintf(err, n_err, "the model state is truncated");
        return NULL;
    }
    size_t k = strspn(name, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_");
    if (k == 0 || name[k] != 0 || k >= sizeof(((SmModel *)0)->base)) {
        snprintf(err, n_err, "invalid model name (letters, digits and _ only)");
        return NULL;
    }
    SmModel *sm = calloc(1, sizeof *sm);
    if (!sm) {
        snprintf(err, n_err, "out of memory");
        return NULL;
    }
    sm->from_text = 1;
    for (int i = 0; i < SM_N_PARAMETERS; ++i) sm->params[i] = NAN; /* none: not from the table */
    snprintf(sm->dir, sizeof sm->dir, ".");
    snprintf(sm->base, sizeof sm->base, "%s", name);
    sm->xml = dup_text(xml);
    sm->out_text = dup_text(out_text);
    int ok = sm->xml && sm->out_text;
    if (!ok) snprintf(err, n_err, "out of memory");
    return finish(sm, ok, state, state_size, log, err, n_err, code);
}

SmModel *sm_model_new(const char *resources, const double *params, const SmLog *log,
                      char *err, size_t n_err, int *code)
{
    return build(resources, params, NULL, 0, log, err, n_err, code);
}

SmModel *sm_model_from_state(const char *resources, const double *params, const void *state,
                             size_t size, const SmLog *log, char *err, size_t n_err, int *code)
{
    if (!state || size < 3 * sizeof(int64_t)) {
        snprintf(err, n_err, "the model state is truncated");
        *code = SM_FAILED;
        return NULL;
    }
    return build(resources, params, state, size, log, err, n_err, code);
}

/* ---------------------------------------------------------------- reset */
/* Simulator.reset: the settled state at t = 0 with zero input. */
static void reset_body(SmModel *sm)
{
    if (sm->dirty) {
        mj_resetData(sm->m, sm->d);
        sm->dirty = 0;
    }
    mj_setState(sm->m, sm->d, sm->state0, STATE_SPEC);
    memcpy(sm->d->ctrl, sm->ctrl0, sizeof(double) * (size_t)sm->m->nu);
    mj_forward(sm->m, sm->d);
    memcpy(sm->acc, sm->d->sensordata, sizeof(double) * (size_t)sm->m->nsensordata);
}

static int reset_guarded(void *arg, char *err, size_t n_err)
{
    (void)err;
    (void)n_err;
    reset_body(arg);
    return SM_OK;
}

/* After an interrupted call: the time step back, the data to be reset before use. */
static int repaired(SmModel *sm, int rc)
{
    if (rc == SM_MUJOCO_ERROR) {
        sm->m->opt.timestep = sm->h;
        sm->dirty = 1;
    }
    return rc;
}

int sm_model_reset(SmModel *sm, const SmLog *log, char *err, size_t n_err)
{
    return repaired(sm, run_guarded(log, reset_guarded, sm, err, n_err));
}

/* ---------------------------------------------------------------- step */
typedef struct {
    SmModel *sm;
    const double *inputs;
    double dt;
} StepArgs;

/* One physics step, split as in the Simulator: the sensors after mj_step2 are the
 * acceleration-stage outputs of the step. */
static void physics_step(SmModel *sm)
{
    mj_step2(sm->m, sm->d);
    memcpy(sm->acc, sm->d->sensordata, sizeof(double) * (size_t)sm->m->nsensordata);
    mj_step1(sm->m, sm->d);
}

/* Simulator.check: finite state, last step's sensors within SM_SENSOR_LIMIT (NaN fails). */
static int state_ok(const SmModel *sm)
{
    const mjModel *m = sm->m;
    const mjData *d = sm->d;
    double sv = 0.0, sq = 0.0;
    for (int i = 0; i < (int)m->nv; ++i) sv += d->qvel[i] * d->qvel[i];
    for (int i = 0; i < (int)m->nq; ++i) sq += d->qpos[i] * d->qpos[i];
    if (!isfinite(sv) || !isfinite(sq)) return 0;
    for (int i = 0; i < (int)m->nsensordata; ++i)
        if (!(fabs(sm->acc[i]) <= SM_SENSOR_LIMIT)) return 0;
    /* the occupant left the seat: its root beyond SM_DISPLACEMENT_LIMIT from its place at
     * t = 0 relative to the seat base (Simulator._displacement; state0: time, then qpos) */
    const double *q0 = sm->state0 + 1;
    double r[3];
    for (int i = 0; i < 3; ++i)
        r[i] = (d->qpos[sm->qo + i] - d->qpos[sm->qa + i]) - (q0[sm->qo + i] - q0[sm->qa + i]);
    if (!((r[0] * r[0] + r[1] * r[1]) + r[2] * r[2] <=
          SM_DISPLACEMENT_LIMIT * SM_DISPLACEMENT_LIMIT))
        return 0;
    return 1;
}

/* seatmodel.steps: the one rule that splits a span into whole steps and a remainder.
 * n = rint(span / step) (ties to even, as Python's round) when |span - n step| is within
 * SM_STEP_TOLERANCE of a step (*whole = 1), else floor(span / step) (*whole = 0); a remainder
 * of at most SM_REMAINDER_MIN of a step is not stepped. Both constants come from
 * seatmodel.steps through config.h. span / step < 1e15 (the caller checks). */

static long long whole_steps(double span, double step, int *whole)
{
    const long long n = (long long)rint(span / step); /* long is 32 bits on win64 */
    const int w = fabs(span - (double)n * step) <= SM_STEP_TOLERANCE * step;
    if (whole) *whole = w;
    return w ? n : (long long)floor(span / step);
}

/* Simulator.advance: whole physics steps, then one shorter step (the model's time step
 * changed for it) so that the time moves by exactly dt; then Simulator.check. */
static int step_body(void *arg, char *err, size_t n_err)
{
    StepArgs *a = arg;
    SmModel *sm = a->sm;
    mjModel *m = sm->m;
    mjData *d = sm->d;
    const double h = sm->h, dt = a->dt;
    if (!(dt / h < 1e15)) { /* (long long) of more would be undefined; Python would not end */
        char num[32];
        sm_fmt(num, sizeof num, "%g", dt);
        snprintf(err, n_err, "step size %s s is more than 1e15 physics steps", num);
        return SM_FAILED;
    }
    for (int i = 0; i < N_DRIVE; ++i) d->ctrl[i] = a->inputs[i] + sm->bias[i];
    const double target = d->time + dt;
    const long long n_full = whole_steps(dt, h, NULL); /* then the remainder */
    for (long long k = 0; k < n_full; ++k) physics_step(sm);
    const double rest = target - d->time;
    if (rest > SM_REMAINDER_MIN * h) {
        m->opt.timestep = rest;
        physics_step(sm);
        m->opt.timestep = h;
    }
    d->time = target;
    if (!state_ok(sm)) {
        char num[48];
        sm_fmt(num, sizeof num, "%.4f", d->time);
        snprintf(err, n_err, "the model went unstable at t = %s s (non-finite or excessive "
                 "state); reduce solver.dt or the input", num);
        return SM_UNSTABLE;
    }
    return SM_OK;
}

int sm_model_step(SmModel *sm, const double *inputs, double dt, const SmLog *log, char *err,
                  size_t n_err)
{
    if (sm->dirty) {
        snprintf(err, n_err, "the model data were left invalid by an earlier MuJoCo error");
        return SM_FAILED;
    }
    StepArgs a = {sm, inputs, dt};
    return repaired(sm, run_guarded(log, step_body, &a, err, n_err));
}

/* ---------------------------------------------------------------- outputs */
/* The output program on sensor rows: sd at the communication point, acc of the last step. */
void sm_model_outputs_of(const SmModel *sm, const double *sd, const double *acc, double *out)
{
    const OutProgram *p = &sm->out;
    for (int k = 0; k < p->n_acc; ++k) out[p->acc[k].dst] = acc[p->acc[k].src] + p->acc[k].off;
    for (int k = 0; k < p->n_disp; ++k)
        out[p->disp[k].dst] = sd[p->disp[k].src] + p->disp[k].neg_sd0;
    for (int k = 0; k < p->n_vel; ++k) out[p->vel[k].dst] = sd[p->vel[k].src] + 0.0;
    for (int k = 0; k < p->n_rot; ++k) { /* rotation since t = 0 as a rotation vector */
        double dq[4], rv[3];
        mju_mulQuat(dq, sd + p->rot[k].q, p->rot[k].q0_conj);
        if (dq[0] < 0)
            for (int i = 0; i < 4; ++i) dq[i] = -dq[i];
        mju_quat2Vel(rv, dq, 1.0);
        for (int i = 0; i < 3; ++i) out[p->rot[k].dst[i]] = rv[i];
    }
    double r[9], tot_f[3] = {0, 0, 0}, tot_m[3] = {0, 0, 0};
    const double *seat_pos = acc + p->seat_p;
    mju_quat2Mat(r, acc + p->seat_q); /* row-major; v @ R = world -> seat axes */
    for (int c = 0; c < p->n_parts; ++c) {
        const PartOut *q = &p->parts[c];
        const double *f = acc + q->f, *t = acc + q->t;
        double arm[3], m[3], fs[3], ms[3];
        for (int i = 0; i < 3; ++i) arm[i] = acc[q->p + i] - seat_pos[i];
        m[0] = t[0] + (arm[1] * f[2] - arm[2] * f[1]);
        m[1] = t[1] + (arm[2] * f[0] - arm[0] * f[2]);
        m[2] = t[2] + (arm[0] * f[1] - arm[1] * f[0]);
        for (int i = 0; i < 3; ++i) {
            fs[i] = f[0] * r[i] + f[1] * r[3 + i] + f[2] * r[6 + i];
            ms[i] = m[0] * r[i] + m[1] * r[3 + i] + m[2] * r[6 + i];
        }
        if (p->n_restraints) { /* restraint actuator forces on this part, file order */
            for (int i = 0; i < 3; ++i) {
                double rf = 0.0, rm = 0.0;
                for (int j = 0; j < p->n_restraints; ++j) {
                    const RestraintOut *x = &p->restraints[j];
                    if (x->part != c) continue;
                    rf += x->fmat[i] * acc[x->src];
                    rm += x->mmat[i] * acc[x->src];
                }
                fs[i] = fs[i] + rf;
                ms[i] = ms[i] + rm;
            }
        }
        for (int i = 0; i < 3; ++i) {
            out[q->dst[i]] = fs[i];
            tot_f[i] = c ? tot_f[i] + fs[i] : fs[i];
            tot_m[i] = c ? tot_m[i] + ms[i] : ms[i];
        }
    }
    for (int i = 0; i < 3; ++i) {
        out[p->totals[i]] = tot_f[i];
        out[p->totals[3 + i]] = tot_m[i];
    }
}

/* The outputs of the current sensors (sd) and the last step's (acc). */
void sm_model_outputs(const SmModel *sm, double *out)
{
    sm_model_outputs_of(sm, sm->d->sensordata, sm->acc, out);
}

/* ---------------------------------------------------------------- state */
/* Model state, native doubles (little-endian on linux64):
 *   int64  nstate, nu, nsensordata
 *   double state[nstate]          mjSTATE_INTEGRATION now
 *   double acc[nsensordata]       sensors after mj_step2 of the last physics step
 *   double state0[nstate]         settled state at t = 0     } the settled block:
 *   double ctrl0[nu]              ctrl at t = 0              } restores without
 *   double bias[6]                drive-control bias         } settling into an
 *   double sd0[nsensordata]       sensordata at t = 0        } instance of other params */
size_t sm_model_state_size(const SmModel *sm)
{
    return 3 * sizeof(int64_t) +
           sizeof(double) * ((size_t)sm->nstate + (size_t)sm->m->nsensordata) +
           settled_bytes(sm);
}

typedef struct {
    SmModel *sm;
    char *buf;
    const char *in;
} StateArgs;

static int get_state_body(void *arg, char *err, size_t n_err)
{
    (void)err;
    (void)n_err;
    StateArgs *a = arg;
    SmModel *sm = a->sm;
    const size_t nx = (size_t)sm->nstate * sizeof(double);
    const size_t ns = (size_t)sm->m->nsensordata * sizeof(double);
    const size_t nu = (size_t)sm->m->nu * sizeof(double);
    char *p = a->buf;
    put_sizes(sm, p);
    p += 3 * sizeof(int64_t);
    mj_getState(sm->m, sm->d, sm->scratch, STATE_SPEC);
    memcpy(p, sm->scratch, nx);
    p += nx;
    memcpy(p, sm->acc, ns);
    p += ns;
    memcpy(p, sm->state0, nx);
    p += nx;
    memcpy(p, sm->ctrl0, nu);
    p += nu;
    memcpy(p, sm->bias, sizeof sm->bias);
    p += sizeof sm->bias;
    memcpy(p, sm->sd0, ns);
    return SM_OK;
}

int sm_model_get_state(SmModel *sm, void *buf, size_t size, const SmLog *log, char *err,
                       size_t n_err)
{
    if (size != sm_model_state_size(sm)) {
        snprintf(err, n_err, "state buffer of %zu bytes, the model needs %zu", size,
                 sm_model_state_size(sm));
        return SM_FAILED;
    }
    StateArgs a = {sm, buf, NULL};
    return repaired(sm, run_guarded(log, get_state_body, &a, err, n_err));
}

/* Simulator.set_state: the integration state, positions-stage quantities recomputed
 * (mj_step1), the last step's sensors as they were. */
static int set_state_body(void *arg, char *err, size_t n_err)
{
    (void)err;
    (void)n_err;
    StateArgs *a = arg;
    SmModel *sm = a->sm;
    const size_t nx = (size_t)sm->nstate * sizeof(double);
    const char *p = a->in + 3 * sizeof(int64_t);
    if (sm->dirty) {
        mj_resetData(sm->m, sm->d);
        sm->dirty = 0;
    }
    memcpy(sm->scratch, p, nx);
    mj_setState(sm->m, sm->d, sm->scratch, STATE_SPEC);
    mj_step1(sm->m, sm->d);
    memcpy(sm->acc, p + nx, (size_t)sm->m->nsensordata * sizeof(double));
    return SM_OK;
}

int sm_model_set_state(SmModel *sm, const void *buf, size_t size, const SmLog *log, char *err,
                       size_t n_err)
{
    if (size != sm_model_state_size(sm) || !sizes_match(sm, buf)) {
        snprintf(err, n_err, "the state does not fit the model %s (sizes)", sm->base);
        return SM_FAILED;
    }
    StateArgs a = {sm, NULL, buf};
    return repaired(sm, run_guarded(log, set_state_body, &a, err, n_err));
}

/* ---------------------------------------------------------------- test hooks */
/* Test hook: whole_steps (tests/fmu/test_native_fmu.py holds it equal to seatmodel.steps). */
SM_EXPORT long long seatmodel_whole_steps(double span, double step, int *whole)
{
    return whole_steps(span, step, whole);
}

typedef struct {
    SmModel *sm;
    const char *path;
} SaveArgs;

static int save_body(void *arg, char *err, size_t n_err)
{
    (void)err;
    (void)n_err;
    SaveArgs *a = arg;
    mj_saveModel(a->sm->m, a->path, NULL, 0);
    return SM_OK;
}

int sm_model_save(SmModel *sm, const char *path, const SmLog *log, char *err, size_t n_err)
{
    SaveArgs a = {sm, path};
    return repaired(sm, run_guarded(log, save_body, &a, err, n_err));
}

static int provoke_body(void *arg, char *err, size_t n_err)
{
    (void)arg;
    (void)err;
    (void)n_err;
    mju_warning("deliberate MuJoCo warning (test hook)");
    mju_error("deliberate MuJoCo error (test hook)");
    return SM_OK; /* not reached: mju_error does not return */
}

int sm_provoke_mujoco_error(const SmLog *log, char *err, size_t n_err)
{
    return run_guarded(log, provoke_body, NULL, err, n_err);
}
