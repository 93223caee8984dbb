#include "geometry/assert.hpp"

#include <omp.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace ripsnav {
namespace {
std::atomic<bool> throw_internal_errors{false};
}  // namespace

void set_internal_errors_throw(bool on) { throw_internal_errors.store(on); }
bool internal_errors_throw() { return throw_internal_errors.load(); }

void internal_error(const char* file, int line, const char* msg, const char* cond) {
  // omp_get_level() counts inactive regions too (an `if` clause that was false, one thread):
  // an exception may leave none of them.
  if (throw_internal_errors.load() && omp_get_level() == 0)
    throw InternalError(std::string("internal error at ") + file + ":" + std::to_string(line) +
                        ": " + msg + " (" + cond + ")");
  std::fprintf(stderr, "ripsnav: internal error at %s:%d: %s (%s)\n", file, line, msg, cond);
  std::abort();
}

}  // namespace ripsnav
