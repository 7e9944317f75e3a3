#pragma once
// Hot loops are compiled twice, for AVX2 and for the x86-64 baseline, and the right one is picked
// when the program loads (GCC function multi-versioning): one binary that runs everywhere and uses
// the wide units where they exist.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define PAPERTRACK_HOT_LOOP __attribute__((target_clones("avx2", "default")))
#else
#define PAPERTRACK_HOT_LOOP
#endif
