/* The in-process time limit and crash report of platform.h, shown to work (tests/test_c_harness_win64.py):
 *
 *   watchdog_probe hang|crash|pass
 *
 * prints 100 lines (left in stdout's buffer), arms the watchdog for 1 s as "probe case", then
 * loops for ever (hang), writes through a NULL pointer (crash), or disarms and waits 1.5 s (pass).
 * The hang and the crash must end the process with a FAIL line naming the case after the 100
 * lines; the pass must end with "probe passed" and status 0. */
#include <stdio.h>
#include <string.h>

#include "importer.h"
#include "platform.h"

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: watchdog_probe hang|crash|pass\n");
        return 2;
    }
    for (int i = 0; i < 100; i++) printf("line %d\n", i);
    platform_watchdog_arm(1.0, "probe case", KIND_EXIT_BASE + V_HANG);
    if (!strcmp(argv[1], "hang")) {
        for (volatile unsigned long n = 0;; n++) {
        }
    } else if (!strcmp(argv[1], "crash")) {
        volatile int *volatile nowhere = NULL;
        *nowhere = 1;
    }
    platform_watchdog_disarm();
    platform_sleep_ms(1500);
    printf("probe passed\n");
    return 0;
}
