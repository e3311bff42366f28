/* Interface between the FMU loader (Python start-up, fmu_loader.c) and the FMI 2.0
 * bridge (fmu_bridge.c); both are compiled into the FMU's one shared library. */
#ifndef SEATMODEL_FMU_LOADER_H
#define SEATMODEL_FMU_LOADER_H

#include "pyapi.h" /* first: includes Python.h */

#include <stddef.h>

#include "fmi2_abi.h"

/* Make sure a CPython of the compile-time version runs in this process (start it from
 * <resources>/python_interpreter.txt or SEATMODEL_FMU_PYTHON if the process has none) and
 * fill the table py. Thread-safe; cheap after the first success. Returns 0 and a message
 * (with how to fix it) in err on failure. */
int loader_ensure_python(const char *resources, char *err, size_t errlen);

/* file:///a%20b/resources -> /a b/resources (no trailing slash). */
void loader_uri_to_path(const char *uri, char *out, size_t n);

/* Remove leading and trailing blanks and line ends in place. */
void loader_strip(char *s);

#endif
