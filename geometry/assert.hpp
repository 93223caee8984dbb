// Checked internal invariants: always on, also in Release builds.
#pragma once
#include <cstdio>
#include <cstdlib>

#define RIPSNAV_ASSERT(cond, msg)                                                              \
  do {                                                                                         \
    if (!(cond)) {                                                                             \
      std::fprintf(stderr, "ripsnav: internal error at %s:%d: %s (%s)\n", __FILE__, __LINE__, \
                   msg, #cond);                                                                \
      std::abort();                                                                            \
    }                                                                                          \
  } while (0)
