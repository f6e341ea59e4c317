// The symdock Python module's extension (symdock._core): each bind* function exposes one area of
// the libraries; the public names are re-exported by symdock/__init__.py (docs/python.md).
#include "bindings.hpp"
#include "convert.hpp"
#include "handoff/plan_data.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "symdock: plans and validates deformation docking of free-floating symmetric adaptive structures";
  m.attr("__version__") = symdock::kSymdockVersion;  // `symdock --version`'s
  symdock::python::registerErrors();
  m.def("_exit_codes", &symdock::python::exitCodeTable,
        "The exit codes (problems/errors.hpp SYMDOCK_EXIT_CODES): a list of (code, name, Python class, description); "
        "symdock/__init__.py builds its exception classes from it.");
  symdock::python::bindProblem(m);
  symdock::python::bindReports(m);
  symdock::python::bindCampaigns(m);
  symdock::python::bindView(m);
}
