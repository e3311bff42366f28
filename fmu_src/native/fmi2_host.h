/* Host side of FMI 2.0 co-simulation for seatmodel's plain C hosts (the test host and the
 * benchmark host): the functions they call, looked up in an FMU's binary. Header only. */
#ifndef SEATMODEL_FMI2_HOST_H
#define SEATMODEL_FMI2_HOST_H

#include <dlfcn.h>
#include <stdio.h>

#include "fmi2_abi.h"

typedef struct {
    void *lib;
    fmi2Component (*fmi2Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    fmi2Status (*fmi2SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real,
                                      fmi2Boolean, fmi2Real);
    fmi2Status (*fmi2EnterInitializationMode)(fmi2Component);
    fmi2Status (*fmi2ExitInitializationMode)(fmi2Component);
    fmi2Status (*fmi2SetInteger)(fmi2Component, const fmi2ValueReference[], size_t,
                                 const fmi2Integer[]);
    fmi2Status (*fmi2GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*fmi2SetReal)(fmi2Component, const fmi2ValueReference[], size_t,
                              const fmi2Real[]);
    fmi2Status (*fmi2DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*fmi2Terminate)(fmi2Component);
    void (*fmi2FreeInstance)(fmi2Component);
} Fmi2Host;

/* Load <dir>/binaries/linux64/<id>.so and look up the functions; 0 (message on stderr) if
 * the library or a function is missing. Fills uri with the resources URI for Instantiate. */
static inline int fmi2_host_load(Fmi2Host *h, const char *dir, const char *id, char *uri,
                                 size_t uri_len)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    snprintf(uri, uri_len, "file://%s/resources", dir);
    h->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h->lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 0;
    }
#define FMI2_HOST_SYM(name)                                                                \
    *(void **)(&h->name) = dlsym(h->lib, #name);                                           \
    if (!h->name) {                                                                        \
        fprintf(stderr, "missing %s\n", #name);                                            \
        return 0;                                                                          \
    }
    FMI2_HOST_SYM(fmi2Instantiate)
    FMI2_HOST_SYM(fmi2SetupExperiment)
    FMI2_HOST_SYM(fmi2EnterInitializationMode)
    FMI2_HOST_SYM(fmi2ExitInitializationMode)
    FMI2_HOST_SYM(fmi2SetInteger)
    FMI2_HOST_SYM(fmi2GetReal)
    FMI2_HOST_SYM(fmi2SetReal)
    FMI2_HOST_SYM(fmi2DoStep)
    FMI2_HOST_SYM(fmi2Terminate)
    FMI2_HOST_SYM(fmi2FreeInstance)
#undef FMI2_HOST_SYM
    return 1;
}

#endif
