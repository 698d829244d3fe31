/* A minimal FMI 2.0 Co-Simulation master in C, built natively (gcc, dlopen), for Windows
 * (x86_64-w64-mingw32-gcc, LoadLibrary) and for aarch64 Linux (aarch64-linux-gnu-gcc) by
 * tests/platforms.rs, so that the linux64, win64 and aarch64 binaries of the two FMUs run the same
 * closed loop: the plant's sensed outputs to the controller, its torques back, then both step
 * (Gauss-Seidel, as src/closed_loop.rs).
 *
 * usage: closed_loop PLANT_LIB CONTROLLER_LIB PLANT_GUID CONTROLLER_GUID LAW H STEPS VRS... [MODE K FILE]
 *   VRS: law (controller Integer), then 7 pairs (plant output, controller input) for
 *   phi theta psi p q r alpha, then 2 pairs (controller output, plant input) for tau1 tau2.
 *   MODE save: at point K, after printing it, serialize both FMU states into FILE and go on;
 *   MODE restore: after initialization, restore both FMU states from FILE and go on from point K
 *   (the state carries the time). FILE holds, per unit (plant, then controller), the state's
 *   size as 8 little-endian bytes and then the state as the FMU serialized it.
 * Prints one line per communication point: the step index, then phi theta psi tau1 tau2 as the
 * hexadecimal bit patterns of the doubles (exact, whatever the C library's printf rounds). */
#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#define LOAD(path) ((void *)LoadLibraryA(path))
#define SYM(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#define LOAD(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYM(lib, name) dlsym(lib, name)
#endif

typedef void *Component;
typedef unsigned int Vr;
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*free)(void *);
    void (*step_finished)(void *, int);
    void *env;
} Callbacks;

typedef struct {
    Component (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
    int (*setup)(Component, int, double, double, int, double);
    int (*enter_init)(Component);
    int (*exit_init)(Component);
    int (*set_real)(Component, const Vr *, size_t, const double *);
    int (*get_real)(Component, const Vr *, size_t, double *);
    int (*set_integer)(Component, const Vr *, size_t, const int *);
    int (*do_step)(Component, double, double, int);
    int (*terminate)(Component);
    void (*free_instance)(Component);
    int (*get_state)(Component, void **);
    int (*set_state)(Component, void *);
    int (*free_state)(Component, void **);
    int (*state_size)(Component, void *, size_t *);
    int (*serialize)(Component, void *, char *, size_t);
    int (*deserialize)(Component, const char *, size_t, void **);
} Api;

static void logger(void *env, const char *name, int status, const char *category, const char *message, ...) {
    va_list args;
    (void)env;
    fprintf(stderr, "[%s %d %s] ", name, status, category);
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}

static void fail(const char *what, const char *detail) {
    fprintf(stderr, "closed_loop: %s %s\n", what, detail);
    exit(2);
}

static void *sym(void *lib, const char *name) {
    void *f = SYM(lib, name);
    if (!f) fail("missing symbol", name);
    return f;
}

static Api load(const char *path) {
    void *lib = LOAD(path);
    Api api;
    if (!lib) fail("cannot load", path);
    *(void **)&api.instantiate = sym(lib, "fmi2Instantiate");
    *(void **)&api.setup = sym(lib, "fmi2SetupExperiment");
    *(void **)&api.enter_init = sym(lib, "fmi2EnterInitializationMode");
    *(void **)&api.exit_init = sym(lib, "fmi2ExitInitializationMode");
    *(void **)&api.set_real = sym(lib, "fmi2SetReal");
    *(void **)&api.get_real = sym(lib, "fmi2GetReal");
    *(void **)&api.set_integer = sym(lib, "fmi2SetInteger");
    *(void **)&api.do_step = sym(lib, "fmi2DoStep");
    *(void **)&api.terminate = sym(lib, "fmi2Terminate");
    *(void **)&api.free_instance = sym(lib, "fmi2FreeInstance");
    *(void **)&api.get_state = sym(lib, "fmi2GetFMUstate");
    *(void **)&api.set_state = sym(lib, "fmi2SetFMUstate");
    *(void **)&api.free_state = sym(lib, "fmi2FreeFMUstate");
    *(void **)&api.state_size = sym(lib, "fmi2SerializedFMUstateSize");
    *(void **)&api.serialize = sym(lib, "fmi2SerializeFMUstate");
    *(void **)&api.deserialize = sym(lib, "fmi2DeSerializeFMUstate");
    return api;
}

static void check(int status, const char *what) {
    if (status != 0) fail("not fmi2OK:", what);
}

/* Appends the serialized state of `c` to `f`: its size (8 bytes, little-endian), then the bytes. */
static void save_state(const Api *api, Component c, FILE *f) {
    void *state = NULL;
    size_t size = 0;
    char *bytes;
    unsigned char len[8];
    int i;
    check(api->get_state(c, &state), "fmi2GetFMUstate");
    check(api->state_size(c, state, &size), "fmi2SerializedFMUstateSize");
    bytes = malloc(size);
    if (!bytes) fail("out of memory for", "a state");
    check(api->serialize(c, state, bytes, size), "fmi2SerializeFMUstate");
    for (i = 0; i < 8; i++) len[i] = (unsigned char)((uint64_t)size >> (8 * i));
    if (fwrite(len, 1, 8, f) != 8 || fwrite(bytes, 1, size, f) != size) fail("cannot write", "a state");
    free(bytes);
    check(api->free_state(c, &state), "fmi2FreeFMUstate");
}

/* Reads the next state of `f` (as save_state wrote it) and restores `c` to it. */
static void restore_state(const Api *api, Component c, FILE *f) {
    void *state = NULL;
    uint64_t size = 0;
    char *bytes;
    unsigned char len[8];
    int i;
    if (fread(len, 1, 8, f) != 8) fail("cannot read", "a state's size");
    for (i = 0; i < 8; i++) size |= (uint64_t)len[i] << (8 * i);
    bytes = malloc(size ? size : 1);
    if (!bytes) fail("out of memory for", "a state");
    if (fread(bytes, 1, size, f) != size) fail("cannot read", "a state");
    check(api->deserialize(c, bytes, (size_t)size, &state), "fmi2DeSerializeFMUstate");
    check(api->set_state(c, state), "fmi2SetFMUstate");
    check(api->free_state(c, &state), "fmi2FreeFMUstate");
    free(bytes);
}

static uint64_t bits(double x) {
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

int main(int argc, char **argv) {
    enum { SENSED = 7, TORQUES = 2 };
    Vr law_vr, sense_out[SENSED], sense_in[SENSED], tau_out[TORQUES], tau_in[TORQUES];
    double x[SENSED], u[TORQUES], h;
    int law, i;
    long steps, k, first = 0, save_at = -1;
    const char *mode = NULL;
    Callbacks cb = {logger, calloc, free, NULL, NULL};
    Api plant, ctrl;
    Component p, c;

    enum { ARGS = 8 + 1 + 2 * SENSED + 2 * TORQUES };
    if (argc != ARGS && argc != ARGS + 3) fail("usage:", "see tests/c/closed_loop.c");
    if (argc == ARGS + 3) {
        mode = argv[ARGS];
        if (strcmp(mode, "save") != 0 && strcmp(mode, "restore") != 0) fail("unknown mode", mode);
    }
    plant = load(argv[1]);
    ctrl = load(argv[2]);
    law = atoi(argv[5]);
    h = strtod(argv[6], NULL);
    steps = strtol(argv[7], NULL, 10);
    law_vr = (Vr)strtoul(argv[8], NULL, 10);
    for (i = 0; i < SENSED; i++) {
        sense_out[i] = (Vr)strtoul(argv[9 + 2 * i], NULL, 10);
        sense_in[i] = (Vr)strtoul(argv[10 + 2 * i], NULL, 10);
    }
    for (i = 0; i < TORQUES; i++) {
        tau_out[i] = (Vr)strtoul(argv[9 + 2 * SENSED + 2 * i], NULL, 10);
        tau_in[i] = (Vr)strtoul(argv[10 + 2 * SENSED + 2 * i], NULL, 10);
    }

    p = plant.instantiate("plant", 1, argv[3], "", &cb, 0, 0);
    c = ctrl.instantiate("controller", 1, argv[4], "", &cb, 0, 0);
    if (!p || !c) fail("fmi2Instantiate returned", "NULL");
    check(plant.setup(p, 0, 0.0, 0.0, 0, 0.0), "plant fmi2SetupExperiment");
    check(ctrl.setup(c, 0, 0.0, 0.0, 0, 0.0), "controller fmi2SetupExperiment");
    check(plant.enter_init(p), "plant fmi2EnterInitializationMode");
    check(ctrl.enter_init(c), "controller fmi2EnterInitializationMode");
    check(ctrl.set_integer(c, &law_vr, 1, &law), "controller fmi2SetInteger(law)");
    check(plant.exit_init(p), "plant fmi2ExitInitializationMode");
    check(plant.get_real(p, sense_out, SENSED, x), "plant fmi2GetReal");
    check(ctrl.set_real(c, sense_in, SENSED, x), "controller fmi2SetReal");
    check(ctrl.exit_init(c), "controller fmi2ExitInitializationMode");
    if (mode && strcmp(mode, "restore") == 0) {
        FILE *f = fopen(argv[ARGS + 2], "rb");
        if (!f) fail("cannot open", argv[ARGS + 2]);
        restore_state(&plant, p, f);
        restore_state(&ctrl, c, f);
        fclose(f);
        first = strtol(argv[ARGS + 1], NULL, 10);
    } else if (mode) {
        save_at = strtol(argv[ARGS + 1], NULL, 10);
    }

    for (k = first; k <= steps; k++) {
        double t = (double)k * h;
        check(plant.get_real(p, sense_out, SENSED, x), "plant fmi2GetReal");
        check(ctrl.set_real(c, sense_in, SENSED, x), "controller fmi2SetReal");
        check(ctrl.get_real(c, tau_out, TORQUES, u), "controller fmi2GetReal");
        printf("%ld %016" PRIx64 " %016" PRIx64 " %016" PRIx64 " %016" PRIx64 " %016" PRIx64 "\n", k, bits(x[0]), bits(x[1]),
               bits(x[2]), bits(u[0]), bits(u[1]));
        if (k == save_at) {
            FILE *f = fopen(argv[ARGS + 2], "wb");
            if (!f) fail("cannot create", argv[ARGS + 2]);
            save_state(&plant, p, f);
            save_state(&ctrl, c, f);
            if (fclose(f) != 0) fail("cannot write", argv[ARGS + 2]);
        }
        if (k == steps) break;
        check(plant.set_real(p, tau_in, TORQUES, u), "plant fmi2SetReal");
        check(plant.do_step(p, t, h, 1), "plant fmi2DoStep");
        check(ctrl.do_step(c, t, h, 1), "controller fmi2DoStep");
    }
    check(plant.terminate(p), "plant fmi2Terminate");
    check(ctrl.terminate(c), "controller fmi2Terminate");
    plant.free_instance(p);
    ctrl.free_instance(c);
    return 0;
}
