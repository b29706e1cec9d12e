/* An experiment, not part of the tuner: preloaded next to libpython, it keeps one Python
 * thread state per host thread alive between PythonFMU's FMI calls.
 *
 * PythonFMU wraps every FMI call in PyGILState_Ensure/PyGILState_Release. On a thread Python
 * has never seen (any thread of a host that is not Python, e.g. wmr-tuner's), Ensure creates a
 * thread state and Release deletes it again, so every fmi2GetReal/SetReal/DoStep allocates
 * and frees a thread state and its 16 KiB frame stack (an mmap and a munmap). A Python host
 * (fmpy) calls from threads that keep theirs. Here the outermost Release of a thread parks its
 * state (PyEval_SaveThread, which also releases the GIL) instead, and the next outermost
 * Ensure resumes it (PyEval_RestoreThread).
 *
 *     cc -shared -fPIC -O2 -o keep_thread_state.so keep_thread_state.c -ldl
 *     LD_PRELOAD="keep_thread_state.so $LIBPYTHON" wmr-tuner simulate … --plant WmrPyPlant.fmu
 */
#define _GNU_SOURCE
#include <dlfcn.h>

typedef struct _ts PyThreadState;
typedef int PyGILState_STATE;

PyThreadState *PyEval_SaveThread(void);
void PyEval_RestoreThread(PyThreadState *);

static __thread PyThreadState *parked;
static __thread int depth;

PyGILState_STATE PyGILState_Ensure(void) {
    static PyGILState_STATE (*real)(void);
    if (!real) real = (PyGILState_STATE (*)(void))dlsym(RTLD_NEXT, "PyGILState_Ensure");
    if (depth++ == 0 && parked) {
        PyThreadState *state = parked;
        parked = 0;
        PyEval_RestoreThread(state);
        return 1; /* PyGILState_UNLOCKED; the matching Release is ours */
    }
    return real();
}

void PyGILState_Release(PyGILState_STATE state) {
    static void (*real)(PyGILState_STATE);
    if (!real) real = (void (*)(PyGILState_STATE))dlsym(RTLD_NEXT, "PyGILState_Release");
    if (--depth == 0) {
        /* The thread state made by the first Ensure keeps its count of one: park it. */
        parked = PyEval_SaveThread();
        return;
    }
    real(state);
}
