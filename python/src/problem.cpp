#include "bindings.hpp"

#include "convert.hpp"
#include "handoff/checksum.hpp"
#include "handoff/problem_file.hpp"

namespace symdock::python {

void bindProblem(py::module_& m) {
  py::class_<Problem>(m, "Problem", "A validated docking problem (docs/file-formats.md, problem files).")
      .def_property_readonly("name", [](const Problem& p) { return p.problem.name; })
      .def_property_readonly("source", [](const Problem& p) { return p.problem.source; }, "Where it was read from.")
      .def_property_readonly("n_links", [](const Problem& p) { return p.problem.chain.numLinks(); })
      .def("_fields", [](const Problem& p) { return toPython(problemJson(p.problem)); },
           "The fields as nested dicts, named as in the file, in the file's units (handoff/problem_file.hpp).")
      .def("to_yaml", [](const Problem& p) { return p.yaml; }, "The YAML text the problem was read from.")
      .def("__repr__", [](const Problem& p) {
        return "<symdock.Problem '" + p.problem.name + "', " + std::to_string(p.problem.chain.numLinks()) + " links>";
      });

  m.def("load_problem", [](const std::string& path) {
    Problem p;
    p.problem = loadProblem(path);  // the CLI's checks and messages
    p.yaml = readBytes(path, kExitProblem);  // the bytes plan directories store
    return p;
  }, py::arg("path"), "Reads and validates a problem file; raises symdock.ProblemError naming the field.");
  m.def("problem_from_yaml", [](const std::string& text, const std::string& source) {
    Problem p;
    p.yaml = text;
    p.problem = parseProblem(text, source);
    return p;
  }, py::arg("text"), py::arg("source") = "<string>", "Parses and validates problem YAML text.");
}

}  // namespace symdock::python
