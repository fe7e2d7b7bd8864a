/* Runs an FMI 2.0 (or, with --fmi3, FMI 3.0) Co-Simulation binary through a script of
 * calls read from standard input, one call a line, and prints each call's result. The same source builds for
 * Linux (gcc, dlopen) and for Windows (mingw-w64, LoadLibrary; run under Wine), so that
 * the tests of tests/python/test_platforms.py drive both binaries of one FMU through the
 * same calls and compare what they print.
 *
 *   usage: fmu_script [--fmi3] BINARY   (the script on standard input)
 *
 * Reals cross the script as the 16 hex digits of their IEEE bits ("3ff0000000000000"
 * is 1.0), never as decimal text, so that no C library's conversion can change a bit.
 * Instances are named by a number 0-7, FMU states and serialized states by a slot 0-7.
 *
 *   instantiate I GUID URI | free I | debug I 0|1 | setup I START STOP|-
 *   enter I | exit I | terminate I | reset I | step I T H
 *   set_real I VR BITS | set_integer I VR N | set_boolean I VR 0|1 | set_string I VR TEXT
 *   get_real I VR... | get_integer I VR... | get_boolean I VR... | get_string I VR
 *   get_state I S | set_state I S | free_state I S
 *   serialize I S | deserialize I S | corrupt S OFFSET BYTE | truncate S LENGTH
 *
 * Each call prints one line: the call, the instance and the status (ok, warning,
 * discard, error, fatal, pending) or its values. The logger prints "log I STATUS
 * CATEGORY: MESSAGE". Exit status 0 once the script is read, 2 for a malformed script or
 * a binary that cannot be loaded.
 *
 * With --fmi3 the same script drives the FMI 3.0 functions: "instantiate I TOKEN PATH
 * [early]" takes the resources' path (and allows early return), "setup" keeps its times
 * for "enter" (fmi3EnterInitializationMode), "step" prints fmi3DoStep's reports too
 * ("step I STATUS terminate=0|1 early=0|1 last=BITS"), the getters and setters are
 * fmi3GetFloat64 and the like; debug, get_integer, get_boolean, get_string,
 * set_integer and set_boolean are FMI 2.0's only. */

#ifdef _WIN32
/* mingw-w64's own C99 printf: msvcrt's lacks %zu and %llx. */
#define __USE_MINGW_ANSI_STDIO 1
#endif
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#define WIN32_LEAN_AND_MEAN
#include <windows.h>
typedef HMODULE library_t;
static library_t open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(library_t lib, const char *name) {
    return (void *)GetProcAddress(lib, name);
}
#else
#include <dlfcn.h>
typedef void *library_t;
static library_t open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(library_t lib, const char *name) { return dlsym(lib, name); }
#endif

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef char fmi2Byte;
typedef int fmi2Status;

typedef struct {
    void (*logger)(void *, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*instantiate_t)(fmi2String, int, fmi2String, fmi2String,
                                       const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*free_instance_t)(fmi2Component);
typedef fmi2Status (*one_t)(fmi2Component);
typedef fmi2Status (*debug_t)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]);
typedef fmi2Status (*setup_t)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                              fmi2Real);
typedef fmi2Status (*step_t)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef fmi2Status (*real_t)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
typedef fmi2Status (*int_t)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
typedef fmi2Status (*string_get_t)(fmi2Component, const fmi2ValueReference[], size_t,
                                   fmi2String[]);
typedef fmi2Status (*string_set_t)(fmi2Component, const fmi2ValueReference[], size_t,
                                   const fmi2String[]);
typedef fmi2Status (*state_t)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*set_state_t)(fmi2Component, fmi2FMUstate);
typedef fmi2Status (*size_t_t)(fmi2Component, fmi2FMUstate, size_t *);
typedef fmi2Status (*serialize_t)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
typedef fmi2Status (*deserialize_t)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);

static struct {
    instantiate_t instantiate;
    free_instance_t free_instance;
    debug_t debug;
    setup_t setup;
    one_t enter, exit, terminate, reset;
    step_t step;
    real_t get_real, set_real;
    int_t get_integer, set_integer, get_boolean, set_boolean;
    string_get_t get_string;
    string_set_t set_string;
    state_t get_state, free_state;
    set_state_t set_state;
    size_t_t serialized_size;
    serialize_t serialize;
    deserialize_t deserialize;
} fmi;

typedef unsigned char fmi3Boolean;
typedef void (*log3_t)(void *, int, const char *, const char *);
typedef void *(*instantiate3_t)(const char *, const char *, const char *, fmi3Boolean,
                                fmi3Boolean, fmi3Boolean, fmi3Boolean, const unsigned int *,
                                size_t, void *, log3_t, void *);
typedef int (*enter3_t)(void *, fmi3Boolean, double, double, fmi3Boolean, double);
typedef int (*step3_t)(void *, double, double, fmi3Boolean, fmi3Boolean *, fmi3Boolean *,
                       fmi3Boolean *, double *);
typedef int (*float64_get_t)(void *, const unsigned int[], size_t, double[], size_t);
typedef int (*float64_set_t)(void *, const unsigned int[], size_t, const double[], size_t);
typedef int (*string3_set_t)(void *, const unsigned int[], size_t, const char *const[], size_t);
typedef int (*serialize3_t)(void *, void *, unsigned char[], size_t);
typedef int (*deserialize3_t)(void *, const unsigned char[], size_t, void **);

static struct {
    instantiate3_t instantiate;
    free_instance_t free_instance;
    enter3_t enter;
    one_t exit, terminate, reset;
    step3_t step;
    float64_get_t get_real;
    float64_set_t set_real;
    string3_set_t set_string;
    state_t get_state, free_state;
    set_state_t set_state;
    size_t_t serialized_size;
    serialize3_t serialize;
    deserialize3_t deserialize;
} fmi3;

static int fmi3_mode;
/* "setup"'s times, which FMI 3.0 passes to fmi3EnterInitializationMode. */
static double start_times[8], stop_times[8];
static int stop_defined[8];

#define SLOTS 8
static fmi2Component instances[SLOTS];
static fmi2FMUstate states[SLOTS];
static fmi2Byte *bytes[SLOTS];
static size_t byte_count[SLOTS];
static char names[SLOTS][4];

static const char *status_name(fmi2Status s) {
    static const char *text[] = {"ok", "warning", "discard", "error", "fatal", "pending"};
    return s >= 0 && s <= 5 ? text[s] : "unknown";
}

/* The message is a format with its arguments, as FMI 2.0 has it; a line break inside it
 * is printed as "\n" so that one message is one line. */
static void logger(void *env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    static char text[1 << 16];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "", args);
    va_end(args);
    printf("log %s %s %s: ", instance ? instance : "?", status_name(status),
           category ? category : "");
    for (const char *c = text; *c; c++) {
        if (*c == '\n')
            fputs("\\n", stdout);
        else
            putchar(*c);
    }
    putchar('\n');
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

/* FMI 3.0's logger: a message, no format; the environment names the instance. */
static void logger3(void *env, int status, const char *category, const char *message) {
    printf("log %d %s %s: ", (int)(intptr_t)env - 1, status_name(status),
           category ? category : "");
    for (const char *c = message ? message : ""; *c; c++) {
        if (*c == '\n')
            fputs("\\n", stdout);
        else
            putchar(*c);
    }
    putchar('\n');
}

static void fail(const char *what, const char *detail) {
    fprintf(stderr, "fmu_script: %s: %s\n", what, detail);
    exit(2);
}

static int slot(const char *text) {
    char *end;
    long k = text ? strtol(text, &end, 10) : -1;
    if (!text || *end || k < 0 || k >= SLOTS)
        fail("not a slot 0-7", text ? text : "(missing)");
    return (int)k;
}

static fmi2Component live(const char *text) {
    int k = slot(text);
    if (!instances[k])
        fail("no such instance", text);
    return instances[k];
}

static double real_of_bits(const char *text) {
    char *end;
    if (!text)
        fail("missing real", "(missing)");
    uint64_t bits = strtoull(text, &end, 16);
    if (*end || strlen(text) != 16)
        fail("a real is 16 hex digits", text);
    double value;
    memcpy(&value, &bits, sizeof value);
    return value;
}

static unsigned long long bits_of_real(double value) {
    uint64_t bits;
    memcpy(&bits, &value, sizeof bits);
    return (unsigned long long)bits;
}

static long number(const char *text) {
    char *end;
    if (!text)
        fail("missing number", "(missing)");
    long n = strtol(text, &end, 10);
    if (*end)
        fail("not a number", text);
    return n;
}

/* The value references after the call's instance, at most 64. */
static size_t references(char *rest, fmi2ValueReference *out) {
    size_t n = 0;
    for (char *t = strtok(rest, " "); t && n < 64; t = strtok(NULL, " "))
        out[n++] = (fmi2ValueReference)number(t);
    return n;
}

static void bind_functions(library_t lib) {
#define BIND(field, name)                                                                  \
    do {                                                                                   \
        *(void **)&fmi.field = symbol(lib, name);                                          \
        if (!fmi.field)                                                                    \
            fail("the binary does not export", name);                                      \
    } while (0)
    BIND(instantiate, "fmi2Instantiate");
    BIND(free_instance, "fmi2FreeInstance");
    BIND(debug, "fmi2SetDebugLogging");
    BIND(setup, "fmi2SetupExperiment");
    BIND(enter, "fmi2EnterInitializationMode");
    BIND(exit, "fmi2ExitInitializationMode");
    BIND(terminate, "fmi2Terminate");
    BIND(reset, "fmi2Reset");
    BIND(step, "fmi2DoStep");
    BIND(get_real, "fmi2GetReal");
    BIND(set_real, "fmi2SetReal");
    BIND(get_integer, "fmi2GetInteger");
    BIND(set_integer, "fmi2SetInteger");
    BIND(get_boolean, "fmi2GetBoolean");
    BIND(set_boolean, "fmi2SetBoolean");
    BIND(get_string, "fmi2GetString");
    BIND(set_string, "fmi2SetString");
    BIND(get_state, "fmi2GetFMUstate");
    BIND(set_state, "fmi2SetFMUstate");
    BIND(free_state, "fmi2FreeFMUstate");
    BIND(serialized_size, "fmi2SerializedFMUstateSize");
    BIND(serialize, "fmi2SerializeFMUstate");
    BIND(deserialize, "fmi2DeSerializeFMUstate");
    if (fmi3_mode) {
#define BIND3(field, name)                                                                 \
    do {                                                                                   \
        *(void **)&fmi3.field = symbol(lib, name);                                         \
        if (!fmi3.field)                                                                   \
            fail("the binary does not export", name);                                      \
    } while (0)
        BIND3(instantiate, "fmi3InstantiateCoSimulation");
        BIND3(free_instance, "fmi3FreeInstance");
        BIND3(enter, "fmi3EnterInitializationMode");
        BIND3(exit, "fmi3ExitInitializationMode");
        BIND3(terminate, "fmi3Terminate");
        BIND3(reset, "fmi3Reset");
        BIND3(step, "fmi3DoStep");
        BIND3(get_real, "fmi3GetFloat64");
        BIND3(set_real, "fmi3SetFloat64");
        BIND3(set_string, "fmi3SetString");
        BIND3(get_state, "fmi3GetFMUState");
        BIND3(set_state, "fmi3SetFMUState");
        BIND3(free_state, "fmi3FreeFMUState");
        BIND3(serialized_size, "fmi3SerializedFMUStateSize");
        BIND3(serialize, "fmi3SerializeFMUState");
        BIND3(deserialize, "fmi3DeserializeFMUState");
#undef BIND3
    }
#undef BIND
}

/* An FMI 3.0 call of the script (the calls that differ from FMI 2.0's); 0 when `call`
 * is not one of them. */
static int run3(const char *call, char *who, char *rest) {
    unsigned int vr[64];
    int status;
    if (!strcmp(call, "instantiate")) {
        int k = slot(who);
        char *token = rest ? strtok(rest, " ") : NULL;
        char *path = token ? strtok(NULL, " ") : NULL;
        char *early = path ? strtok(NULL, " ") : NULL;
        if (!path)
            fail("instantiate I TOKEN PATH [early]", "missing TOKEN or PATH");
        snprintf(names[k], sizeof names[k], "%d", k);
        instances[k] = fmi3.instantiate(names[k], token, path, 0, 1, 0,
                                        early && !strcmp(early, "early"), NULL, 0,
                                        (void *)(intptr_t)(k + 1), logger3, NULL);
        printf("instantiate %d %s\n", k, instances[k] ? "ok" : "null");
        return 1;
    }
    if (!strcmp(call, "free")) {
        fmi3.free_instance(live(who));
        instances[slot(who)] = NULL;
        printf("free %s\n", who);
        return 1;
    }
    if (!strcmp(call, "setup")) {
        int k = slot(who);
        char *start = rest ? strtok(rest, " ") : NULL;
        char *stop = start ? strtok(NULL, " ") : NULL;
        start_times[k] = real_of_bits(start);
        stop_defined[k] = stop && strcmp(stop, "-");
        stop_times[k] = stop_defined[k] ? real_of_bits(stop) : 0.0;
        printf("setup %s ok\n", who);
        return 1;
    }
    if (!strcmp(call, "corrupt") || !strcmp(call, "truncate"))
        return 0;
    void *c = live(who);
    if (!strcmp(call, "enter")) {
        int k = slot(who);
        status = fmi3.enter(c, 0, 0.0, start_times[k], (fmi3Boolean)stop_defined[k],
                            stop_times[k]);
    } else if (!strcmp(call, "exit")) {
        status = fmi3.exit(c);
    } else if (!strcmp(call, "terminate")) {
        status = fmi3.terminate(c);
    } else if (!strcmp(call, "reset")) {
        status = fmi3.reset(c);
    } else if (!strcmp(call, "step")) {
        char *t = rest ? strtok(rest, " ") : NULL;
        char *h = t ? strtok(NULL, " ") : NULL;
        fmi3Boolean event = 0, terminate = 0, early = 0;
        double last = 0.0;
        status = fmi3.step(c, real_of_bits(t), real_of_bits(h), 1, &event, &terminate, &early,
                           &last);
        printf("step %s %s event=%d terminate=%d early=%d last=%016llx\n", who,
               status_name(status), event, terminate, early, bits_of_real(last));
        return 1;
    } else if (!strcmp(call, "set_real")) {
        char *ref = rest ? strtok(rest, " ") : NULL;
        char *value = ref ? strtok(NULL, " ") : NULL;
        vr[0] = (unsigned int)number(ref);
        double v = real_of_bits(value);
        status = fmi3.set_real(c, vr, 1, &v, 1);
    } else if (!strcmp(call, "set_string")) {
        char *ref = rest ? strtok(rest, " ") : NULL;
        char *text = ref ? strtok(NULL, "") : NULL;
        vr[0] = (unsigned int)number(ref);
        const char *value = text ? text : "";
        status = fmi3.set_string(c, vr, 1, &value, 1);
    } else if (!strcmp(call, "get_real")) {
        size_t n = rest ? references(rest, vr) : 0;
        double reals[64];
        status = fmi3.get_real(c, vr, n, reals, n);
        printf("get_real %s %s", who, status_name(status));
        for (size_t k = 0; status == 0 && k < n; k++)
            printf(" %u=%016llx", vr[k], bits_of_real(reals[k]));
        putchar('\n');
        return 1;
    } else if (!strcmp(call, "get_state")) {
        status = fmi3.get_state(c, &states[slot(rest)]);
    } else if (!strcmp(call, "set_state")) {
        status = fmi3.set_state(c, states[slot(rest)]);
    } else if (!strcmp(call, "free_state")) {
        status = fmi3.free_state(c, &states[slot(rest)]);
    } else if (!strcmp(call, "serialize")) {
        int s = slot(rest);
        size_t size = 0;
        status = fmi3.serialized_size(c, states[s], &size);
        if (status == 0) {
            free(bytes[s]);
            bytes[s] = malloc(size ? size : 1);
            byte_count[s] = size;
            status = fmi3.serialize(c, states[s], (unsigned char *)bytes[s], size);
        }
        printf("serialize %s %s %zu\n", who, status_name(status), byte_count[s]);
        return 1;
    } else if (!strcmp(call, "deserialize")) {
        int s = slot(rest);
        status = fmi3.deserialize(c, (const unsigned char *)bytes[s], byte_count[s], &states[s]);
    } else {
        fail("not an FMI 3.0 call of the script", call);
        return 0;
    }
    printf("%s %s %s\n", call, who, status_name(status));
    return 1;
}

static void run(char *line) {
    char *call = strtok(line, " ");
    if (!call || call[0] == '#')
        return;
    char *who = strtok(NULL, " ");
    char *rest = strtok(NULL, "");
    fmi2Status status = 0;
    if (fmi3_mode && run3(call, who, rest))
        return;
    if (!strcmp(call, "instantiate")) {
        int k = slot(who);
        char *guid = rest ? strtok(rest, " ") : NULL;
        char *uri = guid ? strtok(NULL, " ") : NULL;
        if (!uri)
            fail("instantiate I GUID URI", "missing GUID or URI");
        snprintf(names[k], sizeof names[k], "%d", k);
        instances[k] = fmi.instantiate(names[k], 1, guid, uri, &callbacks, 0, 1);
        printf("instantiate %d %s\n", k, instances[k] ? "ok" : "null");
        return;
    }
    if (!strcmp(call, "free")) {
        fmi.free_instance(live(who));
        instances[slot(who)] = NULL;
        printf("free %s\n", who);
        return;
    }
    if (!strcmp(call, "corrupt") || !strcmp(call, "truncate")) {
        int s = slot(who);
        char *first = rest ? strtok(rest, " ") : NULL;
        long at = number(first);
        if (at < 0 || (size_t)at > byte_count[s])
            fail("outside the serialized state", first);
        if (!strcmp(call, "corrupt")) {
            if ((size_t)at == byte_count[s])
                fail("outside the serialized state", first);
            bytes[s][at] = (fmi2Byte)number(strtok(NULL, " "));
        } else {
            byte_count[s] = (size_t)at;
        }
        printf("%s %d\n", call, s);
        return;
    }
    fmi2Component c = live(who);
    fmi2ValueReference vr[64];
    if (!strcmp(call, "debug")) {
        status = fmi.debug(c, (fmi2Boolean)number(rest), 0, NULL);
    } else if (!strcmp(call, "setup")) {
        char *start = rest ? strtok(rest, " ") : NULL;
        char *stop = start ? strtok(NULL, " ") : NULL;
        int defined = stop && strcmp(stop, "-");
        status = fmi.setup(c, 0, 0.0, real_of_bits(start), defined,
                           defined ? real_of_bits(stop) : 0.0);
    } else if (!strcmp(call, "enter")) {
        status = fmi.enter(c);
    } else if (!strcmp(call, "exit")) {
        status = fmi.exit(c);
    } else if (!strcmp(call, "terminate")) {
        status = fmi.terminate(c);
    } else if (!strcmp(call, "reset")) {
        status = fmi.reset(c);
    } else if (!strcmp(call, "step")) {
        char *t = rest ? strtok(rest, " ") : NULL;
        char *h = t ? strtok(NULL, " ") : NULL;
        status = fmi.step(c, real_of_bits(t), real_of_bits(h), 1);
    } else if (!strcmp(call, "set_real") || !strcmp(call, "set_integer") ||
               !strcmp(call, "set_boolean")) {
        char *ref = rest ? strtok(rest, " ") : NULL;
        char *value = ref ? strtok(NULL, " ") : NULL;
        vr[0] = (fmi2ValueReference)number(ref);
        if (!strcmp(call, "set_real")) {
            fmi2Real v = real_of_bits(value);
            status = fmi.set_real(c, vr, 1, &v);
        } else {
            fmi2Integer v = (fmi2Integer)number(value);
            status = (!strcmp(call, "set_integer") ? fmi.set_integer : fmi.set_boolean)(c, vr,
                                                                                     1, &v);
        }
    } else if (!strcmp(call, "set_string")) {
        char *ref = rest ? strtok(rest, " ") : NULL;
        char *text = ref ? strtok(NULL, "") : NULL;
        vr[0] = (fmi2ValueReference)number(ref);
        fmi2String value = text ? text : "";
        status = fmi.set_string(c, vr, 1, &value);
    } else if (!strcmp(call, "get_real") || !strcmp(call, "get_integer") ||
               !strcmp(call, "get_boolean")) {
        size_t n = rest ? references(rest, vr) : 0;
        fmi2Real reals[64];
        fmi2Integer ints[64];
        if (!strcmp(call, "get_real"))
            status = fmi.get_real(c, vr, n, reals);
        else
            status = (!strcmp(call, "get_integer") ? fmi.get_integer : fmi.get_boolean)(c, vr,
                                                                                     n, ints);
        printf("%s %s %s", call, who, status_name(status));
        for (size_t k = 0; status == 0 && k < n; k++) {
            if (!strcmp(call, "get_real"))
                printf(" %u=%016llx", vr[k], bits_of_real(reals[k]));
            else
                printf(" %u=%d", vr[k], ints[k]);
        }
        putchar('\n');
        return;
    } else if (!strcmp(call, "get_string")) {
        vr[0] = (fmi2ValueReference)number(rest);
        fmi2String value = NULL;
        status = fmi.get_string(c, vr, 1, &value);
        printf("get_string %s %s %s\n", who, status_name(status),
               status == 0 && value ? value : "");
        return;
    } else if (!strcmp(call, "get_state")) {
        status = fmi.get_state(c, &states[slot(rest)]);
    } else if (!strcmp(call, "set_state")) {
        status = fmi.set_state(c, states[slot(rest)]);
    } else if (!strcmp(call, "free_state")) {
        int s = slot(rest);
        status = fmi.free_state(c, &states[s]);
    } else if (!strcmp(call, "serialize")) {
        int s = slot(rest);
        size_t size = 0;
        status = fmi.serialized_size(c, states[s], &size);
        if (status == 0) {
            free(bytes[s]);
            bytes[s] = malloc(size ? size : 1);
            byte_count[s] = size;
            status = fmi.serialize(c, states[s], bytes[s], size);
        }
        printf("serialize %s %s %zu\n", who, status_name(status), byte_count[s]);
        return;
    } else if (!strcmp(call, "deserialize")) {
        int s = slot(rest);
        status = fmi.deserialize(c, bytes[s], byte_count[s], &states[s]);
    } else {
        fail("unknown call", call);
    }
    printf("%s %s %s\n", call, who, status_name(status));
}

int main(int argc, char **argv) {
    fmi3_mode = argc == 3 && !strcmp(argv[1], "--fmi3");
    if (argc != 2 + fmi3_mode)
        fail("usage", "fmu_script [--fmi3] BINARY < SCRIPT");
    const char *binary = argv[1 + fmi3_mode];
    library_t lib = open_library(binary);
    if (!lib)
        fail("cannot load", binary);
    bind_functions(lib);
    /* Line by line, so that what was printed before a crash is not lost in a buffer. */
    setvbuf(stdout, NULL, _IOLBF, 1 << 16);
    static char line[1 << 16];
    while (fgets(line, sizeof line, stdin)) {
        line[strcspn(line, "\r\n")] = 0;
        run(line);
        fflush(stdout);
    }
    return 0;
}
