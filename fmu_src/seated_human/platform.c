/* The platform layer of the SeatedHuman FMU (platform.h): linux64 and win64.
 *
 * win64: how SeatedHuman.dll finds mujoco.dll
 * -------------------------------------------
 * A DLL that imports mujoco.dll the ordinary way gets whatever the Windows loader finds
 * under that name: the search starts in the host application's directory (not the FMU's),
 * then the system directories, the working directory and PATH, and a mujoco.dll that the
 * host or another FMU already loaded, of whatever version, is taken as it is. None of these
 * is the FMU's binaries/win64/mujoco.dll unless the host happens to load FMUs with
 * LOAD_WITH_ALTERED_SEARCH_PATH or to add that directory to the DLL search path itself.
 *
 * So SeatedHuman.dll has no import of mujoco.dll at all. sm_mujoco_load, which
 * fmi2Instantiate calls before any MuJoCo function, loads it once per process:
 *
 *   1. the directory of this DLL (GetModuleHandleExW on one of its own addresses, then
 *      GetModuleFileNameW: wide characters, so any path works) + "mujoco.dll";
 *   2. LoadLibraryExW(that path, LOAD_WITH_ALTERED_SEARCH_PATH): exactly that file (by full
 *      path, so not a module of the same name loaded from elsewhere), and mujoco.dll's own
 *      dependencies (the MSVC runtime) searched from its directory first;
 *   3. mj_version() of that file must be the mjVERSION_HEADER of the headers the FMU was
 *      compiled with;
 *   4. GetProcAddress of every function of SM_MUJOCO_FUNCTIONS (mujoco_api.h) into the
 *      table sm_mujoco, through which the model code calls MuJoCo.
 *
 * A failure of any step makes fmi2Instantiate fail with a message naming the file and the
 * reason; there is no instance then, so no MuJoCo function is called through an empty
 * table. The module is never released: instances of the FMU may come and go, MuJoCo stays.
 * (Delay loading would do the same with a loader hook, but GNU ld does not fill in the
 * delay-import directory and mingw's delay-load helper is not safe for concurrent first
 * calls; a table of 26 functions is simpler to get right.)
 */
#define _GNU_SOURCE
#if defined(_WIN32) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1 /* mingw's correctly rounded printf and strtod */
#endif
#include <ctype.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "config.h" /* SM_USES_MUJOCO */
#include "platform.h"

#ifndef _WIN32
/* ==================================================================== linux64 */
/* The locale of this thread only (uselocale): the host's own locale is untouched. */
void sm_c_locale_new(SmCLocale *c) { *c = newlocale(LC_ALL_MASK, "C", (locale_t)0); }

void sm_c_locale_free(SmCLocale *c)
{
    if (*c) freelocale(*c);
    *c = (locale_t)0;
}

void sm_c_locale_enter(SmCLocale *c, SmLocaleScope *scope)
{
    scope->saved = *c ? uselocale(*c) : (locale_t)0;
}

void sm_c_locale_leave(SmCLocale *c, SmLocaleScope *scope)
{
    if (*c) uselocale(scope->saved);
}

int sm_fmt(char *buf, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    const int k = vsnprintf(buf, n, fmt, ap); /* the call's locale is "C" */
    va_end(ap);
    return k;
}

double sm_strtod(const char *s, char **end) { return strtod(s, end); }

FILE *sm_fopen(const char *path, const char *mode) { return fopen(path, mode); }

int sm_mujoco_load(char *err, size_t n_err)
{
    (void)err;
    (void)n_err;
    return 1; /* libmujoco is a NEEDED library found through RPATH $ORIGIN */
}

#else
/* ==================================================================== win64 */
#include <windows.h>
#include <locale.h>

#if SM_USES_MUJOCO
#define SM_MUJOCO_TABLE /* the table's members under the real names, no call macros */
#include "mujoco_api.h"
#endif

/* ---------------------------------------------------------------- locale */
void sm_c_locale_new(SmCLocale *c) { *c = 1; }
void sm_c_locale_free(SmCLocale *c) { *c = 0; }
void sm_c_locale_enter(SmCLocale *c, SmLocaleScope *scope) { (void)c; (void)scope; }
void sm_c_locale_leave(SmCLocale *c, SmLocaleScope *scope) { (void)c; (void)scope; }

/* The decimal point of msvcrt.dll's current locale, NULL if it is '.'. */
static const char *decimal_point(void)
{
    const struct lconv *lc = localeconv();
    const char *dp = lc ? lc->decimal_point : NULL;
    return (dp && dp[0] && strcmp(dp, ".") != 0) ? dp : NULL;
}

int sm_fmt(char *buf, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    const int k = vsnprintf(buf, n, fmt, ap);
    va_end(ap);
    const char *dp = decimal_point();
    if (k < 0 || n == 0 || !dp) return k;
    const size_t ndp = strlen(dp);
    char *w = buf;
    for (const char *r = buf; *r;) {
        if (strncmp(r, dp, ndp) == 0) {
            *w++ = '.';
            r += ndp;
        } else {
            *w++ = *r++;
        }
    }
    *w = 0;
    return (size_t)k < n ? (int)(w - buf) : k;
}

double sm_strtod(const char *s, char **end)
{
    const char *dp = decimal_point();
    if (!dp) return strtod(s, end);
    /* the number's characters with '.' as the locale's decimal point (a character that
     * is the locale's decimal point itself is not one here: it ends the number) */
    enum { N = 160 };
    char buf[N];
    size_t from[N]; /* position in s of each character of buf */
    const size_t ndp = strlen(dp);
    size_t k = 0, i = 0;
    while (isspace((unsigned char)s[i])) ++i;
    for (; s[i] && k + ndp < N - 1; ++i) {
        if (s[i] == '.') {
            for (size_t j = 0; j < ndp; ++j) from[k + j] = i;
            memcpy(buf + k, dp, ndp);
            k += ndp;
        } else if (isalnum((unsigned char)s[i]) || s[i] == '+' || s[i] == '-') {
            from[k] = i;
            buf[k++] = s[i];
        } else {
            break;
        }
    }
    from[k] = i;
    buf[k] = 0;
    char *e;
    const double x = strtod(buf, &e);
    if (end) *end = (char *)s + (e == buf ? 0 : from[e - buf]);
    return x;
}

/* ---------------------------------------------------------------- files */
static wchar_t *utf8_to_wide(const char *s)
{
    const int n = MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, s, -1, NULL, 0);
    wchar_t *w = n > 0 ? malloc(sizeof(wchar_t) * (size_t)n) : NULL;
    if (w && MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, s, -1, w, n) != n) {
        free(w);
        w = NULL;
    }
    return w;
}

#if SM_USES_MUJOCO
static void wide_to_utf8(const wchar_t *w, char *out, size_t n)
{
    if (n == 0) return;
    if (WideCharToMultiByte(CP_UTF8, 0, w, -1, out, (int)n, NULL, NULL) <= 0) out[0] = 0;
    out[n - 1] = 0;
}
#endif

/* A path that is not UTF-8 (a host passing its ANSI code page) is opened as it is. */
FILE *sm_fopen(const char *path, const char *mode)
{
    wchar_t *wpath = utf8_to_wide(path), *wmode = utf8_to_wide(mode);
    FILE *fp = (wpath && wmode) ? _wfopen(wpath, wmode) : !wpath ? fopen(path, mode) : NULL;
    free(wpath);
    free(wmode);
    return fp;
}

#if SM_USES_MUJOCO
/* ---------------------------------------------------------------- mujoco.dll */
SmMujocoApi sm_mujoco;

static INIT_ONCE load_once = INIT_ONCE_STATIC_INIT;
static int loaded;            /* steps 1-4 succeeded */
static char load_error[1536]; /* why they did not */

/* "<message> (Windows error <code>)" of GetLastError. */
static void last_error(char *out, size_t n)
{
    const DWORD code = GetLastError();
    wchar_t text[512];
    char utf8[1024];
    if (!FormatMessageW(FORMAT_MESSAGE_FROM_SYSTEM | FORMAT_MESSAGE_IGNORE_INSERTS, NULL,
                        code, 0, text, sizeof text / sizeof *text, NULL))
        text[0] = 0;
    wide_to_utf8(text, utf8, sizeof utf8);
    size_t k = strlen(utf8);
    while (k && (utf8[k - 1] == '\n' || utf8[k - 1] == '\r' || utf8[k - 1] == ' '))
        utf8[--k] = 0;
    snprintf(out, n, "%s (Windows error %lu)", utf8, (unsigned long)code);
}

/* Full path of the mujoco.dll beside this DLL (steps 1): a new string, or NULL. */
static wchar_t *beside_this_dll(void)
{
    enum { N = 32768 }; /* the longest path Windows has */
    static const wchar_t name[] = L"mujoco.dll";
    HMODULE self = NULL;
    wchar_t *path = malloc(sizeof(wchar_t) * N);
    DWORD len = 0;
    if (path && GetModuleHandleExW(GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS |
                                       GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
                                   (LPCWSTR)(void *)&beside_this_dll, &self))
        len = GetModuleFileNameW(self, path, N);
    if (len == 0 || len >= N) {
        free(path);
        return NULL;
    }
    DWORD dir = len;
    while (dir > 0 && path[dir - 1] != L'\\' && path[dir - 1] != L'/') --dir;
    if (dir + sizeof name / sizeof *name > N) {
        free(path);
        return NULL;
    }
    memcpy(path + dir, name, sizeof name);
    return path;
}

static BOOL CALLBACK load_mujoco(PINIT_ONCE once, PVOID param, PVOID *context)
{
    (void)once;
    (void)param;
    (void)context;
    char where[4096] = "", why[1024];
    wchar_t *path = beside_this_dll();
    if (!path) {
        last_error(why, sizeof why);
        snprintf(load_error, sizeof load_error, "cannot find the FMU's own directory: %s",
                 why);
        return TRUE;
    }
    wide_to_utf8(path, where, sizeof where);
    HMODULE mj = LoadLibraryExW(path, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
    free(path);
    if (!mj) {
        last_error(why, sizeof why);
        snprintf(load_error, sizeof load_error, "cannot load %.1024s: %s (it needs the "
                 "Microsoft Visual C++ 2015-2022 runtime: VCRUNTIME140.dll, MSVCP140.dll)",
                 where, why);
        return TRUE;
    }
    const char *missing = NULL;
#define SM_MUJOCO_RESOLVE(f)                                                                \
    sm_mujoco.f = (__typeof__(sm_mujoco.f))(void (*)(void))GetProcAddress(mj, #f);        \
    if (!sm_mujoco.f && !missing) missing = #f;
    SM_MUJOCO_FUNCTIONS(SM_MUJOCO_RESOLVE)
#undef SM_MUJOCO_RESOLVE
    const int version = sm_mujoco.mj_version ? sm_mujoco.mj_version() : -1;
    if (version != mjVERSION_HEADER) {
        snprintf(load_error, sizeof load_error, "%.1024s is MuJoCo version %d, the FMU was "
                 "compiled for %d", where, version, mjVERSION_HEADER);
    } else if (missing) {
        snprintf(load_error, sizeof load_error, "%.1024s has no function %s", where, missing);
    } else {
        loaded = 1; /* mj stays loaded for the life of the process */
        return TRUE;
    }
    memset(&sm_mujoco, 0, sizeof sm_mujoco);
    FreeLibrary(mj);
    return TRUE;
}

int sm_mujoco_load(char *err, size_t n_err)
{
    InitOnceExecuteOnce(&load_once, load_mujoco, NULL, NULL);
    if (!loaded) snprintf(err, n_err, "%s", load_error);
    return loaded;
}
#endif /* SM_USES_MUJOCO */
#endif
