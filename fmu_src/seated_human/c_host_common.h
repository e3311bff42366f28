/* What the plain C hosts c_host.c (FMI 2.0) and c_host3.c (FMI 3.0) share: loading the
 * FMU's library (dlopen on Linux; LoadLibraryW of a UTF-8 path on Windows, so that paths
 * out of the ANSI code page load) and its functions, numbers printed and read with '.'
 * whatever the host's locale, the rows they print, the comma-separated lists and the inputs
 * file of the sweep mode, and on Windows a main() that hands the
 * command line to host_main() as UTF-8. Not part of the FMU's library (a test host's
 * header); include it after <stdio.h>, <stdlib.h>, <string.h>, <stdint.h> and, on Windows,
 * <windows.h>. */
#ifndef SEATMODEL_C_HOST_COMMON_H
#define SEATMODEL_C_HOST_COMMON_H

#ifdef _WIN32
#include <fcntl.h>
#include <io.h>
#include <shellapi.h>
#else
#include <dlfcn.h>
#endif

/* ------------------------------------------------------------------ the library */
#ifdef _WIN32
typedef HMODULE Lib;

static wchar_t *wide(const char *s)
{
    const int n = MultiByteToWideChar(CP_UTF8, 0, s, -1, NULL, 0);
    wchar_t *w = n > 0 ? malloc(sizeof(wchar_t) * (size_t)n) : NULL;
    if (w) MultiByteToWideChar(CP_UTF8, 0, s, -1, w, n);
    return w;
}

/* LoadLibraryW of the full path, as hosts do: the FMU must find its mujoco.dll itself. */
static Lib lib_open(const char *path)
{
    wchar_t *w = wide(path);
    Lib lib = w ? LoadLibraryW(w) : NULL;
    if (!lib) fprintf(stderr, "LoadLibraryW(%s): Windows error %lu\n", path, GetLastError());
    free(w);
    return lib;
}

static void *lib_sym(Lib lib, const char *name)
{
    return (void *)(intptr_t)GetProcAddress(lib, name);
}

static void lib_close(Lib lib) { FreeLibrary(lib); }
#else
typedef void *Lib;

static Lib lib_open(const char *path)
{
    Lib lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) fprintf(stderr, "dlopen: %s\n", dlerror());
    return lib;
}

static void *lib_sym(Lib lib, const char *name) { return dlsym(lib, name); }
static void lib_close(Lib lib) { dlclose(lib); }
#endif

/* The function ``name`` of the FMU's library; if missing, says so and clears ``*ok``. */
static void *sym(Lib lib, const char *name, int *ok)
{
    void *p = lib_sym(lib, name);
    if (!p) {
        fprintf(stderr, "missing %s\n", name);
        *ok = 0;
    }
    return p;
}

/* ------------------------------------------------------------------ numbers */
static char decimal_point = '.'; /* of the host's locale (c_host -L) */

/* %.17g with '.' whatever the host's locale. */
static void put_num(double x)
{
    char buf[40];
    snprintf(buf, sizeof buf, "%.17g", x);
    if (decimal_point != '.')
        for (char *p = buf; *p; ++p)
            if (*p == decimal_point) *p = '.';
    fputs(buf, stdout);
}

/* A number written with '.', whatever the host's locale. */
static double parse_num(const char *text, char **end)
{
    char buf[64];
    size_t n = strlen(text);
    if (decimal_point == '.' || n >= sizeof buf) return strtod(text, end);
    for (size_t i = 0; i <= n; ++i) buf[i] = text[i] == '.' ? decimal_point : text[i];
    char *e;
    const double x = strtod(buf, &e);
    if (end) *end = (char *)text + (e - buf);
    return x;
}

static double num(const char *text) { return parse_num(text, NULL); }

/* "t y1 y2 ...": the numbers of a row, put_num's. */
static void put_row(double t, const double *y, size_t n)
{
    put_num(t);
    for (size_t i = 0; i < n; ++i) {
        putchar(' ');
        put_num(y[i]);
    }
    putchar('\n');
}

/* The integers of a comma-separated list ("1,2,3"), at most ``max``; their count. */
static int parse_list(const char *s, long long *v, int max)
{
    int n = 0;
    while (*s && n < max) {
        char *end;
        v[n++] = strtoll(s, &end, 10);
        if (end == s) break;
        s = *end == ',' ? end + 1 : end;
    }
    return n;
}

/* ------------------------------------------------------------------ the inputs file */
/* All numbers of a file, in order, any number per line (caller frees); NULL if unreadable. */
static double *read_inputs(const char *path, int *n)
{
#ifdef _WIN32
    wchar_t *w = wide(path);
    FILE *fp = w ? _wfopen(w, L"r") : NULL;
    free(w);
#else
    FILE *fp = fopen(path, "r");
#endif
    if (!fp) {
        fprintf(stderr, "cannot open %s\n", path);
        return NULL;
    }
    int cap = 1024;
    double *u = malloc(sizeof(double) * (size_t)cap);
    char line[1024];
    *n = 0;
    while (u && fgets(line, sizeof line, fp)) {
        char *s = line, *end;
        for (double x = parse_num(s, &end); u && end != s; x = parse_num(s, &end)) {
            s = end;
            if (*n == cap) {
                double *more = realloc(u, sizeof(double) * (size_t)(cap *= 2));
                if (!more) {
                    free(u);
                    u = NULL;
                    break;
                }
                u = more;
            }
            u[(*n)++] = x;
        }
    }
    fclose(fp);
    return u;
}

/* ------------------------------------------------------------------ main */
static int host_main(int argc, char **argv);

#ifdef _WIN32
/* The command line as UTF-8 (main's argv is in the ANSI code page). */
int main(void)
{
    int argc = 0;
    wchar_t **wargv = CommandLineToArgvW(GetCommandLineW(), &argc);
    char **argv = calloc((size_t)argc + 1, sizeof(char *));
    if (!wargv || !argv) return 1;
    for (int i = 0; i < argc; ++i) {
        const int n = WideCharToMultiByte(CP_UTF8, 0, wargv[i], -1, NULL, 0, NULL, NULL);
        argv[i] = malloc((size_t)(n > 0 ? n : 1));
        if (!argv[i]) return 1;
        argv[i][0] = 0;
        WideCharToMultiByte(CP_UTF8, 0, wargv[i], -1, argv[i], n, NULL, NULL);
    }
    _setmode(_fileno(stdout), _O_BINARY); /* "\n", as on Linux */
    return host_main(argc, argv);
}
#else
int main(int argc, char **argv) { return host_main(argc, argv); }
#endif

#endif /* SEATMODEL_C_HOST_COMMON_H */
