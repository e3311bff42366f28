/* What differs between the linux64 and the win64 build of the SeatedHuman FMU (platform.c).
 *
 * The FMU's C sources are the same for both platforms; these few functions hide the rest:
 *
 *   - exporting a function from the library (SM_EXPORT);
 *   - numbers read and written with '.' whatever locale the host set (sm_fmt, sm_strtod);
 *   - opening a file by a UTF-8 path (Windows: _wfopen, so that any path works);
 *   - finding MuJoCo: linux64 links libmujoco through RPATH $ORIGIN, win64 loads the
 *     mujoco.dll beside SeatedHuman.dll by its full path (sm_mujoco_load, platform.c).
 *
 * Windows builds use mingw-w64's own printf and strtod (__USE_MINGW_ANSI_STDIO, set at the
 * top of every source before any include): they are correctly rounded (gdtoa), as glibc's
 * are, so "%.17g" writes the same text and strtod reads the same double on both platforms.
 */
#ifndef SEATMODEL_PLATFORM_H
#define SEATMODEL_PLATFORM_H

#include <stddef.h>
#include <stdio.h>

#ifdef _WIN32
#if !__USE_MINGW_ANSI_STDIO
#error "define __USE_MINGW_ANSI_STDIO 1 before any include (correctly rounded printf/strtod)"
#endif
#define SM_EXPORT __declspec(dllexport)
#else
#include <locale.h>
#define SM_EXPORT __attribute__((visibility("default")))
#endif

/* ------------------------------------------------------------------ locale */
/* Numbers in the model files, the MJCF text and the messages are written and read with '.'
 * through sm_fmt and sm_strtod, whatever locale the host set:
 *
 *   linux64: every FMI call runs in a "C" locale of its own thread (uselocale, between
 *            sm_c_locale_enter and sm_c_locale_leave; libmujoco's C calls included), so
 *            these are vsnprintf and strtod;
 *   win64:   msvcrt.dll has no per-thread locale (mingw's _configthreadlocale cannot enable
 *            one), and switching the process's locale would change it under the host's
 *            other threads. So nothing is switched: sm_fmt and sm_strtod translate between
 *            '.' and the decimal point of the current locale of msvcrt.dll (which only a
 *            host using that C runtime can set). MuJoCo reads the MJCF's numbers with C++
 *            streams in the classic locale, in its own C runtime. */
#ifdef _WIN32
typedef int SmCLocale; /* nothing to hold */
typedef struct {
    int unused;
} SmLocaleScope;
#else
typedef locale_t SmCLocale; /* (locale_t)0 if newlocale failed: the call runs as it is */
typedef struct {
    locale_t saved;
} SmLocaleScope;
#endif

void sm_c_locale_new(SmCLocale *c);
void sm_c_locale_free(SmCLocale *c);
/* linux64: the calling thread runs in the "C" locale until sm_c_locale_leave (same scope).
 * win64: nothing. */
void sm_c_locale_enter(SmCLocale *c, SmLocaleScope *scope);
void sm_c_locale_leave(SmCLocale *c, SmLocaleScope *scope);

/* snprintf of a format whose conversions are numbers only (no %s: a text's own commas
 * would be taken for decimal points), with '.' as the decimal point; returns the length
 * written (as snprintf: the length needed if n was too small). */
int sm_fmt(char *buf, size_t n, const char *fmt, ...) __attribute__((format(gnu_printf, 3, 4)));

/* strtod of a number written with '.' (and no other decimal point). */
double sm_strtod(const char *s, char **end);

/* ------------------------------------------------------------------ files */
/* fopen of a UTF-8 path. */
FILE *sm_fopen(const char *path, const char *mode);

/* ------------------------------------------------------------------ MuJoCo */
/* Make MuJoCo callable: 1, or 0 with the reason in err. Call before any MuJoCo function;
 * thread-safe, the work is done once per process. linux64: nothing to do (the loader
 * found libmujoco through RPATH $ORIGIN). win64: see platform.c. */
int sm_mujoco_load(char *err, size_t n_err);

#endif
