// The symdock Python module's extension (symdock._core): each bind* function exposes one area of
// the libraries; the public names are re-exported by symdock/__init__.py (docs/python.md).
#include "bindings.hpp"
#include "convert.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "symdock: plans and validates deformation docking of free-floating symmetric adaptive structures";
  symdock::python::registerErrors();
  symdock::python::bindProblem(m);
  symdock::python::bindReports(m);
  symdock::python::bindCampaigns(m);
}
