#include "errors.h"

namespace py = pybind11;

namespace trajrt::python {

void register_errors(py::module_& m) {
  // Kept alive for the interpreter's lifetime (the translator refers to it).
  static py::handle error_type = py::exception<StatusError>(m, "Error", PyExc_RuntimeError).release();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const StatusError& e) {
      py::object err = error_type(e.status.to_string());
      err.attr("code") = status_code_name(e.status.code());
      err.attr("message") = e.status.message();
      PyErr_SetObject(error_type.ptr(), err.ptr());
    }
  });
}

}  // namespace trajrt::python
