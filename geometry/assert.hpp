// Checked internal invariants: always on, also in Release builds. A failed check calls
// internal_error() out of line (the passing check costs one branch). By default it prints
//   ripsnav: internal error at FILE:LINE: msg (cond)
// to stderr and aborts: the CLI and C++ users. A process that opts in with
// set_internal_errors_throw(true) (the Python module, at import) gets an InternalError instead,
// so the interpreter survives. Limits: inside an OpenMP region it still aborts with the line
// above (an exception cannot leave the region); in a noexcept function or a destructor the
// exception ends in std::terminate (libstdc++ prints its what()). The state the failed call was
// changing is not repaired: callers must treat the object as unusable.
#pragma once
#include <cstdio>   // kept: includers may rely on them from the old macro
#include <cstdlib>
#include <stdexcept>

namespace ripsnav {

// what(): "internal error at FILE:LINE: msg (cond)".
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] void internal_error(const char* file, int line, const char* msg, const char* cond);

// Process-wide; thread-safe. Off by default.
void set_internal_errors_throw(bool on);
bool internal_errors_throw();

}  // namespace ripsnav

#define RIPSNAV_ASSERT(cond, msg)                                      \
  do {                                                                 \
    if (!(cond)) [[unlikely]]                                          \
      ::ripsnav::internal_error(__FILE__, __LINE__, (msg), #cond);     \
  } while (0)
