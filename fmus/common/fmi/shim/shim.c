/*
 * FMI 2.0 co-simulation shim in front of pythonfmu's binary.
 *
 * Installed as binaries/linux64/<modelIdentifier>.so of every DDMS FMU; pythonfmu's own binary is
 * beside it as <modelIdentifier>_pythonfmu.so. The shim
 *
 *  1. makes Python available: if the host process already runs an initialised interpreter (fmpy,
 *     the orchestrator), nothing is done; otherwise libpython is loaded RTLD_GLOBAL (path from
 *     $DDMS_FMU_LIBPYTHON, else resources/ddms_python.cfg written at build time, else the soname)
 *     and initialised with an isolated PyConfig whose executable is the Python that built the FMU
 *     ($DDMS_FMU_PYTHON overrides it), so that its pyvenv.cfg and site-packages are found; the
 *     main thread state is then released so that pythonfmu's PyGILState_Ensure works from any
 *     thread. The interpreter is never finalised.
 *  2. dlopens pythonfmu's binary RTLD_LOCAL and forwards every fmi2 function to it.
 *  3. wraps the host's logger: pythonfmu always gets loggingOn = true (it drops every message,
 *     errors included, otherwise); the shim forwards warnings and errors always, OK-level messages
 *     only if the host asked for logging (and for the categories it selected), with '%' escaped
 *     since FMI loggers take a format string.
 *  4. maps statuses to FMI semantics (see shim_status):
 *       - any status after the model logged an fmi2Error message in the same call -> Error (a user
 *         error: bad parameter, bad input file, no convergence; this instance is unusable, the
 *         others are not). Behind the shim our adapters report errors this way only -- log, then
 *         return normally -- because pythonfmu's binary corrupts the interpreter on a Python
 *         exception (its cleanPyObject() drops the class, instance and message-list references
 *         in the exception handler and again in the destructor: a double Py_DECREF, and later
 *         calls use the freed instance). A Fatal that still follows an error message (an adapter
 *         built without the shim's protocol) is mapped the same way, pythonfmu's "Fatal py
 *         exception" message being forwarded as an Error-level detail only if the host asked;
 *       - Fatal with no such message (an exception the model did not report, a crash) -> Fatal;
 *       - Discard with no error message (a step the model declined) -> Discard;
 *       - anything else unchanged.
 *
 * Only <dlfcn.h>, libc and the types of <Python.h> are used: no libpython symbol is linked, every
 * Python function is looked up with dlsym, so the shim loads in any host, with RTLD_NOW too.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h> /* first: its pyconfig.h defines _GNU_SOURCE (dladdr, RTLD_DEFAULT) */

#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define SHIM_CONFIG_FILE "ddms_python.cfg"
#define SHIM_INNER_SUFFIX "_pythonfmu.so"
#define SHIM_MAX_CATEGORIES 16

/* ---------------------------------------------------------------------------------------------
 * pythonfmu's functions
 * ------------------------------------------------------------------------------------------- */

#define SHIM_FORWARDED(X)                                                                          \
    X(fmi2SetDebugLogging) X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetupExperiment)           \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate) X(fmi2Reset)     \
    X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString) X(fmi2SetReal)             \
    X(fmi2SetInteger) X(fmi2SetBoolean) X(fmi2SetString) X(fmi2GetFMUstate) X(fmi2SetFMUstate)     \
    X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize) X(fmi2SerializeFMUstate)                     \
    X(fmi2DeSerializeFMUstate) X(fmi2GetDirectionalDerivative) X(fmi2SetRealInputDerivatives)      \
    X(fmi2GetRealOutputDerivatives) X(fmi2DoStep) X(fmi2CancelStep) X(fmi2GetStatus)               \
    X(fmi2GetRealStatus) X(fmi2GetIntegerStatus) X(fmi2GetBooleanStatus) X(fmi2GetStringStatus)

typedef struct {
#define SHIM_FIELD(name) name##TYPE *name;
    SHIM_FORWARDED(SHIM_FIELD)
#undef SHIM_FIELD
} InnerApi;

static InnerApi inner;
static int inner_loaded = 0;
static pthread_mutex_t load_lock = PTHREAD_MUTEX_INITIALIZER;
static char load_error[1024] = "";

/* ---------------------------------------------------------------------------------------------
 * One instance: the host's callbacks and the wrapped ones handed to pythonfmu
 * ------------------------------------------------------------------------------------------- */

typedef struct {
    fmi2Component inner;            /* pythonfmu's component */
    fmi2CallbackFunctions host;     /* the host's callbacks (a copy) */
    fmi2CallbackFunctions wrapped;  /* given to pythonfmu; it keeps the pointer */
    fmi2Boolean host_logging;       /* loggingOn as the host last set it */
    size_t n_categories;            /* categories the host selected (0: all) */
    char *categories[SHIM_MAX_CATEGORIES];
    int error_logged;               /* an fmi2Error message was logged during the current call */
} Shim;

static int category_selected(const Shim *s, fmi2String category) {
    if (s->n_categories == 0) return 1;
    for (size_t i = 0; i < s->n_categories; i++) {
        if (strcmp(s->categories[i], "logAll") == 0) return 1;
        if (category && strcmp(s->categories[i], category) == 0) return 1;
    }
    return 0;
}

/* Send a literal message to the host's logger ('%' doubled: the host takes a format string). */
static void host_log(const Shim *s, fmi2String instance_name, fmi2Status status, fmi2String category,
                     const char *message) {
    if (!s->host.logger) return;
    size_t n = strlen(message), extra = 0;
    for (size_t i = 0; i < n; i++) extra += message[i] == '%';
    char *escaped = malloc(n + extra + 1);
    if (!escaped) return;
    char *out = escaped;
    for (size_t i = 0; i < n; i++) {
        *out++ = message[i];
        if (message[i] == '%') *out++ = '%';
    }
    *out = '\0';
    s->host.logger(s->host.componentEnvironment, instance_name, status, category, escaped);
    free(escaped);
}

/* The logger pythonfmu calls; its messages are literal (it passes no format arguments). */
static void shim_logger(fmi2ComponentEnvironment env, fmi2String instance_name, fmi2Status status,
                        fmi2String category, fmi2String message, ...) {
    Shim *s = (Shim *)env;
    if (!s || !message) return;
    if (status == fmi2Error) {
        s->error_logged = 1;
    } else if (status == fmi2Fatal && s->error_logged) {
        /* pythonfmu's report of the exception our adapter raised after logging the error */
        if (s->host_logging) host_log(s, instance_name, fmi2Error, category, message);
        return;
    }
    if (status >= fmi2Warning || (s->host_logging && category_selected(s, category))) {
        host_log(s, instance_name, status, category, message);
    }
}

/* The status mapping documented at the top of this file. */
static fmi2Status shim_status(const Shim *s, fmi2Status status) {
    if (s->error_logged && status != fmi2Error) return fmi2Error;
    return status;
}

/* ---------------------------------------------------------------------------------------------
 * Locating files: this library's own path, the FMU's resources, the build-time configuration
 * ------------------------------------------------------------------------------------------- */

static int own_path(char *buf, size_t size) {
    Dl_info info;
    if (!dladdr((void *)&own_path, &info) || !info.dli_fname) return -1;
    if (!realpath(info.dli_fname, buf)) {
        if (strlen(info.dli_fname) >= size) return -1;
        strcpy(buf, info.dli_fname);
    }
    return 0;
}

/* Read `key=value` from resources/ddms_python.cfg (three directories above this library). */
static int config_value(const char *key, char *value, size_t size) {
    char path[PATH_MAX];
    if (own_path(path, sizeof path) != 0) return -1;
    for (int up = 0; up < 3; up++) {
        char *slash = strrchr(path, '/');
        if (!slash) return -1;
        *slash = '\0';
    }
    if (strlen(path) + sizeof("/resources/" SHIM_CONFIG_FILE) > sizeof path) return -1;
    strcat(path, "/resources/" SHIM_CONFIG_FILE);
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char line[PATH_MAX + 64];
    size_t key_len = strlen(key);
    int found = -1;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = '\0';
        if (strncmp(line, key, key_len) == 0 && line[key_len] == '=') {
            snprintf(value, size, "%s", line + key_len + 1);
            found = value[0] ? 0 : -1;
            break;
        }
    }
    fclose(f);
    return found;
}

/* $env_name, else the build-time configuration's key; returns 0 if found. */
static int setting(const char *env_name, const char *key, char *value, size_t size) {
    const char *env = getenv(env_name);
    if (env && env[0]) {
        snprintf(value, size, "%s", env);
        return 0;
    }
    return config_value(key, value, size);
}

/* ---------------------------------------------------------------------------------------------
 * Python
 * ------------------------------------------------------------------------------------------- */

#define PYSYM(handle, name)                                                                        \
    __typeof__(&name) p_##name = (__typeof__(&name))dlsym(handle, #name);                          \
    if (!p_##name) {                                                                               \
        snprintf(load_error, sizeof load_error, "libpython has no symbol %s", #name);              \
        return -1;                                                                                 \
    }

static void *open_libpython(void) {
    char path[PATH_MAX];
    const int flags = RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE;
    void *handle = NULL;
    if (setting("DDMS_FMU_LIBPYTHON", "libpython", path, sizeof path) == 0) {
        handle = dlopen(path, flags);
        if (handle) return handle;
        snprintf(load_error, sizeof load_error, "cannot load libpython '%s' (%s); set DDMS_FMU_LIBPYTHON",
                 path, dlerror());
    }
    char soname[64];
    snprintf(soname, sizeof soname, "libpython%d.%d.so.1.0", PY_MAJOR_VERSION, PY_MINOR_VERSION);
    handle = dlopen(soname, flags);
    if (!handle && !load_error[0]) {
        snprintf(load_error, sizeof load_error, "cannot load %s (%s); set DDMS_FMU_LIBPYTHON", soname,
                 dlerror());
    }
    if (handle) load_error[0] = '\0';
    return handle;
}

/* Initialise the interpreter in the environment of the FMU's Python, then release the GIL. */
static int start_python(void *py) {
    PYSYM(py, Py_GetVersion)
    PYSYM(py, Py_PreInitialize)
    PYSYM(py, PyPreConfig_InitIsolatedConfig)
    PYSYM(py, PyConfig_InitIsolatedConfig)
    PYSYM(py, PyConfig_SetBytesString)
    PYSYM(py, PyConfig_Clear)
    PYSYM(py, Py_InitializeFromConfig)
    PYSYM(py, PyStatus_Exception)
    PYSYM(py, PyEval_SaveThread)

    char expected[16];
    snprintf(expected, sizeof expected, "%d.%d.", PY_MAJOR_VERSION, PY_MINOR_VERSION);
    if (strncmp(p_Py_GetVersion(), expected, strlen(expected)) != 0) {
        snprintf(load_error, sizeof load_error, "libpython is version %.20s; this FMU was built for %d.%d",
                 p_Py_GetVersion(), PY_MAJOR_VERSION, PY_MINOR_VERSION);
        return -1;
    }
    char executable[PATH_MAX];
    if (setting("DDMS_FMU_PYTHON", "python", executable, sizeof executable) != 0) {
        snprintf(load_error, sizeof load_error,
                 "no Python environment: set DDMS_FMU_PYTHON to the python executable of an environment "
                 "with this FMU's dependencies");
        return -1;
    }
    PyPreConfig preconfig;
    p_PyPreConfig_InitIsolatedConfig(&preconfig);
    preconfig.utf8_mode = 1; /* hosts often run in the C locale */
    PyStatus status = p_Py_PreInitialize(&preconfig);
    if (p_PyStatus_Exception(status)) goto failed;

    PyConfig config;
    p_PyConfig_InitIsolatedConfig(&config); /* ignores PYTHON* variables, no signal handlers */
    config.buffered_stdio = 0; /* never finalised: buffered output would be lost at exit */
    status = p_PyConfig_SetBytesString(&config, &config.executable, executable);
    if (!p_PyStatus_Exception(status)) {
        status = p_PyConfig_SetBytesString(&config, &config.program_name, executable);
    }
    if (!p_PyStatus_Exception(status)) status = p_Py_InitializeFromConfig(&config);
    p_PyConfig_Clear(&config);
    if (p_PyStatus_Exception(status)) goto failed;
    (void)p_PyEval_SaveThread(); /* the main thread state is kept, never restored */
    return 0;
failed:
    snprintf(load_error, sizeof load_error, "Python initialisation failed: %s%s%s",
             status.func ? status.func : "", status.func ? ": " : "", status.err_msg ? status.err_msg : "");
    return -1;
}

/* Python present and initialised (by the host or by us); 0 on success. */
static int ensure_python(void) {
    int (*is_initialized)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (is_initialized && is_initialized()) return 0; /* a Python host: nothing to do */
    void *py = is_initialized ? RTLD_DEFAULT : open_libpython();
    if (!py) return -1;
    is_initialized = (int (*)(void))dlsym(py, "Py_IsInitialized");
    if (is_initialized && is_initialized()) return 0;
    return start_python(py);
}

/* Load pythonfmu's binary and resolve its functions (once per process). */
static int load_inner(void) {
    pthread_mutex_lock(&load_lock);
    if (inner_loaded) {
        pthread_mutex_unlock(&load_lock);
        return 0;
    }
    int rc = -1;
    load_error[0] = '\0';
    char path[PATH_MAX];
    if (own_path(path, sizeof path) != 0) {
        snprintf(load_error, sizeof load_error, "cannot find the path of the FMU binary");
        goto done;
    }
    size_t n = strlen(path);
    if (n > 3 && strcmp(path + n - 3, ".so") == 0) path[n - 3] = '\0';
    if (strlen(path) + sizeof SHIM_INNER_SUFFIX > sizeof path) goto done;
    strcat(path, SHIM_INNER_SUFFIX);
    if (ensure_python() != 0) goto done;
    void *handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        snprintf(load_error, sizeof load_error, "cannot load %s: %s", path, dlerror());
        goto done;
    }
#define SHIM_RESOLVE(name)                                                                         \
    inner.name = (name##TYPE *)dlsym(handle, #name);                                               \
    if (!inner.name) {                                                                             \
        snprintf(load_error, sizeof load_error, "%s has no %s", path, #name);                      \
        goto done;                                                                                 \
    }
    SHIM_FORWARDED(SHIM_RESOLVE)
#undef SHIM_RESOLVE
    inner_loaded = 1;
    rc = 0;
done:
    pthread_mutex_unlock(&load_lock);
    return rc;
}

/* ---------------------------------------------------------------------------------------------
 * The FMI 2.0 co-simulation API
 * ------------------------------------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Shim *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    if (functions) s->host = *functions;
    s->host_logging = loggingOn;
    if (load_inner() != 0) {
        host_log(s, instanceName, fmi2Error, "logStatusError", load_error);
        free(s);
        return NULL;
    }
    s->wrapped = s->host;
    s->wrapped.logger = shim_logger;
    s->wrapped.componentEnvironment = s;
    s->inner = inner.fmi2Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, &s->wrapped,
                                     visible, fmi2True);
    if (!s->inner) {
        free(s);
        return NULL;
    }
    return s;
}

static void free_categories(Shim *s) {
    for (size_t i = 0; i < s->n_categories; i++) free(s->categories[i]);
    s->n_categories = 0;
}

void fmi2FreeInstance(fmi2Component c) {
    Shim *s = (Shim *)c;
    if (!s) return;
    inner.fmi2FreeInstance(s->inner);
    free_categories(s);
    free(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Shim *s = (Shim *)c;
    if (!s) return fmi2Error;
    free_categories(s);
    s->host_logging = loggingOn;
    if (loggingOn && categories) {
        for (size_t i = 0; i < nCategories && i < SHIM_MAX_CATEGORIES; i++) {
            if (categories[i]) s->categories[s->n_categories++] = strdup(categories[i]);
        }
    }
    s->error_logged = 0;
    /* pythonfmu keeps logging everything; the shim filters */
    return shim_status(s, inner.fmi2SetDebugLogging(s->inner, fmi2True, 0, NULL));
}

#define SHIM_CALL(name, params, args)                                                              \
    fmi2Status name params {                                                                       \
        Shim *s = (Shim *)c;                                                                       \
        if (!s) return fmi2Error;                                                                  \
        s->error_logged = 0;                                                                       \
        return shim_status(s, inner.name args);                                                    \
    }

SHIM_CALL(fmi2SetupExperiment,
          (fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime,
           fmi2Boolean stopTimeDefined, fmi2Real stopTime),
          (s->inner, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime))
SHIM_CALL(fmi2EnterInitializationMode, (fmi2Component c), (s->inner))
SHIM_CALL(fmi2ExitInitializationMode, (fmi2Component c), (s->inner))
SHIM_CALL(fmi2Terminate, (fmi2Component c), (s->inner))
SHIM_CALL(fmi2Reset, (fmi2Component c), (s->inner))
SHIM_CALL(fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]),
          (s->inner, vr, nvr, value))
SHIM_CALL(fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]),
          (s->inner, vr, nvr, value))
SHIM_CALL(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]),
          (s->inner, vr, nvr, value))
SHIM_CALL(fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]),
          (s->inner, vr, nvr, value))
SHIM_CALL(fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]),
          (s->inner, vr, nvr, value))
SHIM_CALL(fmi2SetInteger,
          (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]),
          (s->inner, vr, nvr, value))
SHIM_CALL(fmi2SetBoolean,
          (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]),
          (s->inner, vr, nvr, value))
SHIM_CALL(fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]),
          (s->inner, vr, nvr, value))
SHIM_CALL(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *state), (s->inner, state))
SHIM_CALL(fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate state), (s->inner, state))
SHIM_CALL(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *state), (s->inner, state))
SHIM_CALL(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate state, size_t *size),
          (s->inner, state, size))
SHIM_CALL(fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate state, fmi2Byte serializedState[], size_t size),
          (s->inner, state, serializedState, size))
SHIM_CALL(fmi2DeSerializeFMUstate,
          (fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *state),
          (s->inner, serializedState, size, state))
SHIM_CALL(fmi2GetDirectionalDerivative,
          (fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
           const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[]),
          (s->inner, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown))
SHIM_CALL(fmi2SetRealInputDerivatives,
          (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[],
           const fmi2Real value[]),
          (s->inner, vr, nvr, order, value))
SHIM_CALL(fmi2GetRealOutputDerivatives,
          (fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[], fmi2Real value[]),
          (s->inner, vr, nvr, order, value))
SHIM_CALL(fmi2DoStep,
          (fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
           fmi2Boolean noSetFMUStatePriorToCurrentPoint),
          (s->inner, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint))
SHIM_CALL(fmi2CancelStep, (fmi2Component c), (s->inner))
SHIM_CALL(fmi2GetStatus, (fmi2Component c, const fmi2StatusKind kind, fmi2Status *value), (s->inner, kind, value))
SHIM_CALL(fmi2GetRealStatus, (fmi2Component c, const fmi2StatusKind kind, fmi2Real *value), (s->inner, kind, value))
SHIM_CALL(fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind kind, fmi2Integer *value),
          (s->inner, kind, value))
SHIM_CALL(fmi2GetBooleanStatus, (fmi2Component c, const fmi2StatusKind kind, fmi2Boolean *value),
          (s->inner, kind, value))
SHIM_CALL(fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind kind, fmi2String *value),
          (s->inner, kind, value))
