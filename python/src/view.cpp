#include "bindings.hpp"

#include "convert.hpp"
#include "campaign/view_data.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <optional>

namespace symdock::python {

void bindView(py::module_& m) {
  m.def("view", [](const std::filesystem::path& directory, const std::optional<std::filesystem::path>& out) {
    Json report;
    {
      py::gil_scoped_release release;  // a plan's resolved-rate comparison is flown again
      report = writeView(directory, out.value_or(std::filesystem::path()));
    }
    return toPython(report);
  }, py::arg("directory"), py::arg("out") = py::none(),
        "Writes the HTML page of a plan or campaign directory that `symdock view` writes (default "
        "directory/view.html): the dict of `view --json`.");
}

}  // namespace symdock::python
