/*
 * fmi2_status_shim.c - a thin FMI 2.0 co-simulation wrapper around pythonfmu's export library.
 *
 * pythonfmu 0.7.0 maps a Python slave onto FMI so that a False return of do_step becomes
 * fmi2Discard and any Python exception becomes fmi2Fatal; nothing a slave can do yields
 * fmi2Error, a failed exit_initialization_mode cannot be signalled at all, and log messages
 * (errors included) reach the host only when it switched debug logging on. This library is the
 * FMU's binaries/linux64/<modelIdentifier>.so; it loads pythonfmu's library (shipped beside it as
 * libpythonfmu-export.so) and forwards every FMI function to it, with these changes:
 *
 *  1. Status. After the calls a slave can fail in (fmi2EnterInitializationMode,
 *     fmi2ExitInitializationMode, fmi2DoStep when it returned fmi2Discard, fmi2SetReal,
 *     fmi2SetInteger, fmi2SetBoolean, fmi2SetString, fmi2GetFMUstate, fmi2SetFMUstate) the shim
 *     reads the status the slave requests and returns fmi2Error when the slave asks for it. The
 *     status comes from a word in the shim's record of the instance (Shared, which also holds
 *     the fast path of item 8), whose address the shim hands the slave at fmi2Instantiate (and
 *     fmi2Reset) through a hidden String value reference (SHIM_WORD_VR) and which the slave
 *     writes through ctypes whenever its status changes; a slave that did not take the address (e.g. one of another package) is asked
 *     through a hidden Integer value reference instead (SHIM_STATUS_VR, answered in get_integer:
 *     a second call into Python, about 2 us, which fmi2SetReal paid each step before).
 *     fmi2SetFMUstate always asks through SHIM_STATUS_VR, whose answer also says whether the
 *     slave refused the state (SHIM_REFUSED).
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
 *  5. The FMI 2.0 co-simulation state machine (FMI 2.0.4, section 4.2.4, the call-sequence table).
 *     The shim keeps the state of each instance (instantiated, initialization mode, step
 *     complete, step failed, terminated, error, fatal) and refuses a call that the state does not
 *     allow with fmi2Error and a logged message naming the call and the state, before pythonfmu
 *     sees it. fmi2Error moves the instance into the error state (only get, fmi2SetFMUstate,
 *     fmi2Reset and fmi2FreeInstance remain), fmi2Fatal into the fatal state (only
 *     fmi2FreeInstance). fmi2Discard of fmi2DoStep moves it into "step failed": a retry restores a
 *     state saved before (fmi2SetFMUstate) or resets. fmi2SetFMUstate(NULL), or a state this
 *     instance did not save, is refused with fmi2Error and leaves the instance as it was.
 *  6. Instantiation. Before pythonfmu sees fmi2Instantiate (which crashes the process when its
 *     resources folder is missing or incomplete) the shim checks that fmuResourceLocation names
 *     an existing folder holding slavemodule.txt and the slave module it names, and that fmuGUID
 *     is the guid of the FMU's modelDescription.xml (one level above resources/); otherwise it
 *     logs why and returns NULL.
 *  7. Serialisation (canSerializeFMUstate="true"). pythonfmu 0.7.0 serialises a state by calling
 *     the slave class's _fmu_state_to_bytes and copies the bytes without any check (its
 *     fmi2SerializeFMUstate even reads as many bytes as the host's buffer has), and it
 *     deserialises any bytes through _fmu_state_from_bytes. The slaves write the payload
 *     (vawt_fmu_state.py: the variables and the dynamic state, no pickle); the shim wraps it in
 *     an envelope, after the WavePlatform's pattern (fmus/wave_platform/fmi2_state.c):
 *
 *         SerialHeader (magic "VWPS", format version, machine state, lengths) |
 *         GUID | model identifier | payload | FNV-1a 64-bit checksum of all bytes before it
 *
 *     fmi2DeSerializeFMUstate checks, before pythonfmu sees the bytes: the size against the
 *     header's lengths, the magic, the format version, the checksum (a changed byte anywhere),
 *     the model identifier and the GUID (a state of another FMU, or of another build of this
 *     one), and refuses with fmi2Error and a message naming what differs; the instance is left
 *     as it was. The deserialised state restores the machine state it was saved in. A state the
 *     slave cannot restore (e.g. its turbulence file is gone) is refused by fmi2SetFMUstate,
 *     which the slave signals with SHIM_REFUSED: fmi2Error, the instance left as it was.
 *     A state freshly deserialised counts as saved by this instance (fmi2SetFMUstate and
 *     fmi2FreeFMUstate accept it). fmi2GetFMUstate and fmi2DeSerializeFMUstate with a non-NULL
 *     *FMUstate of this instance replace that state (pythonfmu would leak it).
 *  8. The fast path of fmi2SetReal and fmi2GetReal. Through pythonfmu each call enters Python
 *     (the GIL, lists of value references and values, a method call): 2.5-3.4 us each for the
 *     rotor's four inputs and seven outputs through fmpy, against 0.9 us for the bare ctypes
 *     call, and the set and the get of each step cost more than the 3 us that the slave's
 *     Python adds to its 100 us step at 20 x 36. So the slave keeps the values of
 *     its Real inputs and outputs in two arrays of doubles (vawt_fmu_support.VawtSlave: every
 *     Python read and write of such a variable goes to its element, so the state, its
 *     serialisation, the log and pythonfmu's own calls see the same values), and at the
 *     handover of item 1 it writes into the FastPath that follows the status word the
 *     addresses of these arrays, of their value references and of the inputs' allowed ranges
 *     (finite, inclusive: the declared range within what the model accepts, e.g. the rotor's
 *     tip-speed limit). It sets FastPath.armed to SHIM_FAST_MAGIC while these hold (from a
 *     successful fmi2ExitInitializationMode, after every fmi2SetFMUstate that restores an
 *     initialised state; never before initialisation) and clears it otherwise. Then:
 *       - fmi2SetReal in step complete, with the slave's status fmi2OK, whose value references
 *         are all fast-path inputs and whose values all lie within their ranges (so NaN and
 *         +-inf do not), writes the values into the inputs' array and returns fmi2OK;
 *       - fmi2GetReal in step complete or step failed whose value references are all fast-path
 *         outputs or inputs copies the values from the arrays and returns fmi2OK.
 *     Every other call (a parameter, a value out of range, another state, a slave that did not
 *     arm) takes the checked path through pythonfmu, which logs and returns what it did before,
 *     so a host sees exactly the FMI 2.0 behaviour of the checked path, only faster; the state
 *     machine (item 5) is consulted first as for every call. Per step only fmi2DoStep enters
 *     Python. The slave's arrays live as long as the slave object; fmi2Reset hands the shared
 *     record to the new slave object (cleared first), fmi2FreeInstance ends both.
 *  9. The direct fmi2DoStep. pythonfmu's DoStep calls the slave's do_step by name with a
 *     formatted argument tuple and then walks the slave's log queue, 2-3 us of the rotor's 70 us
 *     step. At the handover of item 8 the slave also writes into the FastPath the address of
 *     its log queue and, once armed, of its prepared step (vawt_fmu_support.VawtSlave.
 *     _prepare_step: the function do_step itself runs, which hands anything but the common
 *     case to the checked step). While the fast path is armed and that step is there,
 *     fmi2DoStep calls it as pythonfmu would call do_step: with the GIL taken (PyGILState), the
 *     two times as Python floats, its truth giving fmi2OK or fmi2Discard, an exception escaping
 *     it (the slave catches every Exception) giving fmi2Fatal with its repr logged; when the
 *     slave queued messages, a call into pythonfmu that does nothing else (fmi2GetBoolean of no
 *     variable) forwards them as pythonfmu does after each call; fmi2GetRealStatus
 *     (fmi2LastSuccessfulTime) answers what pythonfmu would have recorded (t + h, or t after
 *     fmi2Discard). Items 1 and 5 apply after it as after pythonfmu's DoStep. The Python C API
 *     is looked up in the process (dlsym), so no Python header is needed; without it, or with
 *     the fast path off, fmi2DoStep goes through pythonfmu.

 * Everything else is passed through unchanged, so the FMU behaves as pythonfmu's otherwise.
 * The FMI headers are the standard ones (2-clause BSD), e.g. the copy that FMPy ships.
 */
#define _GNU_SOURCE
#include <ctype.h>
#include <dlfcn.h>
#include <pthread.h>
#include <sys/stat.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define SHIM_INNER_LIBRARY "libpythonfmu-export.so"
/* Must equal vawt_fmu_support.STATUS_VALUE_REFERENCE. */
#define SHIM_STATUS_VR 2147483000u
/* Hidden String value reference through which the shim hands the slave the address of its
   status word (item 1); must equal vawt_fmu_support.STATUS_WORD_VALUE_REFERENCE. */
#define SHIM_WORD_VR 2147483001u
/* What the slave writes into StatusWord.magic when it accepted the address; must equal
   vawt_fmu_support.STATUS_WORD_MAGIC. */
#define SHIM_WORD_MAGIC 0x56415754
/* What the slave writes into FastPath.armed while the shim may use its buffers (item 8); must
   equal vawt_fmu_support.FAST_PATH_MAGIC. */
#define SHIM_FAST_MAGIC 0x46415354
/* Most values of one fmi2SetReal that the fast path takes (item 8); longer calls take the
   checked path. */
#define SHIM_FAST_MAX 64
/* Status a slave reports after fmi2SetFMUstate when it refused the state; must equal
   vawt_fmu_support.REFUSED. */
#define SHIM_REFUSED 100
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
/* The FMU's modelIdentifier: this library's file name without ".so" (FMI 2.0, 2.3). */
static char model_identifier[256] = "";

/* States of the FMI 2.0 co-simulation state machine (item 5), as bits for the allowed masks. */
enum {
    S_INSTANTIATED = 1 << 0,
    S_INIT = 1 << 1,
    S_STEP_COMPLETE = 1 << 2,
    S_STEP_FAILED = 1 << 3,
    S_TERMINATED = 1 << 4,
    S_ERROR = 1 << 5,
    S_FATAL = 1 << 6
};
#define S_ANY (S_INSTANTIATED | S_INIT | S_STEP_COMPLETE | S_STEP_FAILED | S_TERMINATED | S_ERROR)
/* The masks of the FMI 2.0 co-simulation call-sequence table. */
#define MASK_SETUP S_INSTANTIATED
#define MASK_ENTER_INIT S_INSTANTIATED
#define MASK_EXIT_INIT S_INIT
#define MASK_TERMINATE (S_STEP_COMPLETE | S_STEP_FAILED)
#define MASK_GET (S_INIT | S_STEP_COMPLETE | S_STEP_FAILED | S_TERMINATED | S_ERROR)
#define MASK_SET (S_INSTANTIATED | S_INIT | S_STEP_COMPLETE)
#define MASK_DO_STEP S_STEP_COMPLETE
#define MASK_STATUS (S_STEP_COMPLETE | S_STEP_FAILED | S_TERMINATED)

/* A state saved by fmi2GetFMUstate, with the machine state it restores. */
typedef struct Saved {
    fmi2FMUstate state;
    int mode;
    struct Saved* next;
} Saved;

/* The status a slave requests (item 1), in memory the slave writes through ctypes: the shim
   reads it after a call instead of calling back into Python through SHIM_STATUS_VR. */
typedef struct {
    volatile int32_t status; /* fmi2OK, fmi2Discard or fmi2Error */
    volatile int32_t magic;  /* SHIM_WORD_MAGIC once the slave writes `status` */
} StatusWord;

/* The fast path (item 8): the slave's buffers of Real inputs and outputs, which the slave fills
   in at the handover (in its own memory, which lives as long as the slave object) and which the
   shim reads and writes without calling into Python while `armed` is SHIM_FAST_MAGIC. */
typedef struct {
    volatile int32_t armed;  /* SHIM_FAST_MAGIC: initialised, `lower` and `upper` hold */
    uint32_t n_inputs;       /* elements of input_vrs, lower, upper and inputs */
    uint32_t n_outputs;      /* elements of output_vrs and outputs */
    const fmi2ValueReference* input_vrs;
    const fmi2Real* lower;   /* the inputs' allowed ranges, finite, inclusive */
    const fmi2Real* upper;
    fmi2Real* inputs;        /* the values of the slave's input variables */
    const fmi2ValueReference* output_vrs;
    fmi2Real* outputs;       /* the values of the slave's output variables */
    void* step;              /* PyObject*: the slave's prepared do_step(t, h), or NULL (item 9) */
    void* log_queue;         /* PyObject*: the list of the slave's queued log messages */
} FastPath;

/* What the shim hands the slave (items 1 and 8); must match vawt_fmu_support._StatusWord. */
typedef struct {
    StatusWord word;
    FastPath fast;
} Shared;

/* One record per instance: the host's callbacks and logging choice, and ours for pythonfmu. */
typedef struct Shim {
    Shared shared;
    fmi2CallbackFunctions host;
    fmi2CallbackFunctions own;
    fmi2Component component;
    int logging_on;
    size_t n_categories;
    char** categories;
    int mode;
    char name[256];
    char guid[256];
    Saved* saved;
    int own_time;            /* the last fmi2DoStep was called directly (item 9) */
    fmi2Real last_time;      /* ... and fmi2LastSuccessfulTime after it */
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
    snprintf(model_identifier, sizeof model_identifier, "%.200s", slash ? slash + 1 : path);
    char* dot = strstr(model_identifier, ".so");
    if (dot != NULL) *dot = '\0';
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

static const char* mode_name(int mode)
{
    switch (mode) {
    case S_INSTANTIATED: return "instantiated";
    case S_INIT: return "initialization mode";
    case S_STEP_COMPLETE: return "step complete";
    case S_STEP_FAILED: return "step failed";
    case S_TERMINATED: return "terminated";
    case S_ERROR: return "error";
    default: return "fatal";
    }
}

static void shim_log(const Shim* s, fmi2Status status, const char* fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void shim_log(const Shim* s, fmi2Status status, const char* fmt, ...)
{
    char text[2048];
    va_list args;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    if (s->host.logger != NULL)
        forward(&s->host, s->name, status,
                status >= fmi2Error ? "logStatusError" : "logStatusWarning", text);
    else
        fprintf(stderr, "%s: %s\n", s->name, text);
}

/* The instance of `c` if `function` may be called in its state; else logs why and gives NULL. */
static Shim* allowed(fmi2Component c, const char* function, int mask)
{
    Shim* s = find(c);
    if (s == NULL) {
        fprintf(stderr, "fmi2_status_shim: %s called with an unknown or freed instance\n",
                function);
        return NULL;
    }
    if (!(s->mode & mask)) {
        shim_log(s, fmi2Error, "%s is not allowed in state '%s' (FMI 2.0 co-simulation call "
                 "sequence)", function, mode_name(s->mode));
        if (s->mode != S_FATAL) s->mode = S_ERROR;
        return NULL;
    }
    return s;
}

/* Record the effect of a returned status on the state machine; returns `status`. */
static fmi2Status after(Shim* s, fmi2Status status)
{
    if (status == fmi2Fatal) s->mode = S_FATAL;
    else if (status == fmi2Error) s->mode = S_ERROR;
    return status;
}

/* The status the slave reports through SHIM_STATUS_VR (fmi2OK when it cannot be read). */
static fmi2Integer slave_status(fmi2Component c)
{
    const fmi2ValueReference vr = SHIM_STATUS_VR;
    fmi2Integer value = fmi2OK;
    if (inner.GetInteger(c, &vr, 1, &value) != fmi2OK) return fmi2OK;
    return value;
}

/* The status the slave asks for after a call that the inner library reported as `status`: from
   the status word when the slave writes it, else through SHIM_STATUS_VR (a second call into
   Python, about 2 us). */
static fmi2Status requested(Shim* s, fmi2Component c, fmi2Status status)
{
    if (status != fmi2OK && status != fmi2Discard) return status;
    fmi2Integer asked = s->shared.word.magic == SHIM_WORD_MAGIC ? s->shared.word.status : slave_status(c);
    return asked == fmi2Error ? fmi2Error : status;
}

/* Hand the slave the address of its status word and fast path (a hidden String); a slave that
   does not take it (not a vawt slave, or an older one) leaves the magic unset and is asked
   through SHIM_STATUS_VR, and its fast path stays off. */
static void share_status_word(Shim* s, fmi2Component c)
{
    char text[64];
    fmi2String value = text;
    const fmi2ValueReference vr = SHIM_WORD_VR;
    memset(&s->shared, 0, sizeof s->shared);
    s->shared.word.status = fmi2OK;
    snprintf(text, sizeof text, "%p", (void*)&s->shared);
    if (inner.SetString(c, &vr, 1, &value) != fmi2OK) memset(&s->shared, 0, sizeof s->shared);
}

/* The fast path of `s` when the slave armed it, else NULL. */
static const FastPath* fast_path(const Shim* s)
{
    const FastPath* f = &s->shared.fast;
    return s->shared.word.magic == SHIM_WORD_MAGIC && f->armed == SHIM_FAST_MAGIC ? f : NULL;
}

/* The index of `vr` in `vrs` (n elements), or -1. */
static long find_vr(const fmi2ValueReference* vrs, uint32_t n, fmi2ValueReference vr)
{
    for (uint32_t i = 0; i < n; i++)
        if (vrs[i] == vr) return (long)i;
    return -1;
}

/* fmi2SetReal by the fast path (item 8): in step complete, with the slave's status fmi2OK, when
   every value reference is a fast-path input and every value lies within its range (which
   excludes NaN and +-inf), the values go into the slave's buffer and 1 is returned; else
   nothing is written and 0 sends the call the checked way through pythonfmu. */
static int fast_set(const Shim* s, const fmi2ValueReference vr[], size_t nvr,
                    const fmi2Real value[])
{
    const FastPath* f = fast_path(s);
    if (f == NULL || s->mode != S_STEP_COMPLETE || s->shared.word.status != fmi2OK ||
        nvr > SHIM_FAST_MAX || (nvr > 0 && (vr == NULL || value == NULL)))
        return 0;
    long where[SHIM_FAST_MAX];
    for (size_t i = 0; i < nvr; i++) {
        where[i] = find_vr(f->input_vrs, f->n_inputs, vr[i]);
        if (where[i] < 0 || !(value[i] >= f->lower[where[i]] && value[i] <= f->upper[where[i]]))
            return 0;
    }
    for (size_t i = 0; i < nvr; i++) f->inputs[where[i]] = value[i];
    return 1;
}

/* fmi2GetReal by the fast path (item 8): in step complete or step failed, when every value
   reference is a fast-path output or input, the values are copied from the slave's buffers
   (which are its variables) and 1 is returned; else 0 sends the call through pythonfmu. */
static int fast_get(const Shim* s, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    const FastPath* f = fast_path(s);
    if (f == NULL || !(s->mode & (S_STEP_COMPLETE | S_STEP_FAILED)) ||
        (nvr > 0 && (vr == NULL || value == NULL)))
        return 0;
    for (size_t i = 0; i < nvr; i++) {
        long j = find_vr(f->output_vrs, f->n_outputs, vr[i]);
        if (j >= 0) {
            value[i] = f->outputs[j];
            continue;
        }
        j = find_vr(f->input_vrs, f->n_inputs, vr[i]);
        if (j < 0) return 0; /* the values copied so far are overwritten by the checked path */
        value[i] = f->inputs[j];
    }
    return 1;
}

/* The functions of the Python C API that the direct fmi2DoStep calls (item 9), found in the
   process (libpython is loaded before pythonfmu's library: item 3); none when one is missing.
   PyObject* is void* here, so that no Python header is needed to compile the shim. */
static struct {
    int (*GILState_Ensure)(void);
    void (*GILState_Release)(int);
    void* (*Float_FromDouble)(double);
    void* (*Object_Vectorcall)(void*, void* const*, size_t, void*);
    int (*Object_IsTrue)(void*);
    void (*DecRef)(void*);
    long (*List_Size)(void*); /* Py_ssize_t */
    void (*Err_Fetch)(void**, void**, void**);
    void (*Err_Clear)(void);
    void* (*Object_Repr)(void*);
    const char* (*Unicode_AsUTF8)(void*);
} py;
static int py_found = 0;
static pthread_once_t py_once = PTHREAD_ONCE_INIT;

static void find_python(void)
{
#define SHIM_PY(field, name)                                                                    \
    *(void**)(&py.field) = dlsym(RTLD_DEFAULT, name);                                           \
    if (py.field == NULL) return;
    SHIM_PY(GILState_Ensure, "PyGILState_Ensure")
    SHIM_PY(GILState_Release, "PyGILState_Release")
    SHIM_PY(Float_FromDouble, "PyFloat_FromDouble")
    SHIM_PY(Object_Vectorcall, "PyObject_Vectorcall")
    SHIM_PY(Object_IsTrue, "PyObject_IsTrue")
    SHIM_PY(DecRef, "Py_DecRef")
    SHIM_PY(List_Size, "PyList_Size")
    SHIM_PY(Err_Fetch, "PyErr_Fetch")
    SHIM_PY(Err_Clear, "PyErr_Clear")
    SHIM_PY(Object_Repr, "PyObject_Repr")
    SHIM_PY(Unicode_AsUTF8, "PyUnicode_AsUTF8")
#undef SHIM_PY
    py_found = 1;
}

/* fmi2DoStep called directly (item 9): while the fast path is armed and the slave handed over
   its prepared step, call it as pythonfmu's DoStep calls do_step (the GIL taken, the two times
   as floats, the result's truth: fmi2OK or fmi2Discard) and forward what the slave logged, as
   pythonfmu does after every call. 1 with *status set; 0 sends the call through pythonfmu. */
static int direct_step(Shim* s, fmi2Component c, fmi2Real t, fmi2Real h, fmi2Status* status)
{
    const FastPath* f = fast_path(s);
    if (f == NULL || f->step == NULL || f->log_queue == NULL) return 0;
    pthread_once(&py_once, find_python);
    if (!py_found) return 0;
    int gil = py.GILState_Ensure();
    void* args[2] = {py.Float_FromDouble(t), py.Float_FromDouble(h)};
    void* result = NULL;
    if (args[0] != NULL && args[1] != NULL) result = py.Object_Vectorcall(f->step, args, 2, NULL);
    py.DecRef(args[0]); /* Py_DecRef is Py_XDECREF */
    py.DecRef(args[1]);
    if (result == NULL) {
        /* An exception escaped the slave (it catches every Exception): fatal, as pythonfmu's
           handle_py_exception makes it, with the exception's repr in the message. */
        void *type = NULL, *value = NULL, *traceback = NULL;
        py.Err_Fetch(&type, &value, &traceback);
        void* repr = value != NULL ? py.Object_Repr(value) : NULL;
        const char* text = repr != NULL ? py.Unicode_AsUTF8(repr) : NULL;
        char message[1024];
        snprintf(message, sizeof message, "Fatal py exception encountered: [doStep] direct "
                 "call\n%s", text != NULL ? text : "unknown error");
        py.Err_Clear();
        py.DecRef(repr);
        py.DecRef(type);
        py.DecRef(value);
        py.DecRef(traceback);
        py.GILState_Release(gil);
        shim_log(s, fmi2Fatal, "%s", message);
        *status = fmi2Fatal;
        return 1;
    }
    int ok = py.Object_IsTrue(result) != 0; /* as pythonfmu's static_cast<bool> */
    py.DecRef(result);
    long queued = py.List_Size(f->log_queue);
    if (queued < 0) py.Err_Clear();
    py.GILState_Release(gil);
    if (queued != 0) {
        /* pythonfmu forwards the queue after each call it makes: a call that does nothing
           else (get_boolean of no variable) forwards it as it would have after do_step. */
        inner.GetBoolean(c, NULL, 0, NULL);
    }
    s->own_time = 1;
    s->last_time = ok ? t + h : t; /* pythonfmu's lastSuccessfulTime after DoStep */
    *status = ok ? fmi2OK : fmi2Discard;
    return 1;
}

/* ---------------------------------------------------------------------------------------------
 * Instantiation checks (item 6)
 */

/* The folder of a file URI (file:///p, file://localhost/p, file:/p) or a plain path, with %XX
 * decoded, into `path`; 0 when it is not a local path. */
static int uri_to_path(const char* uri, char* path, size_t len)
{
    const char* p = uri;
    if (strncmp(p, "file://localhost/", 17) == 0) p += 16;
    else if (strncmp(p, "file:///", 8) == 0) p += 7;
    else if (strncmp(p, "file:/", 6) == 0) p += 5;
    else if (strncmp(p, "file:", 5) == 0 || strstr(p, "://") != NULL) return 0;
    size_t n = 0;
    for (; *p && n + 1 < len; p++) {
        if (p[0] == '%' && isxdigit((unsigned char)p[1]) && isxdigit((unsigned char)p[2])) {
            char hex[3] = {p[1], p[2], 0};
            path[n++] = (char)strtol(hex, NULL, 16);
            p += 2;
        } else {
            path[n++] = *p;
        }
    }
    path[n] = '\0';
    while (n > 1 && path[n - 1] == '/') path[--n] = '\0';
    return *p == '\0' && n > 0;
}

static int is_file(const char* path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* Read at most len-1 bytes of `path` into `text`; the count, or -1. */
static long read_text(const char* path, char* text, size_t len)
{
    FILE* f = fopen(path, "rb");
    if (f == NULL) return -1;
    size_t n = fread(text, 1, len - 1, f);
    fclose(f);
    text[n] = '\0';
    return (long)n;
}

/* 0 if the resources folder and the GUID are fine; else a message in `why`. */
static int check_instantiation(fmi2String guid, fmi2String location, char* why, size_t len)
{
    char folder[4096], file[4352], module[256];
    struct stat st;
    if (location == NULL || location[0] == '\0') {
        snprintf(why, len, "fmi2Instantiate: fmuResourceLocation is empty; it must name the "
                 "FMU's resources folder (a file: URI)");
        return 1;
    }
    if (!uri_to_path(location, folder, sizeof folder)) {
        snprintf(why, len, "fmi2Instantiate: fmuResourceLocation '%s' is not a local file: URI "
                 "or path", location);
        return 1;
    }
    if (stat(folder, &st) != 0 || !S_ISDIR(st.st_mode)) {
        snprintf(why, len, "fmi2Instantiate: the resources folder '%s' (fmuResourceLocation "
                 "'%s') does not exist; extract the whole FMU", folder, location);
        return 1;
    }
    snprintf(file, sizeof file, "%s/slavemodule.txt", folder);
    long n = read_text(file, module, sizeof module);
    while (n > 0 && isspace((unsigned char)module[n - 1])) module[--n] = '\0';
    if (n <= 0) {
        snprintf(why, len, "fmi2Instantiate: the resources folder '%s' is incomplete: "
                 "slavemodule.txt is missing or empty", folder);
        return 1;
    }
    snprintf(file, sizeof file, "%s/%s.py", folder, module);
    if (!is_file(file)) {
        snprintf(why, len, "fmi2Instantiate: the resources folder '%s' is incomplete: the slave "
                 "module %s.py named by slavemodule.txt is missing", folder, module);
        return 1;
    }
    snprintf(file, sizeof file, "%s/pythonfmu/fmi2slave.py", folder);
    if (!is_file(file)) {
        snprintf(why, len, "fmi2Instantiate: the resources folder '%s' is incomplete: "
                 "pythonfmu/fmi2slave.py is missing", folder);
        return 1;
    }
    if (guid == NULL) {
        snprintf(why, len, "fmi2Instantiate: fmuGUID is NULL");
        return 1;
    }
    /* modelDescription.xml sits one level above resources/ in an extracted FMU */
    snprintf(file, sizeof file, "%s/../modelDescription.xml", folder);
    static char xml[1 << 16];
    if (read_text(file, xml, sizeof xml) > 0) {
        const char* at = strstr(xml, " guid=\"");
        if (at != NULL) {
            at += 7;
            const char* end = strchr(at, '"');
            size_t glen = end ? (size_t)(end - at) : 0;
            if (end == NULL || strlen(guid) != glen || strncmp(guid, at, glen) != 0) {
                snprintf(why, len, "fmi2Instantiate: fmuGUID '%s' is not this FMU's guid '%.*s' "
                         "(modelDescription.xml and the binary come from different FMUs)", guid,
                         (int)glen, at);
                return 1;
            }
        }
    }
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * The FMI functions
 */

FMI2_Export const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

FMI2_Export const char* fmi2GetVersion(void) { return fmi2Version; }

static void report(const fmi2CallbackFunctions* functions, fmi2String name, const char* text)
{
    if (functions != NULL && functions->logger != NULL)
        forward(functions, name, fmi2Error, "logStatusError", text);
    else
        fprintf(stderr, "%s: %s\n", name ? name : "fmi2_status_shim", text);
}

FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                          fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions* functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn)
{
    char why[8192];
    if (!loaded()) {
        report(functions, instanceName, load_error);
        return NULL;
    }
    if (check_instantiation(fmuGUID, fmuResourceLocation, why, sizeof why)) {
        report(functions, instanceName, why);
        return NULL;
    }
    Shim* s = (Shim*)calloc(1, sizeof(Shim));
    if (s == NULL) return NULL;
    if (functions != NULL) s->host = *functions;
    s->own = s->host;
    s->own.logger = shim_logger;
    s->own.componentEnvironment = s;
    s->logging_on = loggingOn ? 1 : 0;
    s->mode = S_INSTANTIATED;
    snprintf(s->name, sizeof s->name, "%s", instanceName ? instanceName : "");
    snprintf(s->guid, sizeof s->guid, "%s", fmuGUID);
    fmi2Component c = inner.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation,
                                        &s->own, visible, fmi2True);
    if (c == NULL) {
        free(s);
        return NULL;
    }
    s->component = c;
    share_status_word(s, c);
    pthread_mutex_lock(&instances_lock);
    s->next = instances;
    instances = s;
    pthread_mutex_unlock(&instances_lock);
    return c;
}

static void forget_saved(Shim* s, fmi2FMUstate state)
{
    Saved** p = &s->saved;
    while (*p != NULL) {
        if (state == NULL || (*p)->state == state) {
            Saved* gone = *p;
            *p = gone->next;
            free(gone);
            if (state != NULL) return;
        } else {
            p = &(*p)->next;
        }
    }
}

FMI2_Export void fmi2FreeInstance(fmi2Component c)
{
    if (c == NULL || !loaded()) return;
    Shim* probe = find(c);
    if (probe == NULL) return; /* unknown or already freed: nothing to do */
    /* fmi2FreeInstance frees all memory the instance allocated (FMI 2.0, 2.1.5); pythonfmu
       keeps the states the host did not free, so they are released here. */
    for (Saved* k = probe->saved; k != NULL; k = k->next) {
        fmi2FMUstate gone = k->state;
        inner.FreeFMUstate(c, &gone);
    }
    inner.FreeInstance(c);
    pthread_mutex_lock(&instances_lock);
    Shim** p = &instances;
    while (*p != NULL && (*p)->component != c) p = &(*p)->next;
    Shim* s = *p;
    if (s != NULL) *p = s->next;
    pthread_mutex_unlock(&instances_lock);
    if (s != NULL) {
        forget_saved(s, NULL);
        free_categories(s);
        free(s);
    }
}

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                           size_t nCategories, const fmi2String categories[])
{
    Shim* s = allowed(c, "fmi2SetDebugLogging", S_ANY);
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
    Shim* s = allowed(c, "fmi2SetupExperiment", MASK_SETUP);
    if (s == NULL) return fmi2Error;
    return after(s, requested(s, c, inner.SetupExperiment(c, toleranceDefined, tolerance,
                                                       startTime, stopTimeDefined, stopTime)));
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Shim* s = allowed(c, "fmi2EnterInitializationMode", MASK_ENTER_INIT);
    if (s == NULL) return fmi2Error;
    fmi2Status status = requested(s, c, inner.EnterInitializationMode(c));
    if (status <= fmi2Warning) s->mode = S_INIT;
    return after(s, status);
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Shim* s = allowed(c, "fmi2ExitInitializationMode", MASK_EXIT_INIT);
    if (s == NULL) return fmi2Error;
    fmi2Status status = requested(s, c, inner.ExitInitializationMode(c));
    if (status <= fmi2Warning) s->mode = S_STEP_COMPLETE;
    return after(s, status);
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c)
{
    Shim* s = allowed(c, "fmi2Terminate", MASK_TERMINATE);
    if (s == NULL) return fmi2Error;
    fmi2Status status = inner.Terminate(c);
    if (status <= fmi2Warning) s->mode = S_TERMINATED;
    return after(s, status);
}

FMI2_Export fmi2Status fmi2Reset(fmi2Component c)
{
    Shim* s = allowed(c, "fmi2Reset", S_ANY);
    if (s == NULL) return fmi2Error;
    s->shared.fast.armed = 0; /* the slave object and its buffers go */
    fmi2Status status = inner.Reset(c);
    if (status <= fmi2Warning) {
        s->mode = S_INSTANTIATED;
        share_status_word(s, c); /* pythonfmu may have made a new slave object */
    }
    return after(s, status);
}

#define SHIM_ACCESS(kind, type, mask, check)                                                    \
    FMI2_Export fmi2Status fmi2##kind(fmi2Component c, const fmi2ValueReference vr[],          \
                                      size_t nvr, type value[])                                 \
    {                                                                                           \
        Shim* s = allowed(c, "fmi2" #kind, mask);                                               \
        if (s == NULL) return fmi2Error;                                                        \
        fmi2Status status = inner.kind(c, vr, nvr, value);                                      \
        return after(s, check ? requested(s, c, status) : status);                                 \
    }

SHIM_ACCESS(GetInteger, fmi2Integer, MASK_GET, 0)
SHIM_ACCESS(GetBoolean, fmi2Boolean, MASK_GET, 0)
SHIM_ACCESS(GetString, fmi2String, MASK_GET, 0)
SHIM_ACCESS(SetInteger, const fmi2Integer, MASK_SET, 1)
SHIM_ACCESS(SetBoolean, const fmi2Boolean, MASK_SET, 1)
#undef SHIM_ACCESS

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   fmi2Real value[])
{
    Shim* s = allowed(c, "fmi2GetReal", MASK_GET);
    if (s == NULL) return fmi2Error;
    if (fast_get(s, vr, nvr, value)) return fmi2OK;
    return after(s, inner.GetReal(c, vr, nvr, value));
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   const fmi2Real value[])
{
    Shim* s = allowed(c, "fmi2SetReal", MASK_SET);
    if (s == NULL) return fmi2Error;
    if (fast_set(s, vr, nvr, value)) return fmi2OK;
    return after(s, requested(s, c, inner.SetReal(c, vr, nvr, value)));
}

FMI2_Export fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2String value[])
{
    Shim* s = allowed(c, "fmi2SetString", MASK_SET);
    if (s == NULL) return fmi2Error;
    for (size_t i = 0; vr != NULL && i < nvr; i++) {
        if (vr[i] == SHIM_WORD_VR) { /* the shim's own; a host must not move the status word */
            shim_log(s, fmi2Error, "fmi2SetString: value reference %u is not a variable of "
                     "this FMU", (unsigned)vr[i]);
            return after(s, fmi2Error);
        }
    }
    return after(s, requested(s, c, inner.SetString(c, vr, nvr, value)));
}

static Saved* find_saved(Shim* s, fmi2FMUstate state)
{
    Saved* known = s->saved;
    while (known != NULL && (state == NULL || known->state != state)) known = known->next;
    return state == NULL ? NULL : known;
}

/* Record `state` (new from pythonfmu) as saved by `s` in machine state `mode`. `previous` is the
 * host's *FMUstate before the call: a state of this instance that the new one replaces (FMI 2.0,
 * 2.1.8: the FMU may reuse it); pythonfmu ignores it and makes a new one, so the old one is
 * released here instead of leaking. 0 on success. */
static int remember(Shim* s, fmi2Component c, fmi2FMUstate previous, fmi2FMUstate state,
                    int mode)
{
    Saved* known = find_saved(s, state);
    Saved* old = (previous != NULL && previous != state) ? find_saved(s, previous) : NULL;
    if (old != NULL) {
        fmi2FMUstate gone = previous;
        forget_saved(s, previous);
        inner.FreeFMUstate(c, &gone);
    }
    if (known == NULL) {
        known = (Saved*)calloc(1, sizeof(Saved));
        if (known == NULL) return 1;
        known->state = state;
        known->next = s->saved;
        s->saved = known;
    }
    known->mode = mode;
    return 0;
}

FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state)
{
    Shim* s = allowed(c, "fmi2GetFMUstate", S_ANY);
    if (s == NULL) return fmi2Error;
    if (state == NULL) {
        shim_log(s, fmi2Error, "fmi2GetFMUstate: the FMUstate pointer is NULL");
        return fmi2Error; /* a bad argument; the instance stays as it is */
    }
    fmi2FMUstate previous = *state;
    fmi2Status status = requested(s, c, inner.GetFMUstate(c, state));
    if (status <= fmi2Warning && *state != NULL && remember(s, c, previous, *state, s->mode))
        return fmi2Error;
    return after(s, status);
}

FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    Shim* s = allowed(c, "fmi2SetFMUstate", S_ANY);
    if (s == NULL) return fmi2Error;
    Saved* known = find_saved(s, state);
    if (state == NULL || known == NULL) {
        shim_log(s, fmi2Error, "fmi2SetFMUstate: %s; the instance is left as it was (state '%s')",
                 state == NULL ? "the FMUstate is NULL"
                               : "the FMUstate was not saved by this instance (or was freed)",
                 mode_name(s->mode));
        return fmi2Error;
    }
    fmi2Status status = inner.SetFMUstate(c, state);
    if (status <= fmi2Warning) {
        fmi2Integer asked = slave_status(c);
        if (asked == SHIM_REFUSED) return fmi2Error; /* refused and logged; left as it was */
        if (asked == fmi2Error) status = fmi2Error;
        else s->mode = known->mode;
    }
    return after(s, status);
}

FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state)
{
    Shim* s = allowed(c, "fmi2FreeFMUstate", S_ANY);
    if (s == NULL) return fmi2Error;
    if (state == NULL || *state == NULL) return fmi2OK;
    Saved* known = find_saved(s, *state);
    if (known == NULL) {
        shim_log(s, fmi2Error, "fmi2FreeFMUstate: the FMUstate was not saved by this instance "
                 "(or was freed already)");
        return fmi2Error;
    }
    forget_saved(s, *state);
    return after(s, inner.FreeFMUstate(c, state));
}

/* The serialised form (item 7); all fields in the byte order of the machine that wrote it. */
#define SERIAL_MAGIC 0x53505756u /* the bytes "VWPS" on a little-endian machine */
#define SERIAL_VERSION 1u
typedef struct {
    uint32_t magic;
    uint32_t version;
    uint32_t mode;         /* the machine state the state was saved in (item 5) */
    uint32_t guid_length;  /* bytes of the GUID that follow the header */
    uint32_t model_length; /* bytes of the model identifier that follow the GUID */
    uint32_t reserved;     /* 0 */
    uint64_t payload_length;
} SerialHeader;
#define SERIAL_CHECKSUM_SIZE sizeof(uint64_t)

static uint64_t fnv1a(const unsigned char* bytes, size_t n)
{
    uint64_t h = 14695981039346656037ull; /* the FNV-1a 64-bit offset basis */
    for (size_t i = 0; i < n; ++i) {
        h ^= bytes[i];
        h *= 1099511628211ull;
    }
    return h;
}

/* The payload size of a state of `s`; 0 (logged) when it cannot be serialised. */
static size_t payload_size(Shim* s, fmi2Component c, fmi2FMUstate state, const char* function)
{
    if (state == NULL || find_saved(s, state) == NULL) {
        shim_log(s, fmi2Error, "%s: %s; the instance is left as it was", function,
                 state == NULL ? "the FMUstate is NULL"
                               : "the FMUstate was not saved by this instance (or was freed)");
        return 0;
    }
    size_t n = 0;
    if (inner.SerializedFMUstateSize(c, state, &n) != fmi2OK || n == 0) {
        shim_log(s, fmi2Error, "%s: the slave could not serialise the state (see the log "
                 "above); the instance is left as it was", function);
        return 0;
    }
    return n;
}

static size_t serial_size(size_t payload)
{
    return sizeof(SerialHeader) + strlen(model_identifier) + payload + SERIAL_CHECKSUM_SIZE;
}

FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state,
                                                  size_t* size)
{
    Shim* s = allowed(c, "fmi2SerializedFMUstateSize", S_ANY);
    if (s == NULL) return fmi2Error;
    if (size == NULL) {
        shim_log(s, fmi2Error, "fmi2SerializedFMUstateSize: the size pointer is NULL");
        return fmi2Error;
    }
    size_t n = payload_size(s, c, state, "fmi2SerializedFMUstateSize");
    if (n == 0) return fmi2Error; /* refused; the instance is left as it was */
    *size = serial_size(n) + strlen(s->guid);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state,
                                             fmi2Byte serializedState[], size_t size)
{
    Shim* s = allowed(c, "fmi2SerializeFMUstate", S_ANY);
    if (s == NULL) return fmi2Error;
    size_t n = payload_size(s, c, state, "fmi2SerializeFMUstate");
    if (n == 0) return fmi2Error;
    size_t glen = strlen(s->guid), mlen = strlen(model_identifier);
    size_t total = serial_size(n) + glen;
    if (serializedState == NULL || size < total) {
        shim_log(s, fmi2Error, "fmi2SerializeFMUstate: a buffer of %zu bytes, %zu needed "
                 "(fmi2SerializedFMUstateSize)", serializedState == NULL ? (size_t)0 : size,
                 total);
        return fmi2Error;
    }
    unsigned char* out = (unsigned char*)serializedState;
    SerialHeader header;
    memset(&header, 0, sizeof header);
    header.magic = SERIAL_MAGIC;
    header.version = SERIAL_VERSION;
    header.mode = (uint32_t)find_saved(s, state)->mode;
    header.guid_length = (uint32_t)glen;
    header.model_length = (uint32_t)mlen;
    header.payload_length = (uint64_t)n;
    unsigned char* payload = out + sizeof header + glen + mlen;
    if (inner.SerializeFMUstate(c, state, (fmi2Byte*)payload, n) != fmi2OK) {
        shim_log(s, fmi2Error, "fmi2SerializeFMUstate: the slave could not serialise the state");
        return fmi2Error;
    }
    memcpy(out, &header, sizeof header);
    memcpy(out + sizeof header, s->guid, glen);
    memcpy(out + sizeof header + glen, model_identifier, mlen);
    uint64_t checksum = fnv1a(out, total - SERIAL_CHECKSUM_SIZE);
    memcpy(out + total - SERIAL_CHECKSUM_SIZE, &checksum, SERIAL_CHECKSUM_SIZE);
    return fmi2OK;
}

static int valid_mode(uint32_t mode)
{
    return mode == S_INSTANTIATED || mode == S_INIT || mode == S_STEP_COMPLETE ||
           mode == S_STEP_FAILED || mode == S_TERMINATED || mode == S_ERROR;
}

/* Refuse serialised bytes: logged with `why`; the instance is left as it was. */
static fmi2Status refuse_bytes(Shim* s, const char* why)
{
    shim_log(s, fmi2Error, "fmi2DeSerializeFMUstate: %s; the state is refused and the instance "
             "is left as it was", why);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                               size_t size, fmi2FMUstate* state)
{
    Shim* s = allowed(c, "fmi2DeSerializeFMUstate", S_ANY);
    if (s == NULL) return fmi2Error;
    char why[1024];
    const unsigned char* in = (const unsigned char*)serializedState;
    if (state == NULL) return refuse_bytes(s, "the FMUstate pointer is NULL");
    size_t least = sizeof(SerialHeader) + SERIAL_CHECKSUM_SIZE;
    if (in == NULL || size < least) {
        snprintf(why, sizeof why, "%zu bytes are too few for a serialised state of %s (at least "
                 "%zu)", in == NULL ? (size_t)0 : size, model_identifier, least);
        return refuse_bytes(s, why);
    }
    SerialHeader header;
    memcpy(&header, in, sizeof header);
    if (header.magic != SERIAL_MAGIC) {
        snprintf(why, sizeof why, "the bytes are not a serialised state of a vawt Python FMU "
                 "(magic 0x%08x, expected 0x%08x)", (unsigned)header.magic,
                 (unsigned)SERIAL_MAGIC);
        return refuse_bytes(s, why);
    }
    if (header.version != SERIAL_VERSION) {
        snprintf(why, sizeof why, "the state has format version %u; this FMU reads format "
                 "version %u", (unsigned)header.version, (unsigned)SERIAL_VERSION);
        return refuse_bytes(s, why);
    }
    uint64_t announced = (uint64_t)least + header.guid_length + header.model_length;
    if (header.payload_length > (uint64_t)SIZE_MAX - announced ||
        announced + header.payload_length != (uint64_t)size) {
        snprintf(why, sizeof why, "%zu bytes, but the header announces %llu (the bytes were cut "
                 "or extended)", size, (unsigned long long)(announced + header.payload_length));
        return refuse_bytes(s, why);
    }
    uint64_t checksum;
    memcpy(&checksum, in + size - SERIAL_CHECKSUM_SIZE, SERIAL_CHECKSUM_SIZE);
    if (checksum != fnv1a(in, size - SERIAL_CHECKSUM_SIZE)) {
        return refuse_bytes(s, "the checksum does not match: the bytes were changed after "
                            "fmi2SerializeFMUstate");
    }
    const char* guid = (const char*)in + sizeof header;
    const char* model = guid + header.guid_length;
    size_t mlen = strlen(model_identifier);
    if (header.model_length != mlen || memcmp(model, model_identifier, mlen) != 0) {
        snprintf(why, sizeof why, "the state is one of the FMU '%.*s', not of '%s'",
                 (int)(header.model_length < 200 ? header.model_length : 200), model,
                 model_identifier);
        return refuse_bytes(s, why);
    }
    size_t glen = strlen(s->guid);
    if (header.guid_length != glen || memcmp(guid, s->guid, glen) != 0) {
        snprintf(why, sizeof why, "the state is one of another build of %s (GUID '%.*s'; this "
                 "FMU's is '%s')", model_identifier,
                 (int)(header.guid_length < 200 ? header.guid_length : 200), guid, s->guid);
        return refuse_bytes(s, why);
    }
    if (!valid_mode(header.mode)) {
        snprintf(why, sizeof why, "the state names no valid machine state (%u)",
                 (unsigned)header.mode);
        return refuse_bytes(s, why);
    }
    const fmi2Byte* payload = (const fmi2Byte*)(model + header.model_length);
    fmi2FMUstate previous = *state;
    fmi2FMUstate made = NULL;
    fmi2Status status = inner.DeSerializeFMUstate(c, payload, (size_t)header.payload_length,
                                                  &made);
    if (status > fmi2Warning || made == NULL) {
        return after(s, status > fmi2Warning ? status : fmi2Error);
    }
    if (remember(s, c, previous, made, (int)header.mode)) return fmi2Error;
    *state = made;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                    const fmi2ValueReference vUnknown_ref[],
                                                    size_t nUnknown,
                                                    const fmi2ValueReference vKnown_ref[],
                                                    size_t nKnown, const fmi2Real dvKnown[],
                                                    fmi2Real dvUnknown[])
{
    Shim* s = allowed(c, "fmi2GetDirectionalDerivative", S_ANY);
    if (s == NULL) return fmi2Error;
    return after(s, inner.GetDirectionalDerivative(c, vUnknown_ref, nUnknown, vKnown_ref, nKnown,
                                                   dvKnown, dvUnknown));
}

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                   size_t nvr, const fmi2Integer order[],
                                                   const fmi2Real value[])
{
    Shim* s = allowed(c, "fmi2SetRealInputDerivatives", MASK_SET);
    if (s == NULL) return fmi2Error;
    return after(s, inner.SetRealInputDerivatives(c, vr, nvr, order, value));
}

FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                    const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[])
{
    Shim* s = allowed(c, "fmi2GetRealOutputDerivatives", MASK_GET);
    if (s == NULL) return fmi2Error;
    return after(s, inner.GetRealOutputDerivatives(c, vr, nvr, order, value));
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Shim* s = allowed(c, "fmi2DoStep", MASK_DO_STEP);
    if (s == NULL) return fmi2Error;
    fmi2Status status;
    if (!direct_step(s, c, currentCommunicationPoint, communicationStepSize, &status)) {
        status = inner.DoStep(c, currentCommunicationPoint, communicationStepSize,
                              noSetFMUStatePriorToCurrentPoint);
        if (status != fmi2Fatal) s->own_time = 0;
    }
    if (status == fmi2Discard) {
        status = requested(s, c, status);
        if (status == fmi2Discard) s->mode = S_STEP_FAILED;
    }
    return after(s, status);
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c)
{
    Shim* s = allowed(c, "fmi2CancelStep", 0); /* fmi2DoStep never returns fmi2Pending */
    (void)s;
    return fmi2Error;
}

#define SHIM_STATUS(kind, type)                                                                 \
    FMI2_Export fmi2Status fmi2Get##kind(fmi2Component c, const fmi2StatusKind k, type* value) \
    {                                                                                           \
        Shim* s = allowed(c, "fmi2Get" #kind, MASK_STATUS);                                     \
        if (s == NULL) return fmi2Error;                                                        \
        return inner.Get##kind(c, k, value);                                                    \
    }

SHIM_STATUS(Status, fmi2Status)
SHIM_STATUS(IntegerStatus, fmi2Integer)
SHIM_STATUS(BooleanStatus, fmi2Boolean)
SHIM_STATUS(StringStatus, fmi2String)
#undef SHIM_STATUS

FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real* value)
{
    Shim* s = allowed(c, "fmi2GetRealStatus", MASK_STATUS);
    if (s == NULL) return fmi2Error;
    if (k == fmi2LastSuccessfulTime && s->own_time && value != NULL) {
        *value = s->last_time; /* the last step was called directly (item 9) */
        return fmi2OK;
    }
    return inner.GetRealStatus(c, k, value);
}
