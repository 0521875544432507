/* The operating-system pieces of the importer programs (platform.h). */
#include "platform.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>

const char *const PLATFORM_BINARY_DIR = "win64";
const char *const PLATFORM_LIBRARY_SUFFIX = ".dll";
const int PLATFORM_CAN_FORK = 0;

void *platform_open_library(const char *path, char *why, size_t n_why) {
    HMODULE h = LoadLibraryA(path);
    if (!h) snprintf(why, n_why, "LoadLibrary failed with Windows error %lu", (unsigned long)GetLastError());
    return (void *)h;
}

void *platform_symbol(void *library, const char *name) {
    return (void *)GetProcAddress((HMODULE)library, name);
}

void platform_absolute_path(const char *path, char *out, size_t n) {
    if (!_fullpath(out, path, n)) snprintf(out, n, "%s", path);
}

void platform_sleep_ms(int ms) { Sleep((DWORD)ms); }

size_t platform_heap_in_use(void) { return 0; }

/* The watchdog: one thread, started on the first arm, that waits for the deadline of the armed
 * case; a disarm or a new arm wakes it. Everything it reads is under the critical section. */
static CRITICAL_SECTION watch_lock;
static CONDITION_VARIABLE watch_changed;
static HANDLE watch_thread;
static ULONGLONG watch_deadline; /* GetTickCount64 ms; 0: disarmed */
static double watch_seconds;
static int watch_exit_code;
static char watch_what[256];

static DWORD WINAPI watchdog(LPVOID unused) {
    (void)unused;
    EnterCriticalSection(&watch_lock);
    for (;;) {
        const ULONGLONG now = GetTickCount64();
        if (!watch_deadline) {
            SleepConditionVariableCS(&watch_changed, &watch_lock, INFINITE);
        } else if (now < watch_deadline) {
            SleepConditionVariableCS(&watch_changed, &watch_lock, (DWORD)(watch_deadline - now));
        } else {
            printf("  FAIL [hang] %s: no answer within %.0f s\n", watch_what, watch_seconds);
            fflush(stdout);
            /* the case still runs in another thread: end the process at once */
            TerminateProcess(GetCurrentProcess(), (UINT)watch_exit_code);
        }
    }
    return 0;
}

static LONG WINAPI unhandled(EXCEPTION_POINTERS *e) {
    printf("  FAIL [crash] %s: exception 0x%08lx\n", watch_what[0] ? watch_what : "(no case running)",
           (unsigned long)e->ExceptionRecord->ExceptionCode);
    fflush(stdout);
    TerminateProcess(GetCurrentProcess(), 3);
    return EXCEPTION_EXECUTE_HANDLER;
}

void platform_watchdog_arm(double seconds, const char *what, int exit_code) {
    if (!watch_thread) {
        InitializeCriticalSection(&watch_lock);
        InitializeConditionVariable(&watch_changed);
        SetUnhandledExceptionFilter(unhandled);
        watch_thread = CreateThread(NULL, 0, watchdog, NULL, 0, NULL);
        if (!watch_thread) {
            fprintf(stderr, "the watchdog thread could not start (Windows error %lu)\n", (unsigned long)GetLastError());
            exit(2);
        }
    }
    EnterCriticalSection(&watch_lock);
    snprintf(watch_what, sizeof watch_what, "%s", what);
    watch_seconds = seconds;
    watch_exit_code = exit_code;
    watch_deadline = GetTickCount64() + (ULONGLONG)(seconds * 1000.0 + 0.5);
    WakeConditionVariable(&watch_changed);
    LeaveCriticalSection(&watch_lock);
}

void platform_watchdog_disarm(void) {
    if (!watch_thread) return;
    EnterCriticalSection(&watch_lock);
    watch_deadline = 0;
    WakeConditionVariable(&watch_changed);
    LeaveCriticalSection(&watch_lock);
}

#else
#include <dlfcn.h>
#include <malloc.h>
#include <unistd.h>

const char *const PLATFORM_BINARY_DIR = "linux64";
const char *const PLATFORM_LIBRARY_SUFFIX = ".so";
const int PLATFORM_CAN_FORK = 1;

void *platform_open_library(const char *path, char *why, size_t n_why) {
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) snprintf(why, n_why, "%s", dlerror());
    return h;
}

void *platform_symbol(void *library, const char *name) { return dlsym(library, name); }

void platform_absolute_path(const char *path, char *out, size_t n) {
    char buf[4096];
    if (realpath(path, buf)) snprintf(out, n, "%s", buf);
    else snprintf(out, n, "%s", path);
}

void platform_sleep_ms(int ms) { usleep((useconds_t)ms * 1000u); }

size_t platform_heap_in_use(void) {
    const struct mallinfo2 mi = mallinfo2();
    return mi.uordblks + mi.hblkhd;
}

/* alarm's SIGALRM ends the process (the forked child, or the whole in-process run) */
void platform_watchdog_arm(double seconds, const char *what, int exit_code) {
    (void)what, (void)exit_code;
    alarm((unsigned)(seconds + 0.999));
}

void platform_watchdog_disarm(void) { alarm(0); }
#endif
