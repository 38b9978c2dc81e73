#pragma once

#include <cstdio>
#include <cstdlib>

// RM_ASSERT(cond, msg) checks a programmer error or invariant (shapes, NaN, slot indices).
// It stays on in Release builds; define RAMPMERGE_NO_ASSERT to compile it out.
#ifndef RAMPMERGE_NO_ASSERT
#define RM_ASSERT(cond, msg)                                                              \
  do {                                                                                    \
    if (!(cond)) [[unlikely]] {                                                           \
      std::fprintf(stderr, "rampmerge: assertion failed: %s (%s) at %s:%d\n", msg, #cond, \
                   __FILE__, __LINE__);                                                   \
      std::abort();                                                                       \
    }                                                                                     \
  } while (false)
#else
#define RM_ASSERT(cond, msg) \
  do {                       \
  } while (false)
#endif
