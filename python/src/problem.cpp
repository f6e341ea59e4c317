#include "bindings.hpp"

#include "convert.hpp"

#include <fstream>
#include <iterator>
#include <sstream>

namespace symdock::python {

namespace {

py::list vec(const VecX& v) {
  py::list l;
  for (Eigen::Index i = 0; i < v.size(); ++i) l.append(v(i));
  return l;
}
py::list point(const Vec2& p) { return vec(VecX(p)); }
py::object optional(const std::optional<double>& v) { return v ? py::object(py::float_(*v)) : py::object(py::none()); }

py::list links(const DockingProblem& p) {
  py::list l;
  for (const Link& k : p.chain.links) {
    py::dict d;
    d["length"] = k.length;
    d["mass"] = k.mass;
    d["inertia"] = k.inertia;
    d["com_from_a"] = k.com_from_a;
    d["radius"] = k.radius;
    l.append(d);
  }
  return l;
}

py::dict joints(const DockingProblem& p) {
  const JointSpec& j = p.joints;
  py::dict d;
  d["limits"] = py::make_tuple(j.limit_min, j.limit_max);
  d["max_rate"] = j.max_rate;
  d["max_accel"] = j.max_accel;
  d["max_torque"] = optional(j.max_torque);
  py::dict servo;
  servo["mode"] = toString(j.servo.mode);
  servo["kp"] = optional(j.servo.kp);
  servo["kd"] = optional(j.servo.kd);
  d["servo"] = servo;
  return d;
}

py::dict initial(const DockingProblem& p) {
  py::dict d;
  d["joints"] = vec(p.initial.joints);
  d["base_attitude"] = p.initial.base_attitude;
  return d;
}

py::dict target(const DockingProblem& p) {
  const TargetSpec& t = p.target;
  py::dict d;
  d["position"] = point(t.position);
  d["velocity"] = point(t.velocity);
  d["docking_axis"] = optional(t.docking_axis);
  d["axis_tolerance"] = t.axis_tolerance;
  d["capture_speed_min"] = t.capture_speed_min;
  d["capture_speed_max"] = t.capture_speed_max;
  d["max_tangential_speed"] = t.max_tangential_speed;
  d["mass"] = t.mass;
  return d;
}

py::dict control(const DockingProblem& p) {
  const ControlSpec& c = p.control;
  py::dict d;
  d["sampling_time"] = c.sampling_time;
  d["speed"] = c.speed;
  d["capture_tolerance"] = c.capture_tolerance;
  d["time_limit"] = c.time_limit;
  d["noise_std"] = c.noise.std;
  d["noise_seed"] = c.noise.seed;
  d["encoder_bias"] = vec(c.encoder_bias);
  d["sampling_jitter"] = c.sampling_jitter.half_width;
  return d;
}

py::list obstacles(const DockingProblem& p) {
  py::list l;
  for (const Obstacle& o : p.obstacles) {
    py::dict d;
    if (o.kind == Obstacle::Kind::Circle) {
      d["kind"] = "circle";
      d["center"] = point(o.circle.center);
      d["radius"] = o.circle.radius;
    } else {
      d["kind"] = "polygon";
      py::list v;
      for (const Vec2& q : o.polygon.vertices) v.append(point(q));
      d["vertices"] = v;
    }
    l.append(d);
  }
  return l;
}

py::dict planning(const DockingProblem& p) {
  py::dict d;
  d["objective"] = toString(p.planning.objective);
  d["time_limit"] = p.planning.time_limit;
  d["clearance"] = p.planning.clearance;
  return d;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ProblemError(path, path, "cannot read the problem file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

void bindProblem(py::module_& m) {
  py::class_<Problem>(m, "Problem", "A validated docking problem (docs/file-formats.md, problem files).")
      .def_property_readonly("name", [](const Problem& p) { return p.problem.name; })
      .def_property_readonly("source", [](const Problem& p) { return p.problem.source; })
      .def_property_readonly("n_links", [](const Problem& p) { return p.problem.chain.numLinks(); })
      .def_property_readonly("links", [](const Problem& p) { return links(p.problem); },
                             "The links, end A first: dicts of length [m], mass [kg], inertia [kg m^2], com_from_a, radius [m].")
      .def_property_readonly("joints", [](const Problem& p) { return joints(p.problem); }, "Joint limits [rad], rates, servo.")
      .def_property_readonly("initial", [](const Problem& p) { return initial(p.problem); }, "Initial joint angles [rad].")
      .def_property_readonly("target", [](const Problem& p) { return target(p.problem); }, "The docking target (SI, radians).")
      .def_property_readonly("control", [](const Problem& p) { return control(p.problem); }, "Sampled-data control settings.")
      .def_property_readonly("obstacles", [](const Problem& p) { return obstacles(p.problem); })
      .def_property_readonly("planning", [](const Problem& p) { return planning(p.problem); })
      .def("to_yaml", [](const Problem& p) { return p.yaml; }, "The YAML text the problem was read from.")
      .def("__repr__", [](const Problem& p) {
        return "<symdock.Problem '" + p.problem.name + "', " + std::to_string(p.problem.chain.numLinks()) + " links>";
      });

  m.def("load_problem", [](const std::string& path) {
    Problem p;
    p.problem = loadProblem(path);  // the CLI's checks and messages
    p.yaml = readFile(path);
    return p;
  }, py::arg("path"), "Reads and validates a problem file; raises symdock.ProblemError naming the field.");
  m.def("problem_from_yaml", [](const std::string& text, const std::string& source) {
    Problem p;
    p.yaml = text;
    p.problem = parseProblem(text, source);
    return p;
  }, py::arg("text"), py::arg("source") = "<yaml>", "Parses and validates problem YAML text.");
}

}  // namespace symdock::python
