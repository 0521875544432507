/* The importer test program: runs every registered case in a forked child
 * with a time limit and prints one line per case and a summary. On win64,
 * which has no fork, every case runs in this process under a watchdog thread
 * (platform.h): a hang or a crash ends the run with a FAIL line naming the case.
 *
 *   harness --vars build/M.vars --fmu-dir build/ctest/M [--lib M.so]
 *           [--timeout S] [--cycles N] [--jobs J] [--quick] [--generic-only] [--no-heap-check] [--no-fork]
 *           [--leak-check-children] [--filter TEXT] [--list] [--echo-log] [--verbose] [--digest]
 *
 * Exit status 0 when every case passed. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifndef _WIN32
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

#include "cases.h"
#include "digest.h"
#include "models.h"
#include "platform.h"

HarnessOptions OPT = {10000, 0, 1};
const ModelTable *MODEL;

typedef struct {
    char name[200];
    CaseFn fn;
    const void *arg;
} Case;

static Case *cases;
static int leak_check_children;
static int print_digest; /* --digest: one line per case, the fingerprint of the FMU's answers (digest.h) */
static int n_cases, cap_cases;

void register_case(const char *name, CaseFn fn, const void *arg) {
    if (n_cases == cap_cases) {
        cap_cases = cap_cases ? 2 * cap_cases : 256;
        cases = realloc(cases, (size_t)cap_cases * sizeof *cases);
        if (!cases) {
            perror("realloc");
            exit(2);
        }
    }
    snprintf(cases[n_cases].name, sizeof cases[n_cases].name, "%s", name);
    cases[n_cases].fn = fn;
    cases[n_cases].arg = arg;
    n_cases++;
}

/* Runs one case in this process; returns the number of violations. */
static int run_here(const Case *k) {
    IMP.context = k->name;
    IMP.n_violations = 0;
    IMP.n_alloc = IMP.n_free = 0;
    IMP.bytes_live = 0;
    digest_take();
    k->fn(k->arg);
    /* the case's number too: names need not be unique, and forked children print in any order */
    if (print_digest) printf("digest %016llx %d %s\n", (unsigned long long)digest_take(), (int)(k - cases), k->name);
    if (IMP.n_alloc != IMP.n_free || IMP.bytes_live != 0)
        violation(V_MEMORY, "the FMU's allocateMemory/freeMemory calls do not balance: %ld allocations, %ld frees, "
                            "%zu bytes live",
                  IMP.n_alloc, IMP.n_free, IMP.bytes_live);
    return IMP.n_violations;
}

#ifndef _WIN32
typedef struct {
    pid_t pid;
    int index;
    double started;
    int killed;
} Running;

static pid_t start_child(const Case *k, double timeout) {
    fflush(stdout);
    const pid_t pid = fork();
    if (pid < 0) {
        perror("fork");
        exit(2);
    }
    if (pid == 0) {
        alarm((unsigned)(timeout + 0.999));
        const int n = run_here(k);
        fflush(stdout);
        /* exit() runs LeakSanitizer's check at the end of the child */
        if (leak_check_children) exit(n > 100 ? 100 : n);
        _exit(n > 100 ? 100 : n);
    }
    return pid;
}

/* How a child ended: 0 passed, else prints why and returns 1. */
static int judge(const Case *k, int status, int killed, double timeout) {
    if (killed) {
        printf("  FAIL [hang] %s: killed after %.0f s\n", k->name, timeout + 10.0);
        return 1;
    }
    if (WIFSIGNALED(status)) {
        const int sig = WTERMSIG(status);
        if (sig == SIGALRM)
            printf("  FAIL [hang] %s: no answer within %.0f s\n", k->name, timeout);
        else
            printf("  FAIL [crash] %s: signal %d (%s)\n", k->name, sig, strsignal(sig));
        return 1;
    }
    const int code = WEXITSTATUS(status);
    if (code == VALGRIND_EXIT_CODE) printf("  FAIL [memory] %s: valgrind reported errors (see above)\n", k->name);
    return code != 0;
}
#endif

static void usage(void) {
    fprintf(stderr, "usage: harness --vars FILE --fmu-dir DIR [--lib SO] [--timeout S] [--cycles N] [--jobs J] [--quick] [--generic-only]\n"
                    "               [--no-heap-check] [--no-fork] [--leak-check-children] [--filter TEXT] [--list] [--digest]\n");
    exit(2);
}

int main(int argc, char **argv) {
    const char *vars = NULL, *dir = NULL, *lib = NULL, *filter = NULL;
    double timeout = 5.0;
    int fork_cases = 1, list = 0, verbose = 0, jobs = 1, generic_only = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const int more = i + 1 < argc;
        if (!strcmp(a, "--vars") && more) vars = argv[++i];
        else if (!strcmp(a, "--fmu-dir") && more) dir = argv[++i];
        else if (!strcmp(a, "--lib") && more) lib = argv[++i];
        else if (!strcmp(a, "--filter") && more) filter = argv[++i];
        else if (!strcmp(a, "--timeout") && more) timeout = atof(argv[++i]);
        else if (!strcmp(a, "--cycles") && more) OPT.cycles = atoi(argv[++i]);
        else if (!strcmp(a, "--jobs") && more) jobs = atoi(argv[++i]);
        else if (!strcmp(a, "--quick")) OPT.quick = 1;
        else if (!strcmp(a, "--generic-only")) generic_only = 1;
        else if (!strcmp(a, "--no-heap-check")) OPT.heap_check = 0;
        else if (!strcmp(a, "--no-fork")) fork_cases = 0;
        else if (!strcmp(a, "--leak-check-children")) leak_check_children = 1;
        else if (!strcmp(a, "--list")) list = 1;
        else if (!strcmp(a, "--verbose")) verbose = 1;
        else if (!strcmp(a, "--digest")) print_digest = 1;
        else if (!strcmp(a, "--echo-log")) IMP.echo_log = 1;
        else usage();
    }
    if (!vars || (!dir && !lib) || jobs < 1) usage();
    if (!PLATFORM_CAN_FORK && (jobs > 1 || leak_check_children)) {
        fprintf(stderr, "harness: --jobs above 1 and --leak-check-children need fork, which this platform lacks "
                        "(every case runs in this process)\n");
        return 2;
    }
    if (!PLATFORM_CAN_FORK) fork_cases = 0, OPT.heap_check = 0;
    const int echo = IMP.echo_log;
    if (importer_load(lib, vars, dir)) return 2;
    if (print_digest) digest_install(&IMP.api);
    IMP.echo_log = echo;
    importer_set_mode(MODE_COUNT);
    setvbuf(stdout, NULL, _IOLBF, 0);
    MODEL = model_table(IMP.vars.model);
    register_generic_cases();
    /* quick: the generic cases with shorter steps and without the probes */
    if (OPT.quick) IMP.vars.step_size *= 0.25;
    if (!generic_only && MODEL && MODEL->register_cases) MODEL->register_cases();

    int passed = 0, failed = 0, run = 0;
    const double t0 = monotonic_seconds();
    /* static: reachable from every child, so valgrind's leak check there is clean */
    static int *selected;
#ifndef _WIN32
    static Running *pool;
#endif
    selected = calloc((size_t)n_cases + 1, sizeof *selected);
    int n_selected = 0;
    for (int i = 0; i < n_cases; i++)
        if (!filter || strstr(cases[i].name, filter)) selected[n_selected++] = i;
    if (list) {
        for (int i = 0; i < n_selected; i++) printf("%s\n", cases[selected[i]].name);
        return 0;
    }
#ifndef _WIN32
    pool = calloc((size_t)jobs, sizeof *pool);
#endif
    int next = 0, active = 0;
    while (next < n_selected || active > 0) {
        if (!fork_cases) {
            const Case *k = &cases[selected[next++]];
            const double t = monotonic_seconds();
            /* in process a hang ends the whole run (SIGALRM, or win64's watchdog with a FAIL line) */
            platform_watchdog_arm(timeout, k->name, KIND_EXIT_BASE + V_HANG);
            run++;
            const int n_violations = run_here(k);
            platform_watchdog_disarm();
            if (n_violations) {
                failed++;
                printf("FAIL %s (%.2f s)\n", k->name, monotonic_seconds() - t);
            } else {
                passed++;
                if (verbose) printf("ok %s (%.2f s)\n", k->name, monotonic_seconds() - t);
            }
            continue;
        }
#ifndef _WIN32
        while (active < jobs && next < n_selected) {
            int slot = 0;
            while (pool[slot].pid) slot++;
            pool[slot] = (Running){start_child(&cases[selected[next]], timeout), selected[next], monotonic_seconds(), 0};
            next++;
            active++;
            run++;
        }
        int status = 0;
        const pid_t pid = waitpid(-1, &status, WNOHANG);
        if (pid <= 0) {
            if (pid < 0 && errno != EINTR) {
                perror("waitpid");
                return 2;
            }
            /* the child's alarm ends a hang; the parent backs it up */
            const double t = monotonic_seconds();
            for (int i = 0; i < jobs; i++)
                if (pool[i].pid && !pool[i].killed && t - pool[i].started > timeout + 10.0) {
                    kill(pool[i].pid, SIGKILL);
                    pool[i].killed = 1;
                }
            platform_sleep_ms(1);
            continue;
        }
        int slot = 0;
        while (slot < jobs && pool[slot].pid != pid) slot++;
        if (slot == jobs) continue;
        const Running r = pool[slot];
        pool[slot].pid = 0;
        active--;
        const Case *k = &cases[r.index];
        if (judge(k, status, r.killed, timeout)) {
            failed++;
            printf("FAIL %s (%.2f s)\n", k->name, monotonic_seconds() - r.started);
        } else {
            passed++;
            if (verbose) printf("ok %s (%.2f s)\n", k->name, monotonic_seconds() - r.started);
        }
#endif
    }
#ifndef _WIN32
    free(pool);
#endif
    free(selected);
    if (list) return 0;
    printf("harness: %s, %s model table, %d cases in %.1f s\n", IMP.vars.model, MODEL ? "with its" : "no",
           run, monotonic_seconds() - t0);
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
