#include "bindings.hpp"

#include "convert.hpp"
#include "handoff/view_page.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <optional>

namespace symdock::python {

void bindView(py::module_& m) {
  m.def("view", [](const std::filesystem::path& plan_dir, const std::optional<std::filesystem::path>& out) {
    Json report;
    {
      py::gil_scoped_release release;  // the resolved-rate comparison is flown again
      report = writePlanView(plan_dir, out.value_or(std::filesystem::path()));
    }
    return toPython(report);
  }, py::arg("plan_dir"), py::arg("out") = py::none(),
        "Writes the HTML page of a plan directory that `symdock view` writes (default plan_dir/view.html): "
        "the dict of `view --json`.");
}

}  // namespace symdock::python
