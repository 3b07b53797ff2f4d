/*
 * fmi2_status_shim.c - a thin FMI 2.0 co-simulation wrapper around pythonfmu's export library.
 *
 * pythonfmu 0.7.0 maps a Python slave onto FMI so that a False return of do_step becomes
 * fmi2Discard and any Python exception becomes fmi2Fatal; nothing a slave can do yields
 * fmi2Error, a failed exit_initialization_mode cannot be signalled at all, and log messages
 * (errors included) reach the host only when it switched debug logging on. This library is the
 * FMU's binaries/linux64/<modelIdentifier>.so; it loads pythonfmu's library (shipped beside it as
 * libpythonfmu-export.so) and forwards every FMI function to it, with three changes:
 *
 *  1. Status. After the calls a slave can fail in (fmi2EnterInitializationMode,
 *     fmi2ExitInitializationMode, fmi2DoStep when it returned fmi2Discard, fmi2SetInteger,
 *     fmi2SetBoolean, fmi2SetString, fmi2GetFMUstate, fmi2SetFMUstate) the shim reads the status
 *     the slave requests through a hidden Integer value reference (SHIM_STATUS_VR; the slave
 *     answers it in get_integer) and returns fmi2Error when the slave asks for it.
 *  2. Logging. pythonfmu is always instantiated with logging on; the shim forwards messages of
 *     status fmi2Warning and worse always, and the others when the host switched logging on (and
 *     the category is among the ones the host selected). The message is the format argument of
 *     the FMI logger, so every '%' in it is doubled: a host that formats shows the text as it
 *     was, one that does not (a bare callback) shows "%%" where the text had "%".
 *  3. libpython. pythonfmu's library needs the symbols of libpython but does not link it. When
 *     they are not in the process yet (a host that is not Python), the shim loads the library
 *     named by the environment variable VAWT_LIBPYTHON, else LIBPYTHON_SONAME (the soname of the
 *     building interpreter's libpython, set at compile time), with RTLD_GLOBAL. LD_PRELOAD of
 *     libpython works as well.
 *  4. Exit. pythonfmu's library releases its interpreter state twice when the process exits with
 *     the library still loaded: the C++ destructor of its static shared_ptr runs first (as an
 *     exit handler), then its ELF destructor assigns nullptr to the destroyed shared_ptr, which
 *     releases the control block again and corrupts the heap (seen as "free(): corrupted unsorted
 *     chunks" at exit). The shim keeps itself loaded (RTLD_NODELETE) and registers an exit
 *     handler, which runs before that destructor and calls the library's own
 *     finalizePythonInterpreter() once, while the shared_ptr is still alive. (The library would
 *     stay loaded anyway: glibc never unloads the first copy in a process, which defines
 *     STB_GNU_UNIQUE symbols. pythonfmu FMUs without this shim are covered in our master by
 *     cosim/pythonfmu_exit.py.)
 *
 * Everything else is passed through unchanged, so the FMU behaves as pythonfmu's otherwise.
 * The FMI headers are the standard ones (2-clause BSD), e.g. the copy that FMPy ships.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define SHIM_INNER_LIBRARY "libpythonfmu-export.so"
/* Must equal vawt_fmu_support.STATUS_VALUE_REFERENCE. */
#define SHIM_STATUS_VR 2147483000u
#ifndef LIBPYTHON_SONAME
#define LIBPYTHON_SONAME ""
#endif

#define SHIM_FUNCTIONS(X)                                                                        \
    X(GetTypesPlatform) X(GetVersion) X(SetDebugLogging) X(Instantiate) X(FreeInstance)          \
    X(SetupExperiment) X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate)         \
    X(Reset) X(GetReal) X(GetInteger) X(GetBoolean) X(GetString) X(SetReal) X(SetInteger)        \
    X(SetBoolean) X(SetString) X(GetFMUstate) X(SetFMUstate) X(FreeFMUstate)                     \
    X(SerializedFMUstateSize) X(SerializeFMUstate) X(DeSerializeFMUstate)                        \
    X(GetDirectionalDerivative) X(SetRealInputDerivatives) X(GetRealOutputDerivatives)           \
    X(DoStep) X(CancelStep) X(GetStatus) X(GetRealStatus) X(GetIntegerStatus)                    \
    X(GetBooleanStatus) X(GetStringStatus)

static struct {
#define SHIM_DECLARE(name) fmi2##name##TYPE* name;
    SHIM_FUNCTIONS(SHIM_DECLARE)
#undef SHIM_DECLARE
} inner;

static pthread_once_t load_once = PTHREAD_ONCE_INIT;
static void (*inner_finalize)(void) = NULL;
static char load_error[8192] = "";

/* One record per instance: the host's callbacks and logging choice, and ours for pythonfmu. */
typedef struct Shim {
    fmi2CallbackFunctions host;
    fmi2CallbackFunctions own;
    fmi2Component component;
    int logging_on;
    size_t n_categories;
    char** categories;
    struct Shim* next;
} Shim;

static Shim* instances = NULL;
static pthread_mutex_t instances_lock = PTHREAD_MUTEX_INITIALIZER;

/* Exit handler: release pythonfmu's interpreter state while its shared_ptr is alive (item 4). */
static void release_python_state(void)
{
    if (inner_finalize != NULL) inner_finalize();
    inner_finalize = NULL;
}

static void load_inner(void)
{
    Dl_info info;
    if (!dladdr((void*)&load_inner, &info) || info.dli_fname == NULL) {
        snprintf(load_error, sizeof load_error, "fmi2_status_shim: cannot find its own path");
        return;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s", info.dli_fname);
    char* slash = strrchr(path, '/');
    size_t dir_len = slash ? (size_t)(slash - path + 1) : 0;
    if (dir_len + strlen(SHIM_INNER_LIBRARY) + 1 > sizeof path) {
        snprintf(load_error, sizeof load_error, "fmi2_status_shim: path too long");
        return;
    }
    strcpy(path + dir_len, SHIM_INNER_LIBRARY);

    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized") == NULL) {
        const char* lib = getenv("VAWT_LIBPYTHON");
        if (lib == NULL || lib[0] == '\0') lib = LIBPYTHON_SONAME;
        if (lib[0] != '\0' && dlopen(lib, RTLD_NOW | RTLD_GLOBAL) == NULL) {
            snprintf(load_error, sizeof load_error,
                     "fmi2_status_shim: libpython is not loaded and %s cannot be loaded (%s); "
                     "preload it (LD_PRELOAD) or name it in VAWT_LIBPYTHON", lib, dlerror());
            return;
        }
    }
    void* handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (handle == NULL) {
        snprintf(load_error, sizeof load_error, "fmi2_status_shim: cannot load %s: %s", path,
                 dlerror());
        return;
    }
#define SHIM_LOAD(name)                                                                         \
    inner.name = (fmi2##name##TYPE*)dlsym(handle, "fmi2" #name);                                \
    if (inner.name == NULL) {                                                                    \
        snprintf(load_error, sizeof load_error, "fmi2_status_shim: %s lacks fmi2" #name, path); \
        return;                                                                                  \
    }
    SHIM_FUNCTIONS(SHIM_LOAD)
#undef SHIM_LOAD
    inner_finalize = (void (*)(void))dlsym(handle, "finalizePythonInterpreter");
    /* Registered after pythonfmu's static destructors (the library is loaded now), so it runs
       before them; the shim stays mapped so that the handler still exists at exit. */
    if (inner_finalize != NULL && dlopen(info.dli_fname, RTLD_NOW | RTLD_NODELETE) != NULL)
        atexit(release_python_state);
    else
        inner_finalize = NULL;
}

static int loaded(void)
{
    pthread_once(&load_once, load_inner);
    return load_error[0] == '\0';
}

static int category_selected(const Shim* s, fmi2String category)
{
    if (s->n_categories == 0) return 1;
    for (size_t i = 0; i < s->n_categories; i++)
        if (category != NULL && strcmp(s->categories[i], category) == 0) return 1;
    return 0;
}

/* Pass `message` as the format of the host's logger, with every '%' doubled. */
static void forward(const fmi2CallbackFunctions* host, fmi2String name, fmi2Status status,
                    fmi2String category, fmi2String message)
{
    if (host == NULL || host->logger == NULL) return;
    if (message == NULL) message = "";
    size_t n = 0;
    for (const char* p = message; *p; p++) n += (*p == '%') ? 2 : 1;
    char* format = (char*)malloc(n + 1);
    if (format == NULL) return;
    char* q = format;
    for (const char* p = message; *p; p++) {
        *q++ = *p;
        if (*p == '%') *q++ = '%';
    }
    *q = '\0';
    host->logger(host->componentEnvironment, name, status, category, format);
    free(format);
}

static void shim_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    const Shim* s = (const Shim*)env;
    if (s == NULL) return;
    if (status >= fmi2Warning || (s->logging_on && category_selected(s, category)))
        forward(&s->host, name, status, category, message);
}

static void free_categories(Shim* s)
{
    for (size_t i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->categories);
    s->categories = NULL;
    s->n_categories = 0;
}

static Shim* find(fmi2Component c)
{
    pthread_mutex_lock(&instances_lock);
    Shim* s = instances;
    while (s != NULL && s->component != c) s = s->next;
    pthread_mutex_unlock(&instances_lock);
    return s;
}

/* The status the slave asks for after a call that the inner library reported as `status`. */
static fmi2Status requested(fmi2Component c, fmi2Status status)
{
    if (status != fmi2OK && status != fmi2Discard) return status;
    const fmi2ValueReference vr = SHIM_STATUS_VR;
    fmi2Integer value = fmi2OK;
    if (inner.GetInteger(c, &vr, 1, &value) != fmi2OK) return status;
    return value == fmi2Error ? fmi2Error : status;
}

FMI2_Export const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

FMI2_Export const char* fmi2GetVersion(void) { return fmi2Version; }

FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                          fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions* functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn)
{
    if (!loaded()) {
        if (functions != NULL && functions->logger != NULL)
            forward(functions, instanceName, fmi2Fatal, "logStatusFatal", load_error);
        else
            fprintf(stderr, "%s\n", load_error);
        return NULL;
    }
    Shim* s = (Shim*)calloc(1, sizeof(Shim));
    if (s == NULL) return NULL;
    if (functions != NULL) s->host = *functions;
    s->own = s->host;
    s->own.logger = shim_logger;
    s->own.componentEnvironment = s;
    s->logging_on = loggingOn ? 1 : 0;
    fmi2Component c = inner.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation,
                                        &s->own, visible, fmi2True);
    if (c == NULL) {
        free(s);
        return NULL;
    }
    s->component = c;
    pthread_mutex_lock(&instances_lock);
    s->next = instances;
    instances = s;
    pthread_mutex_unlock(&instances_lock);
    return c;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c)
{
    if (c == NULL || !loaded()) return;
    inner.FreeInstance(c);
    pthread_mutex_lock(&instances_lock);
    Shim** p = &instances;
    while (*p != NULL && (*p)->component != c) p = &(*p)->next;
    Shim* s = *p;
    if (s != NULL) *p = s->next;
    pthread_mutex_unlock(&instances_lock);
    if (s != NULL) {
        free_categories(s);
        free(s);
    }
}

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                           size_t nCategories, const fmi2String categories[])
{
    Shim* s = find(c);
    if (s == NULL) return fmi2Error;
    pthread_mutex_lock(&instances_lock);
    free_categories(s);
    s->logging_on = loggingOn ? 1 : 0;
    if (nCategories > 0 && categories != NULL) {
        s->categories = (char**)calloc(nCategories, sizeof(char*));
        for (size_t i = 0; s->categories != NULL && i < nCategories; i++) {
            s->categories[i] = strdup(categories[i] ? categories[i] : "");
            s->n_categories = i + 1;
        }
    }
    pthread_mutex_unlock(&instances_lock);
    return fmi2OK; /* pythonfmu keeps logging everything; the shim filters */
}

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime,
                                           fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    return requested(c, inner.SetupExperiment(c, toleranceDefined, tolerance, startTime,
                                              stopTimeDefined, stopTime));
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    return requested(c, inner.EnterInitializationMode(c));
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    return requested(c, inner.ExitInitializationMode(c));
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) { return inner.Terminate(c); }

FMI2_Export fmi2Status fmi2Reset(fmi2Component c) { return inner.Reset(c); }

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   fmi2Real value[])
{
    return inner.GetReal(c, vr, nvr, value);
}

FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Integer value[])
{
    return inner.GetInteger(c, vr, nvr, value);
}

FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Boolean value[])
{
    return inner.GetBoolean(c, vr, nvr, value);
}

FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     fmi2String value[])
{
    return inner.GetString(c, vr, nvr, value);
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   const fmi2Real value[])
{
    return inner.SetReal(c, vr, nvr, value);
}

FMI2_Export fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Integer value[])
{
    return requested(c, inner.SetInteger(c, vr, nvr, value));
}

FMI2_Export fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Boolean value[])
{
    return requested(c, inner.SetBoolean(c, vr, nvr, value));
}

FMI2_Export fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2String value[])
{
    return requested(c, inner.SetString(c, vr, nvr, value));
}

FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state)
{
    return requested(c, inner.GetFMUstate(c, state));
}

FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    return requested(c, inner.SetFMUstate(c, state));
}

FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state)
{
    return inner.FreeFMUstate(c, state);
}

FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state,
                                                  size_t* size)
{
    return inner.SerializedFMUstateSize(c, state, size);
}

FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state,
                                             fmi2Byte serializedState[], size_t size)
{
    return inner.SerializeFMUstate(c, state, serializedState, size);
}

FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                               size_t size, fmi2FMUstate* state)
{
    return inner.DeSerializeFMUstate(c, serializedState, size, state);
}

FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                    const fmi2ValueReference vUnknown_ref[],
                                                    size_t nUnknown,
                                                    const fmi2ValueReference vKnown_ref[],
                                                    size_t nKnown, const fmi2Real dvKnown[],
                                                    fmi2Real dvUnknown[])
{
    return inner.GetDirectionalDerivative(c, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown,
                                          dvUnknown);
}

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                   size_t nvr, const fmi2Integer order[],
                                                   const fmi2Real value[])
{
    return inner.SetRealInputDerivatives(c, vr, nvr, order, value);
}

FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                    const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[])
{
    return inner.GetRealOutputDerivatives(c, vr, nvr, order, value);
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fmi2Status status = inner.DoStep(c, currentCommunicationPoint, communicationStepSize,
                                     noSetFMUStatePriorToCurrentPoint);
    return status == fmi2Discard ? requested(c, status) : status;
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c) { return inner.CancelStep(c); }

FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status* value)
{
    return inner.GetStatus(c, s, value);
}

FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value)
{
    return inner.GetRealStatus(c, s, value);
}

FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Integer* value)
{
    return inner.GetIntegerStatus(c, s, value);
}

FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Boolean* value)
{
    return inner.GetBooleanStatus(c, s, value);
}

FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2String* value)
{
    return inner.GetStringStatus(c, s, value);
}
