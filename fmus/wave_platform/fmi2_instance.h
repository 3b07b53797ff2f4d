/*
 * fmi2_instance.h - the instance of the WavePlatform FMU, shared by the two FMI 2.0 source files
 * (fmi2_interface.c: creation, initialization, get/set; fmi2_state.c: FMU state, stepping, status).
 */
#ifndef FMI2_INSTANCE_H
#define FMI2_INSTANCE_H

#include "fmi2Functions.h"
#include "wave_model.h"

typedef enum {
    MODE_INSTANTIATED = 1 << 0,
    MODE_INITIALIZATION = 1 << 1,
    MODE_STEP_COMPLETE = 1 << 2,
    MODE_TERMINATED = 1 << 3,
    MODE_ERROR = 1 << 4
} Mode;

#define MODE_ANY (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP_COMPLETE | MODE_TERMINATED | MODE_ERROR)
#define MODE_SETUP (MODE_INSTANTIATED | MODE_INITIALIZATION)

/* Everything fmi2GetFMUstate saves: the model and where the instance is in the state machine. */
#define STATE_MAGIC 0x57505354u /* "WPST" */
typedef struct {
    unsigned magic;
    unsigned size;
    int mode;
    int dirty;
    double start_time;
    WaveModel model;
} SavedState;

typedef struct {
    fmi2CallbackFunctions cb;
    char *name;
    int logging_on;
    int log_calls;
    SavedState s; /* mode, start time, model */
} Instance;

/* Memory: the importer's functions when it gives both, else the C library's. */
void *wp_allocate(const fmi2CallbackFunctions *cb, size_t size);
void wp_release(const fmi2CallbackFunctions *cb, void *pointer);

/* Pass a printf-formatted message to the logger; fmi2OK messages only with logCalls enabled. */
void wp_log(const Instance *inst, fmi2Status status, const char *category, const char *fmt, ...);

/* Log an error, put the instance into the error state and return fmi2Error. */
fmi2Status wp_fail(Instance *inst, const char *fmt, ...);

/* 1 if `function` may be called in one of `modes`; else wp_fail and 0. */
int wp_allowed(Instance *inst, const char *function, int modes);

#define LOG_CALL(inst, ...) wp_log((inst), fmi2OK, "logCalls", __VA_ARGS__)

#endif /* FMI2_INSTANCE_H */
