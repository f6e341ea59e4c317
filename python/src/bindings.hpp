// The pieces of the symdock Python module, one function per area, each over the libraries.
#pragma once

#include "problems/problem.hpp"

#include <pybind11/pybind11.h>

#include <string>

namespace symdock::python {

namespace py = pybind11;

/// A problem as Python sees it: the validated description and the YAML text it was read from
/// (plan directories store those bytes, and their SHA-256, as problem.yaml).
struct Problem {
  DockingProblem problem;
  std::string yaml;
};

/// symdock.Problem, load_problem, problem_from_yaml.
void bindProblem(py::module_& m);
/// montecarlo, bench.
void bindCampaigns(py::module_& m);
/// workspace, simulate, plan (PlanResult), export, verify.
void bindReports(py::module_& m);
/// view.
void bindView(py::module_& m);

}  // namespace symdock::python
