#include <pybind11/pybind11.h>

#include <cstring>
#include <filesystem>
#include <new>

#include "expose.hpp"
#include "psofnn/common.hpp"
#include "psofnn/io/loop_config.hpp"

namespace py = pybind11;

namespace psofnn::python {

namespace {

// Messages may quote bytes from files (paths, keys) that are not UTF-8: those become \xNN escapes
// instead of a UnicodeDecodeError hiding the real error.
void set_error(PyObject* type, const char* what) {
  PyObject* message = PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)), "backslashreplace");
  if (!message) return;  // the decoding error is set instead (only when out of memory)
  PyErr_SetObject(type, message);
  Py_DECREF(message);
}

}  // namespace

std::vector<std::string> preset_dirs(const std::vector<std::string>& first) {
  const std::string init = py::module_::import("psofnn").attr("__file__").cast<std::string>();
  return io::preset_search_path(first, {(std::filesystem::path(init).parent_path() / "data").string()});
}

void warn(const char* category, const std::string& message) {
  const py::object type = py::module_::import("psofnn._core").attr(category);
  if (PyErr_WarnEx(type.ptr(), message.c_str(), 1) != 0) throw py::error_already_set();
}

void expose_common(py::module_& m) {
  m.attr("MAX_DOF") = kMaxDof;
  // The package's warning categories, so that a caller can filter each.
  for (const auto& [name, doc] : {std::pair{"PlanWarning", "A plan came back, with something its user should know."},
                                  std::pair{"ModelWarning", "A robot was built, with something left out."}}) {
    const std::string qualified = std::string("psofnn._core.") + name;
    m.attr(name) = py::reinterpret_steal<py::object>(
        PyErr_NewExceptionWithDoc(qualified.c_str(), doc, PyExc_UserWarning, nullptr));
  }
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidInputError& e) {
      set_error(PyExc_ValueError, e.what());
    } catch (const InterruptedError& e) {
      set_error(PyExc_KeyboardInterrupt, e.what());
    } catch (const OutOfMemoryError& e) {
      set_error(PyExc_MemoryError, e.what());
    } catch (const Error& e) {
      set_error(PyExc_RuntimeError, e.what());
    } catch (const std::bad_alloc&) {
      set_error(PyExc_MemoryError, "out of memory (std::bad_alloc)");
    }
  });
}

}  // namespace psofnn::python
