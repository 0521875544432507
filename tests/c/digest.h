/* A fingerprint of everything an FMU returns to the importer, to compare two binaries of one
 * FMU (linux64 and win64) bit for bit over the same calls: with --digest the harness prints one
 * per case and the fuzzer one per run, and mk/ctest.mk compares the two platforms' lines.
 *
 * digest_install() puts wrappers in front of the FMU's functions that hand back numbers (values,
 * states, derivatives, event indicators, directional derivatives, serialized states, the status
 * queries, the event info, and every call's status); each folds the status and the bits of what
 * it returned into a 64-bit FNV-1a hash of the calling thread (a second thread's calls, whose
 * order against the first is not fixed, stay out of the main thread's hash). */
#ifndef CTEST_DIGEST_H
#define CTEST_DIGEST_H

#include <stdint.h>

#include "importer.h"

void digest_install(Fmi2Api *api);
/* The calling thread's hash since the last take; starts it again. */
uint64_t digest_take(void);

#endif
