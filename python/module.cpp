// The Python module's native part, `jamrheo._jamrheo`: the runner layer (runner/runs.hpp,
// oscillate.hpp, ensemble.hpp, the study's analysis) bound for Python, with packings and results as
// objects holding numpy copies of their data. Keys are those of the protocol key tables
// (protocol/keys.hpp): a keyword argument is set on the table exactly as a --flag is, so names,
// defaults, ranges and messages are the command line's. The datasets of a result are those of its
// file (io::sample_columns, io::event_columns, io::step_columns). The pure-Python package
// (python/jamrheo/__init__.py) documents the functions and turns the tables into numpy arrays.
//
// The GIL is released while C++ runs; callbacks (progress, the signal check) take it back. A
// SIGINT while a run goes on stops it as it stops the command line: the run ends with status
// interrupted, its output (if one was given) holds everything so far and resumes, and the
// KeyboardInterrupt is raised with the result attached as its `result`.
#include "binding.hpp"

namespace py = pybind11;
using namespace jamrheo;

PYBIND11_MODULE(_jamrheo, m) {
  m.doc() = "jamrheo's native part; use the package `jamrheo`";
  m.attr("__version__") = software_version();

  static py::exception<ConvergenceError> convergence(m, "ConvergenceError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {  // NOLINT(performance-unnecessary-value-param): pybind11's signature
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const OutputExistsError& e) {
      PyErr_SetString(PyExc_FileExistsError, e.what());
    } catch (const FileError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const ConvergenceError& e) {
      PyErr_SetString(convergence.ptr(), e.what());
    }
  });
  python::bind_objects(m);
  python::bind_functions(m);
}
