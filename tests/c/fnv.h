/* The 64-bit FNV-1a hash both importer fingerprints fold bytes into: digest.c (FMI 2.0, behind
 * wrappers of the FMU's functions) and fmi3_check.c (FMI 3.0, at its calls), so that two platforms'
 * runs of the same calls can be compared line by line by compare_digests.py. */
#ifndef CTEST_FNV_H
#define CTEST_FNV_H

#include <stddef.h>
#include <stdint.h>

#define FNV_OFFSET_BASIS 0xcbf29ce484222325ULL

static inline uint64_t fnv_fold(uint64_t hash, const void *data, size_t n) {
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) hash = (hash ^ p[i]) * 0x100000001b3ULL;
    return hash;
}

#endif
