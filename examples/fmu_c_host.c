/* A minimal FMI 2.0 co-simulation host in C: no Python in the process until the FMU brings it.
 *
 * It runs the FMU of `airspring fmu` the way a non-Python tool (a multibody program, a C++
 * master) would: 100 steps of 1 ms under z = 3 mm sin(2 pi 5 Hz t), printing the force.
 * Value references 0, 1, 2 are z, zdot, F (modelDescription.xml). docs/fmu.md, "The Python it needs".
 *
 *   airspring fmu examples/lfd_2chamber.toml --out lfd.fmu && mkdir lfd && (cd lfd && unzip -q ../lfd.fmu)
 *   gcc -o fmu_c_host examples/fmu_c_host.c -I$(python -c "import fmpy, os; print(os.path.dirname(fmpy.__file__))")/c-code -ldl -lm
 *   GUID=$(grep -o 'guid="[^"]*"' lfd/modelDescription.xml | cut -d'"' -f2)
 *   LD_PRELOAD=$(python -c "import sysconfig as s; print(s.get_config_var('LIBDIR') + '/' + s.get_config_var('LDLIBRARY'))") \
 *   PYTHONPATH=<site-packages with airspring> ./fmu_c_host $PWD/lfd $GUID
 */
#include <stdio.h>
#include <stdlib.h>
#include <stdarg.h>
#include <string.h>
#include <math.h>
#include <dlfcn.h>
#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String cat, fmi2String msg, ...) {
    va_list ap; va_start(ap, msg); printf("[%s %d] ", name, status); vprintf(msg, ap); printf("\n"); va_end(ap);
}
#define LOAD(f) f##TYPE *f = (f##TYPE *) dlsym(h, #f); if (!f) { printf("missing %s\n", #f); return 1; }
int main(int argc, char **argv) {
    const char *dir = argv[1], *guid = argv[2];
    char lib[4096], uri[4096];
    snprintf(lib, sizeof lib, "%s/binaries/linux64/AirspringLFD.so", dir);
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    void *h = dlopen(lib, RTLD_NOW | RTLD_LOCAL);
    if (!h) { printf("dlopen: %s\n", dlerror()); return 1; }
    LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode) LOAD(fmi2ExitInitializationMode)
    LOAD(fmi2SetReal) LOAD(fmi2GetReal) LOAD(fmi2DoStep) LOAD(fmi2Terminate) LOAD(fmi2FreeInstance)
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("lfd", fmi2CoSimulation, guid, uri, &cb, fmi2False, fmi2False);
    if (!c) { printf("instantiate failed\n"); return 1; }
    fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    fmi2EnterInitializationMode(c);
    fmi2ValueReference in[2] = {0, 1}, out[1] = {2};
    double a = 3e-3, w = 2 * M_PI * 5.0, dt = 1e-3, u[2] = {0.0, a * w}, F = 0;
    fmi2SetReal(c, in, 2, u);
    fmi2ExitInitializationMode(c);
    for (int k = 0; k < 100; k++) {
        double t = k * dt;
        u[0] = a * sin(w * t); u[1] = a * w * cos(w * t);
        fmi2SetReal(c, in, 2, u);
        if (fmi2DoStep(c, t, dt, fmi2True) != fmi2OK) { printf("doStep failed at %g\n", t); return 1; }
        fmi2GetReal(c, out, 1, &F);
        if (k % 25 == 24) printf("t = %.3f s  F = %.6f N\n", t + dt, F);
    }
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    printf("done\n");
    return 0;
}
