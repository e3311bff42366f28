/* Checks of values against the generated variable table (config.h) and their messages:
 * shared by the FMU instance (instance.c) and the Python API's core (core_api.c), so that a
 * bad input gets the same words from both. Numbers are printed as Python's repr() prints
 * them. */
#define _GNU_SOURCE
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1 /* mingw's correctly rounded printf and strtod */
#endif
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checks.h"
#include "platform.h"

/* Python's repr() of a float: shortest round-trip digits, fixed notation for decimal
 * exponents -4 < e <= 16 with at least one digit after the point, else d.ddde+XX. */

SmNum sm_py_repr(double x)
{
    SmNum r;
    if (isnan(x) || isinf(x) || x == 0.0) {
        snprintf(r.s, sizeof r.s, "%s", isnan(x) ? "nan" : isinf(x) ? (x < 0 ? "-inf" : "inf")
                                                          : signbit(x) ? "-0.0" : "0.0");
        return r;
    }
    char e[40], digits[24];
    for (int p = 1; p <= 17; ++p) {
        sm_fmt(e, sizeof e, "%.*e", p - 1, x);
        if (sm_strtod(e, NULL) == x) break;
    }
    const char *q = e + (e[0] == '-');
    int nd = 0;
    for (; *q && *q != 'e'; ++q)
        if (*q != '.') digits[nd++] = *q;
    while (nd > 1 && digits[nd - 1] == '0') --nd;
    const int exp10 = atoi(q + 1), decpt = exp10 + 1;
    char *o = r.s;
    if (x < 0) *o++ = '-';
    if (decpt > -4 && decpt <= 16) {
        if (decpt <= 0) {
            o += sprintf(o, "0.");
            for (int i = 0; i < -decpt; ++i) *o++ = '0';
            memcpy(o, digits, (size_t)nd);
            o += nd;
        } else if (decpt >= nd) {
            memcpy(o, digits, (size_t)nd);
            o += nd;
            for (int i = nd; i < decpt; ++i) *o++ = '0';
            o += sprintf(o, ".0");
        } else {
            memcpy(o, digits, (size_t)decpt);
            o += decpt;
            *o++ = '.';
            memcpy(o, digits + decpt, (size_t)(nd - decpt));
            o += nd - decpt;
        }
        *o = 0;
    } else {
        *o++ = digits[0];
        if (nd > 1) {
            *o++ = '.';
            memcpy(o, digits + 1, (size_t)(nd - 1));
            o += nd - 1;
        }
        sprintf(o, "e%c%02d", exp10 < 0 ? '-' : '+', exp10 < 0 ? -exp10 : exp10);
    }
    return r;
}

/* A bound of variable v as Python printed it (int for Integer kinds, float repr else). */
SmNum sm_bound_repr(const SmVariable *v, int has, double x)
{
    SmNum r;
    if (!has) snprintf(r.s, sizeof r.s, "None");
    else if (v->kind != SM_REAL) snprintf(r.s, sizeof r.s, "%d", (int)x);
    else r = sm_py_repr(x);
    return r;
}

int sm_input_problem(const SmVariable *v, double x, char *msg, size_t n)
{
    if (!isfinite(x)) {
        snprintf(msg, n, "input '%s' set to non-finite value %s", v->name, sm_py_repr(x).s);
        return 1;
    }
    if ((v->has_min && x < v->min) || (v->has_max && x > v->max)) {
        snprintf(msg, n, "input '%s' = %s %s is outside [%s, %s]", v->name, sm_py_repr(x).s,
                 v->unit, sm_bound_repr(v, v->has_min, v->min).s,
                 sm_bound_repr(v, v->has_max, v->max).s);
        return 1;
    }
    return 0;
}

static void enum_text(const SmVariable *v, char *buf, size_t n)
{
    const SmEnumeration *e = &SM_ENUMERATIONS[v->enumeration];
    size_t k = 0;
    buf[0] = 0;
    for (int i = 0; i < e->n_items && k < n; ++i)
        k += (size_t)snprintf(buf + k, n - k, "%s%d %s", i ? ", " : "", i + 1, e->items[i]);
}

int sm_parameter_problem(const SmVariable *v, double x, const char *text, char *msg, size_t n)
{
    if (v->kind == SM_REAL && !isfinite(x)) {
        snprintf(msg, n, "parameter '%s' set to non-finite value %s", v->name, text);
        return 1;
    }
    if (v->has_sentinel && x == v->sentinel) return 0; /* the configuration's shipped value */
    int has_lo = v->has_min, has_hi = v->has_max;
    double lo = v->has_sentinel ? v->explicit_min : v->min, hi = v->max;
    if (v->kind == SM_ENUMERATION) { /* the items bound the value: 1 .. n_items */
        const int n_items = SM_ENUMERATIONS[v->enumeration].n_items;
        lo = (has_lo && lo != 0.0) ? fmax(1.0, lo) : 1.0;
        hi = has_hi ? fmin((double)n_items, hi) : (double)n_items;
        has_lo = has_hi = 1;
    }
    if (!((has_lo && x < lo) || (has_hi && x > hi))) return 0;
    if (v->kind == SM_ENUMERATION) {
        char items[512];
        enum_text(v, items, sizeof items);
        snprintf(msg, n, "invalid value %d for enumeration parameter '%s' (%s); allowed: %s",
                 (int)x, v->name, SM_ENUMERATIONS[v->enumeration].type_name, items);
    } else if (v->has_sentinel) {
        snprintf(msg, n, "parameter '%s' = %s %s is outside [%s, %s] (or %s: the shipped value)",
                 v->name, text, v->unit, sm_bound_repr(v, 1, v->explicit_min).s,
                 sm_bound_repr(v, v->has_max, v->max).s, sm_bound_repr(v, 1, v->sentinel).s);
    } else {
        snprintf(msg, n, "parameter '%s' = %s %s is outside [%s, %s]", v->name, text, v->unit,
                 sm_bound_repr(v, v->has_min, v->min).s, sm_bound_repr(v, v->has_max, v->max).s);
    }
    return 1;
}
