// ripsnav._ripsnav: the compiled part of the `ripsnav` package. The pure-Python layer
// (python/ripsnav/) re-exports it with the parts that need no C++.
#include "cli/version.hpp"
#include "python/bind_common.hpp"

namespace ripsnav::py_bind {
namespace {

// InputError -> ripsnav.InputError (a ValueError) with .file, .line, .column, .message and the
// CLI's one-line text as str().
void register_errors(py::module_& m) {
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.doc() =
      "Bad user input: the CLI's one-line message as str(); .file, .line, .column (0 when "
      "unknown) and .message say where and what.";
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
  register_errors(m);
  bind_scenario(m);
  bind_world(m);
  bind_mission(m);
  bind_tools(m);
}
