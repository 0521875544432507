/* What the importer programs need from the operating system, in one place, so that the same
 * sources build for linux64 (dlopen, fork, alarm, glibc's heap counters) and for win64 with
 * mingw-w64 (LoadLibrary, run under wine; no fork, so cases and sequences run in one process
 * under a watchdog thread, and an unhandled exception is reported as a crash of the case that
 * was running). */
#ifndef CTEST_PLATFORM_H
#define CTEST_PLATFORM_H

#include <stddef.h>

/* The FMU's library: a handle, or NULL with the reason in why. */
void *platform_open_library(const char *path, char *why, size_t n_why);
void *platform_symbol(void *library, const char *name);
/* The absolute form of a folder, for the resource URI; the path itself when that fails. */
void platform_absolute_path(const char *path, char *out, size_t n);
/* The platform's name for the FMU binary folder and the library suffix: linux64/.so, win64/.dll. */
extern const char *const PLATFORM_BINARY_DIR;
extern const char *const PLATFORM_LIBRARY_SUFFIX;
void platform_sleep_ms(int ms);
/* Bytes the C library's heap has in use, or 0 where it cannot tell (win64: the check is off). */
size_t platform_heap_in_use(void);
/* 1 where one case or sequence can run in a child process of its own (fork), else 0. */
extern const int PLATFORM_CAN_FORK;

/* In-process time limit: after platform_watchdog_arm(s, what), unless disarmed within s seconds,
 * the process prints "  FAIL [hang] <what>: no answer within <s> s" and ends with exit_code
 * (POSIX: alarm, whose SIGALRM ends it; win64: a watchdog thread). Also installs, once, the
 * report of an unhandled exception (win64: "  FAIL [crash] <what>: exception 0x...", exit 3). */
void platform_watchdog_arm(double seconds, const char *what, int exit_code);
void platform_watchdog_disarm(void);

#endif
