#include <pybind11/pybind11.h>

#include "expose.hpp"
#include "psofnn/common.hpp"

namespace py = pybind11;

namespace psofnn::python {

void expose_common(py::module_& m) {
  m.attr("MAX_DOF") = kMaxDof;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidInputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const FailureError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    } catch (const Error& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
}

}  // namespace psofnn::python
