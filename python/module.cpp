// ripsnav._ripsnav: the compiled part of the `ripsnav` package. The pure-Python layer
// (python/ripsnav/) re-exports it with the parts that need no C++.
#include "cli/version.hpp"
#include "geometry/assert.hpp"
#include "python/bind_common.hpp"

namespace ripsnav::py_bind {
namespace {

// InputError -> ripsnav.InputError (a ValueError) with .file, .line, .column, .message and the
// CLI's one-line text as str(). InternalError (a failed RIPSNAV_ASSERT, geometry/assert.hpp) ->
// ripsnav.InternalError, a RuntimeError.
void register_errors(py::module_& m) {
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.doc() =
      "Bad user input: the CLI's one-line message as str(); .file, .line, .column (0 when "
      "unknown) and .message say where and what.";
  static py::exception<InternalError> internal_error(m, "InternalError", PyExc_RuntimeError);
  internal_error.doc() =
      "A broken internal invariant (a bug in ripsnav, not bad input): \"internal error at "
      "FILE:LINE: message (condition)\". The CLI aborts with this line; a Mission that raised it "
      "refuses further steps.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object inst = py::reinterpret_borrow<py::object>(input_error)(e.what());
      inst.attr("file") = e.file;
      inst.attr("line") = e.line;
      inst.attr("column") = e.col;
      inst.attr("message") = e.message;
      PyErr_SetObject(input_error.ptr(), inst.ptr());
    } catch (const InternalError& e) {
      PyErr_SetString(internal_error.ptr(), e.what());
    }
  });
}

}  // namespace
}  // namespace ripsnav::py_bind

PYBIND11_MODULE(_ripsnav, m) {
  using namespace ripsnav::py_bind;
  m.doc() = "ripsnav's mission API (C++): scenarios, missions, worlds, the Rips complex, certificates.";
  m.attr("__version__") = ripsnav::cli::version();
  m.attr("_binary_dir") = RIPSNAV_BINARY_DIR;
  // From now on a broken invariant throws instead of aborting the interpreter (process-wide).
  ripsnav::set_internal_errors_throw(true);
  register_errors(m);
  m.def("_internal_error_for_tests", [] { RIPSNAV_ASSERT(false, "test hook"); },
        "Test hook, not API: fails RIPSNAV_ASSERT(false, \"test hook\") so the tests can check "
        "that a broken internal invariant raises ripsnav.InternalError (no public call is known "
        "to reach one).");
  bind_scenario(m);
  bind_world(m);
  bind_mission(m);
  bind_tools(m);
}
