/* A small FMI 2.0 host (Co-Simulation and Model Exchange), compiled for each platform the FMUs
 * carry (natively, with mingw for Windows, with aarch64 gcc for Linux ARM), so that the same
 * calls run on the same library built for each platform and their transcripts can be compared
 * byte for byte.
 *
 *     fmi_host LIBRARY SCRIPT > TRANSCRIPT
 *
 * SCRIPT has one call a line (written by `cargo xtask cross-test`):
 *     instantiate GUID [me] | setup STOP | enter | exit | real VR HEXBITS | int VR N | bool VR N
 *     string VR HEXBYTES | outputs r|i|b VR... | steps N DT_HEXBITS | getstate | setstate
 *     roundtrip | free
 *     me_steps N H_HEXBITS: N explicit Euler steps of H through the Model Exchange functions,
 *         stopping at every time event (the first call leaves Event Mode)
 *     jacobian UNKNOWN_VR,... KNOWN_VR,...: fmi2GetDirectionalDerivative for each known's unit
 *         seed
 * Every status, every logged message and every output value (Reals as their 64 bits in hex)
 * goes to stdout, so two platforms agree only if their transcripts are identical. */
#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef int fmi2Status;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;
typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;

#define MAX_OUTPUTS 256
static fmi2ValueReference out_vr[3][MAX_OUTPUTS];
static size_t out_n[3];
static double now;

static void logger(void *env, const char *instance, fmi2Status status, const char *category,
                   const char *message, ...) {
    char text[16384];
    va_list args;
    (void)env;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "(null)", args);
    va_end(args);
    printf("log %s %d %s %s\n", instance ? instance : "(null)", status,
           category ? category : "(null)", text);
}

static void *library;
static void *symbol(const char *name) {
#ifdef _WIN32
    void *f = (void *)GetProcAddress((HMODULE)library, name);
#else
    void *f = dlsym(library, name);
#endif
    if (!f) {
        fprintf(stderr, "fmi_host: the library does not export %s\n", name);
        exit(2);
    }
    return f;
}

static uint64_t bits(double x) {
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    return b;
}
static int hex_digit(char c) {
    return c <= '9' ? c - '0' : (c | 0x20) - 'a' + 10;
}
/* "HEX,HEX,..." or "N,N,..." (base 10) into at most MAX_OUTPUTS value references. */
static size_t refs_of(char *list, fmi2ValueReference *refs) {
    size_t n = 0;
    for (char *w = list; w && *w && n < MAX_OUTPUTS; n++) {
        refs[n] = (fmi2ValueReference)strtoul(w, &w, 10);
        if (*w == ',') w++;
    }
    return n;
}
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference *, size_t,
                                 fmi2Integer *);
/* The statuses of the three getters, then every output chosen by `outputs`, and the line's end. */
static void print_outputs(fmi2Component c, GetReal get_real, GetInteger get_int,
                          GetInteger get_bool) {
    fmi2Real r[MAX_OUTPUTS];
    fmi2Integer i[MAX_OUTPUTS];
    fmi2Boolean b[MAX_OUTPUTS];
    fmi2Status sr = get_real(c, out_vr[0], out_n[0], r);
    fmi2Status si = get_int(c, out_vr[1], out_n[1], i);
    fmi2Status sb = get_bool(c, out_vr[2], out_n[2], b);
    printf("%d%d%d", sr, si, sb);
    for (size_t j = 0; j < out_n[0]; j++) printf(" %016" PRIx64, bits(r[j]));
    for (size_t j = 0; j < out_n[1]; j++) printf(" %d", i[j]);
    for (size_t j = 0; j < out_n[2]; j++) printf(" %d", b[j]);
    printf("\n");
}
static double real_of(const char *hex) {
    uint64_t b = strtoull(hex, NULL, 16);
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}

int main(int argc, char **argv) {
    static char out_buffer[1 << 20];
    setvbuf(stdout, out_buffer, _IOFBF, sizeof out_buffer);
    if (argc != 3) {
        fprintf(stderr, "usage: fmi_host LIBRARY SCRIPT\n");
        return 2;
    }
#ifdef _WIN32
    library = (void *)LoadLibraryA(argv[1]);
#else
    library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
#endif
    if (!library) {
        fprintf(stderr, "fmi_host: cannot load %s\n", argv[1]);
        return 2;
    }
    FILE *script = fopen(argv[2], "r");
    if (!script) {
        fprintf(stderr, "fmi_host: cannot read %s\n", argv[2]);
        return 2;
    }

    fmi2Component (*instantiate)(const char *, int, const char *, const char *,
                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean) =
        (fmi2Component(*)(const char *, int, const char *, const char *,
                          const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean))
            symbol("fmi2Instantiate");
    fmi2Status (*setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) =
        (fmi2Status(*)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real))
            symbol("fmi2SetupExperiment");
    fmi2Status (*enter)(fmi2Component) =
        (fmi2Status(*)(fmi2Component))symbol("fmi2EnterInitializationMode");
    fmi2Status (*exit_init)(fmi2Component) =
        (fmi2Status(*)(fmi2Component))symbol("fmi2ExitInitializationMode");
    fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *) =
        (fmi2Status(*)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *))
            symbol("fmi2SetReal");
    fmi2Status (*set_int)(fmi2Component, const fmi2ValueReference *, size_t,
                          const fmi2Integer *) =
        (fmi2Status(*)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *))
            symbol("fmi2SetInteger");
    fmi2Status (*set_bool)(fmi2Component, const fmi2ValueReference *, size_t,
                           const fmi2Boolean *) =
        (fmi2Status(*)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Boolean *))
            symbol("fmi2SetBoolean");
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *) =
        (fmi2Status(*)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *))
            symbol("fmi2GetReal");
    fmi2Status (*get_int)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Integer *) =
        (fmi2Status(*)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Integer *))
            symbol("fmi2GetInteger");
    fmi2Status (*get_bool)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Boolean *) =
        (fmi2Status(*)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Boolean *))
            symbol("fmi2GetBoolean");
    fmi2Status (*do_step)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) =
        (fmi2Status(*)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean))symbol("fmi2DoStep");
    fmi2Status (*get_state)(fmi2Component, fmi2FMUstate *) =
        (fmi2Status(*)(fmi2Component, fmi2FMUstate *))symbol("fmi2GetFMUstate");
    fmi2Status (*set_state)(fmi2Component, fmi2FMUstate) =
        (fmi2Status(*)(fmi2Component, fmi2FMUstate))symbol("fmi2SetFMUstate");
    fmi2Status (*free_state)(fmi2Component, fmi2FMUstate *) =
        (fmi2Status(*)(fmi2Component, fmi2FMUstate *))symbol("fmi2FreeFMUstate");
    fmi2Status (*state_size)(fmi2Component, fmi2FMUstate, size_t *) =
        (fmi2Status(*)(fmi2Component, fmi2FMUstate, size_t *))symbol("fmi2SerializedFMUstateSize");
    fmi2Status (*serialize)(fmi2Component, fmi2FMUstate, char *, size_t) =
        (fmi2Status(*)(fmi2Component, fmi2FMUstate, char *, size_t))symbol("fmi2SerializeFMUstate");
    fmi2Status (*deserialize)(fmi2Component, const char *, size_t, fmi2FMUstate *) =
        (fmi2Status(*)(fmi2Component, const char *, size_t, fmi2FMUstate *))
            symbol("fmi2DeSerializeFMUstate");
    void (*free_instance)(fmi2Component) = (void (*)(fmi2Component))symbol("fmi2FreeInstance");
    fmi2Status (*set_string)(fmi2Component, const fmi2ValueReference *, size_t,
                             const char *const *) =
        (fmi2Status(*)(fmi2Component, const fmi2ValueReference *, size_t, const char *const *))
            symbol("fmi2SetString");
    fmi2Status (*new_discrete_states)(fmi2Component, fmi2EventInfo *) =
        (fmi2Status(*)(fmi2Component, fmi2EventInfo *))symbol("fmi2NewDiscreteStates");
    fmi2Status (*enter_event_mode)(fmi2Component) =
        (fmi2Status(*)(fmi2Component))symbol("fmi2EnterEventMode");
    fmi2Status (*enter_continuous)(fmi2Component) =
        (fmi2Status(*)(fmi2Component))symbol("fmi2EnterContinuousTimeMode");
    fmi2Status (*set_time)(fmi2Component, fmi2Real) =
        (fmi2Status(*)(fmi2Component, fmi2Real))symbol("fmi2SetTime");
    fmi2Status (*set_states)(fmi2Component, const fmi2Real *, size_t) =
        (fmi2Status(*)(fmi2Component, const fmi2Real *, size_t))symbol("fmi2SetContinuousStates");
    fmi2Status (*get_states)(fmi2Component, fmi2Real *, size_t) =
        (fmi2Status(*)(fmi2Component, fmi2Real *, size_t))symbol("fmi2GetContinuousStates");
    fmi2Status (*get_derivatives)(fmi2Component, fmi2Real *, size_t) =
        (fmi2Status(*)(fmi2Component, fmi2Real *, size_t))symbol("fmi2GetDerivatives");
    fmi2Status (*completed_step)(fmi2Component, fmi2Boolean, fmi2Boolean *, fmi2Boolean *) =
        (fmi2Status(*)(fmi2Component, fmi2Boolean, fmi2Boolean *, fmi2Boolean *))
            symbol("fmi2CompletedIntegratorStep");
    fmi2Status (*directional)(fmi2Component, const fmi2ValueReference *, size_t,
                              const fmi2ValueReference *, size_t, const fmi2Real *, fmi2Real *) =
        (fmi2Status(*)(fmi2Component, const fmi2ValueReference *, size_t,
                       const fmi2ValueReference *, size_t, const fmi2Real *, fmi2Real *))
            symbol("fmi2GetDirectionalDerivative");

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = NULL;
    fmi2FMUstate state = NULL;
    double state_time = 0;
    /* Model Exchange: still in Event Mode after exit, and the time event pending. */
    int me_event_mode = 1;
    fmi2EventInfo event = {0, 0, 0, 0, 0, 0.0};
    long me_step = 0;
    char line[8192];
    while (fgets(line, sizeof line, script)) {
        char *words[MAX_OUTPUTS + 2];
        size_t n = 0;
        for (char *w = strtok(line, " \r\n"); w && n < MAX_OUTPUTS + 2; w = strtok(NULL, " \r\n"))
            words[n++] = w;
        if (n == 0 || words[0][0] == '#') continue;
        const char *cmd = words[0];
        printf("> %s\n", cmd);
        if (!strcmp(cmd, "instantiate") && (n == 2 || (n == 3 && !strcmp(words[2], "me")))) {
            /* fmi2ModelExchange = 0, fmi2CoSimulation = 1 */
            c = instantiate("host", n == 3 ? 0 : 1, words[1], NULL, &callbacks, 0, 0);
            printf("instance %s\n", c ? "created" : "NULL");
            now = 0;
            me_event_mode = 1;
            me_step = 0;
        } else if (!c) {
            fprintf(stderr, "fmi_host: %s without an instance\n", cmd);
            return 2;
        } else if (!strcmp(cmd, "setup") && n == 2) {
            printf("status %d\n", setup(c, 0, 0.0, 0.0, 1, real_of(words[1])));
        } else if (!strcmp(cmd, "enter")) {
            printf("status %d\n", enter(c));
        } else if (!strcmp(cmd, "exit")) {
            printf("status %d\n", exit_init(c));
        } else if (!strcmp(cmd, "real") && n == 3) {
            fmi2ValueReference vr = (fmi2ValueReference)strtoul(words[1], NULL, 10);
            fmi2Real x = real_of(words[2]);
            printf("status %d\n", set_real(c, &vr, 1, &x));
        } else if ((!strcmp(cmd, "int") || !strcmp(cmd, "bool")) && n == 3) {
            fmi2ValueReference vr = (fmi2ValueReference)strtoul(words[1], NULL, 10);
            int x = atoi(words[2]);
            printf("status %d\n", cmd[0] == 'i' ? set_int(c, &vr, 1, &x) : set_bool(c, &vr, 1, &x));
        } else if (!strcmp(cmd, "string") && n == 3) {
            fmi2ValueReference vr = (fmi2ValueReference)strtoul(words[1], NULL, 10);
            size_t len = strlen(words[2]) / 2;
            char *text = malloc(len + 1);
            for (size_t k = 0; k < len; k++)
                text[k] = (char)(hex_digit(words[2][2 * k]) * 16 + hex_digit(words[2][2 * k + 1]));
            text[len] = 0;
            const char *value = text;
            printf("status %d\n", set_string(c, &vr, 1, &value));
            free(text);
        } else if (!strcmp(cmd, "me_steps") && n == 3) {
            long steps = atol(words[1]);
            double h = real_of(words[2]);
            fmi2Real x[16], dx[16];
            const size_t nx = 5;
            /* Event Mode: the discrete states updated until they settle, then back to
             * Continuous-Time Mode; returns the two statuses as one number. */
#define HANDLE_EVENT()                                                                         \
    do {                                                                                       \
        fmi2Status se;                                                                         \
        do {                                                                                   \
            se = new_discrete_states(c, &event);                                               \
        } while (se == 0 && event.newDiscreteStatesNeeded && !event.terminateSimulation);      \
        event_status = 10 * se + enter_continuous(c);                                          \
        me_event_mode = 0;                                                                     \
    } while (0)
            int event_status = 0;
            if (me_event_mode) {
                HANDLE_EVENT();
                printf("event %02d %d %016" PRIx64 "\n", event_status, event.nextEventTimeDefined,
                       bits(event.nextEventTimeDefined ? event.nextEventTime : 0.0));
            }
            for (long k = 0; k < steps; k++) {
                fmi2Status sx = get_states(c, x, nx);
                fmi2Status sd = get_derivatives(c, dx, nx);
                for (size_t j = 0; j < nx; j++) x[j] += h * dx[j];
                double t = (double)(++me_step) * h;
                int at_event = event.nextEventTimeDefined && t >= event.nextEventTime;
                if (at_event) t = event.nextEventTime;
                now = t;
                fmi2Status st = set_time(c, t);
                fmi2Status ss = set_states(c, x, nx);
                fmi2Boolean enter = 0, terminate = 0;
                fmi2Status sf = completed_step(c, 1, &enter, &terminate);
                fmi2Status sv = 0;
                event_status = 0;
                if (at_event || enter) {
                    sv = enter_event_mode(c);
                    HANDLE_EVENT();
                }
                printf("%016" PRIx64 " %d%d %d%d%d%d%d%d%02d ", bits(now), enter, terminate, sx, sd,
                       st, ss, sf, sv, event_status);
                print_outputs(c, get_real, get_int, get_bool);
                if (sx || sd || st || ss || sf || sv || event_status || terminate) break;
            }
#undef HANDLE_EVENT
        } else if (!strcmp(cmd, "jacobian") && n == 3) {
            fmi2ValueReference unknown[MAX_OUTPUTS], known[MAX_OUTPUTS];
            size_t nu = refs_of(words[1], unknown), nk = refs_of(words[2], known);
            for (size_t k = 0; k < nk; k++) {
                fmi2Real seed[MAX_OUTPUTS] = {0}, column[MAX_OUTPUTS];
                seed[k] = 1.0;
                printf("column %u status %d", known[k],
                       directional(c, unknown, nu, known, nk, seed, column));
                for (size_t j = 0; j < nu; j++) printf(" %016" PRIx64, bits(column[j]));
                printf("\n");
            }
        } else if (!strcmp(cmd, "outputs") && n >= 2) {
            int kind = words[1][0] == 'r' ? 0 : words[1][0] == 'i' ? 1 : 2;
            out_n[kind] = 0;
            for (size_t k = 2; k < n; k++)
                out_vr[kind][out_n[kind]++] = (fmi2ValueReference)strtoul(words[k], NULL, 10);
        } else if (!strcmp(cmd, "steps") && n == 3) {
            long steps = atol(words[1]);
            double dt = real_of(words[2]);
            for (long k = 0; k < steps; k++) {
                fmi2Status s = do_step(c, now, dt, 1);
                now += dt;
                printf("%016" PRIx64 " %d", bits(now), s);
                print_outputs(c, get_real, get_int, get_bool);
                if (s != 0) break;
            }
        } else if (!strcmp(cmd, "getstate")) {
            printf("status %d\n", get_state(c, &state));
            state_time = now;
        } else if (!strcmp(cmd, "setstate")) {
            printf("status %d\n", set_state(c, state));
            now = state_time;
        } else if (!strcmp(cmd, "roundtrip")) {
            /* Serialise the saved state, free it, and read it back from the bytes. */
            size_t size = 0;
            printf("status %d\n", state_size(c, state, &size));
            char *bytes = malloc(size ? size : 1);
            printf("status %d size %lu\n", serialize(c, state, bytes, size), (unsigned long)size);
            printf("status %d\n", free_state(c, &state));
            printf("status %d\n", deserialize(c, bytes, size, &state));
            free(bytes);
        } else if (!strcmp(cmd, "free")) {
            if (state) free_state(c, &state);
            free_instance(c);
            c = NULL;
        } else {
            fprintf(stderr, "fmi_host: cannot read the line starting with '%s'\n", cmd);
            return 2;
        }
    }
    fflush(stdout);
    return 0;
}
