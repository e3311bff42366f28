/* Checks of values against the generated variable table and their messages (checks.c):
 * the FMU instance and the Python API's core use the same ones. */
#ifndef SEATMODEL_CHECKS_H
#define SEATMODEL_CHECKS_H

#include <stddef.h>

#include "config.h"

/* A number as text. */
typedef struct {
    char s[48];
} SmNum;

/* Python's repr() of a float: shortest round-trip digits, fixed notation for decimal
 * exponents -4 < e <= 16 with at least one digit after the point, else d.ddde+XX. */
SmNum sm_py_repr(double x);

/* A bound of variable v as Python printed it (int for Integer kinds, float repr else;
 * "None" when it has none). */
SmNum sm_bound_repr(const SmVariable *v, int has, double x);

/* 1 and the problem in msg if input x of v is non-finite or outside [min, max], else 0. */
int sm_input_problem(const SmVariable *v, double x, char *msg, size_t n);

/* 1 and the problem in msg if parameter value x of v (Integer kinds: an integer; `text`:
 * the value as given) is non-finite, or neither v's shipped-value sentinel nor within its
 * range (an enumeration's: its items), else 0. */
int sm_parameter_problem(const SmVariable *v, double x, const char *text, char *msg, size_t n);

#endif
