/* A minimal FMI 2.0 Co-Simulation master for Windows, built with mingw-w64 and run under Wine
 * by tests/win64.rs: it loads the controller and plant DLLs of the packaged FMUs, couples them
 * as the harness does (Gauss-Seidel: the plant's y and mu into the controller, then the
 * controller's u into the plant, then both step), and writes y at every communication point.
 *
 * Usage: master CONTROLLER.dll PLANT.dll CONTROLLER_GUID PLANT_GUID CONTROLLER_RESOURCES_URI
 *        PLANT_RESOURCES_URI VR_PLANT_Y VR_PLANT_MU VR_CONTROLLER_Y VR_CONTROLLER_MU
 *        VR_CONTROLLER_U VR_PLANT_U VR_ACTUATOR ACTUATOR STEPS STEP_S OUT.csv
 *        [i:VR=INTEGER | s:VR=TEXT]...   plant parameters set before initialization
 *
 * A resources URI of "-" passes an empty fmuResourceLocation.
 * The FMI 2.0 types are declared here from the standard's signatures (no headers needed). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <windows.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef int fmi2Status;
typedef const char *fmi2String;

typedef struct {
    void (*logger)(void *, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(fmi2String, int, fmi2String, fmi2String,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real,
                                      fmi2Boolean, fmi2Real);
typedef fmi2Status (*Mode)(fmi2Component);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t,
                              const fmi2Real *);
typedef fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t,
                                 const fmi2Integer *);
typedef fmi2Status (*SetString)(fmi2Component, const fmi2ValueReference *, size_t,
                                const fmi2String *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);

typedef struct {
    Instantiate instantiate;
    SetupExperiment setup_experiment;
    Mode enter_initialization, exit_initialization, terminate;
    GetReal get_real;
    SetReal set_real;
    SetInteger set_integer;
    SetString set_string;
    DoStep do_step;
    FreeInstance free_instance;
} Api;

static void logger(void *env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    va_list args;
    va_start(args, message);
    fprintf(stderr, "%s [%s, status %d]: ", instance, category, status);
    vfprintf(stderr, message, args);
    fputc('\n', stderr);
    va_end(args);
}

static void fail(const char *what) {
    fprintf(stderr, "master: %s\n", what);
    exit(1);
}

static FARPROC symbol(HMODULE lib, const char *name) {
    FARPROC f = GetProcAddress(lib, name);
    if (!f) {
        fprintf(stderr, "master: the DLL exports no %s\n", name);
        exit(1);
    }
    return f;
}

static Api load(const char *path) {
    HMODULE lib = LoadLibraryA(path);
    if (!lib) {
        fprintf(stderr, "master: cannot load %s (error %lu)\n", path, GetLastError());
        exit(1);
    }
    Api a;
    a.instantiate = (Instantiate)symbol(lib, "fmi2Instantiate");
    a.setup_experiment = (SetupExperiment)symbol(lib, "fmi2SetupExperiment");
    a.enter_initialization = (Mode)symbol(lib, "fmi2EnterInitializationMode");
    a.exit_initialization = (Mode)symbol(lib, "fmi2ExitInitializationMode");
    a.terminate = (Mode)symbol(lib, "fmi2Terminate");
    a.get_real = (GetReal)symbol(lib, "fmi2GetReal");
    a.set_real = (SetReal)symbol(lib, "fmi2SetReal");
    a.set_integer = (SetInteger)symbol(lib, "fmi2SetInteger");
    a.set_string = (SetString)symbol(lib, "fmi2SetString");
    a.do_step = (DoStep)symbol(lib, "fmi2DoStep");
    a.free_instance = (FreeInstance)symbol(lib, "fmi2FreeInstance");
    return a;
}

static void check(fmi2Status s, const char *what) {
    if (s != 0) {
        fprintf(stderr, "master: %s returned status %d\n", what, s);
        exit(1);
    }
}

int main(int argc, char **argv) {
    if (argc < 18) fail("expected at least 17 arguments (see master.c)");
    Api c = load(argv[1]), p = load(argv[2]);
    fmi2ValueReference plant_out[2] = {atoi(argv[7]), atoi(argv[8])};
    fmi2ValueReference controller_in[2] = {atoi(argv[9]), atoi(argv[10])};
    fmi2ValueReference controller_u = atoi(argv[11]), plant_u = atoi(argv[12]);
    fmi2ValueReference actuator_vr = atoi(argv[13]);
    fmi2Integer actuator = atoi(argv[14]);
    long steps = atol(argv[15]);
    double h = atof(argv[16]);
    FILE *out = fopen(argv[17], "w");
    if (!out) fail("cannot write the output file");

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    const char *c_uri = strcmp(argv[5], "-") ? argv[5] : "";
    const char *p_uri = strcmp(argv[6], "-") ? argv[6] : "";
    fmi2Component ci = c.instantiate("controller", 1, argv[3], c_uri, &callbacks, 0, 0);
    fmi2Component pi = p.instantiate("plant", 1, argv[4], p_uri, &callbacks, 0, 0);
    if (!ci || !pi) fail("fmi2Instantiate failed");
    double stop = steps * h;
    check(c.setup_experiment(ci, 0, 0.0, 0.0, 1, stop), "controller fmi2SetupExperiment");
    check(p.setup_experiment(pi, 0, 0.0, 0.0, 1, stop), "plant fmi2SetupExperiment");
    check(c.set_integer(ci, &actuator_vr, 1, &actuator), "fmi2SetInteger actuator");
    for (int k = 18; k < argc; k++) {
        const char *eq = strchr(argv[k], '=');
        if (!eq || strlen(argv[k]) < 3 || argv[k][1] != ':') fail("a plant parameter is i:VR=INTEGER or s:VR=TEXT");
        fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[k] + 2);
        if (argv[k][0] == 'i') {
            fmi2Integer value = atoi(eq + 1);
            check(p.set_integer(pi, &vr, 1, &value), "plant fmi2SetInteger");
        } else {
            fmi2String value = eq + 1;
            check(p.set_string(pi, &vr, 1, &value), "plant fmi2SetString");
        }
    }
    check(c.enter_initialization(ci), "controller fmi2EnterInitializationMode");
    check(p.enter_initialization(pi), "plant fmi2EnterInitializationMode");

    double y_mu[2], u;
    for (long n = 0;; n++) {
        double t = n * h;
        check(p.get_real(pi, plant_out, 2, y_mu), "plant fmi2GetReal y, mu");
        check(c.set_real(ci, controller_in, 2, y_mu), "controller fmi2SetReal y, mu");
        check(c.get_real(ci, &controller_u, 1, &u), "controller fmi2GetReal u");
        check(p.set_real(pi, &plant_u, 1, &u), "plant fmi2SetReal u");
        if (n == 0) {
            check(c.exit_initialization(ci), "controller fmi2ExitInitializationMode");
            check(p.exit_initialization(pi), "plant fmi2ExitInitializationMode");
            /* The first point is propagated again in step mode, as the harness does. */
            check(p.get_real(pi, plant_out, 2, y_mu), "plant fmi2GetReal y, mu");
            check(c.set_real(ci, controller_in, 2, y_mu), "controller fmi2SetReal y, mu");
            check(c.get_real(ci, &controller_u, 1, &u), "controller fmi2GetReal u");
            check(p.set_real(pi, &plant_u, 1, &u), "plant fmi2SetReal u");
        }
        fprintf(out, "%ld,%.17g,%.17g\n", n, y_mu[0], u);
        if (n == steps) break;
        check(c.do_step(ci, t, h, 1), "controller fmi2DoStep");
        check(p.do_step(pi, t, h, 1), "plant fmi2DoStep");
    }
    c.terminate(ci);
    p.terminate(pi);
    c.free_instance(ci);
    p.free_instance(pi);
    fclose(out);
    return 0;
}
