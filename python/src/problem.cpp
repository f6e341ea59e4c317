#include "bindings.hpp"

#include "convert.hpp"

#include <fstream>
#include <iterator>
#include <sstream>

namespace symdock::python {

namespace {

py::list vec(const VecX& v, double scale = 1.0) {
  py::list l;
  for (Eigen::Index i = 0; i < v.size(); ++i) l.append(scale * v(i));
  return l;
}
py::list point(const Vec2& p) { return vec(VecX(p)); }
py::object optional(const std::optional<double>& v, double scale = 1.0) {
  return v ? py::object(py::float_(scale * *v)) : py::object(py::none());
}

/// The problem's fields as nested dicts and lists, named as in the file and in the file's units
/// (docs/file-formats.md, "Problem files": _deg fields in degrees).
py::dict fields(const DockingProblem& p) {
  py::list links;
  for (const Link& k : p.chain.links) {
    py::dict d;
    d["length"] = k.length;
    d["mass"] = k.mass;
    d["inertia"] = k.inertia;
    d["com_from_a"] = k.com_from_a;
    d["radius"] = k.radius;
    links.append(d);
  }
  const JointSpec& j = p.joints;
  py::dict servo;
  servo["mode"] = toString(j.servo.mode);
  servo["kp"] = optional(j.servo.kp);
  servo["kd"] = optional(j.servo.kd);
  py::dict joints;
  joints["limits_deg"] = py::make_tuple(j.limit_min * kRadToDeg, j.limit_max * kRadToDeg);
  joints["max_rate"] = j.max_rate;
  joints["max_accel"] = j.max_accel;
  joints["max_torque"] = optional(j.max_torque);
  joints["servo"] = servo;
  py::dict structure;
  structure["links"] = links;
  structure["joints"] = joints;

  py::dict initial;
  initial["joints_deg"] = vec(p.initial.joints, kRadToDeg);
  initial["base_attitude_deg"] = p.initial.base_attitude * kRadToDeg;

  const TargetSpec& t = p.target;
  py::dict target;
  target["position"] = point(t.position);
  target["velocity"] = point(t.velocity);
  target["docking_axis_deg"] = optional(t.docking_axis, kRadToDeg);
  target["axis_tolerance_deg"] = t.axis_tolerance * kRadToDeg;
  target["capture_speed"] = py::make_tuple(t.capture_speed_min, t.capture_speed_max);
  target["max_tangential_speed"] = t.max_tangential_speed;
  target["mass"] = t.mass;

  const ControlSpec& c = p.control;
  py::dict noise, jitter, control;
  noise["std"] = c.noise.std;
  noise["seed"] = c.noise.seed;
  jitter["half_width"] = c.sampling_jitter.half_width;
  jitter["seed"] = c.sampling_jitter.seed;
  control["sampling_time"] = c.sampling_time;
  control["speed"] = c.speed;
  control["capture_tolerance"] = c.capture_tolerance;
  control["time_limit"] = c.time_limit;
  control["noise"] = noise;
  control["encoder_bias_deg"] = vec(c.encoder_bias, kRadToDeg);
  control["sampling_jitter"] = jitter;

  py::list obstacles;
  for (const Obstacle& o : p.obstacles) {
    py::dict d;
    if (o.kind == Obstacle::Kind::Circle) {
      py::dict circle;
      circle["center"] = point(o.circle.center);
      circle["radius"] = o.circle.radius;
      d["circle"] = circle;
    } else {
      py::list v;
      for (const Vec2& q : o.polygon.vertices) v.append(point(q));
      d["polygon"] = v;
    }
    obstacles.append(d);
  }

  py::dict planning;
  planning["objective"] = toString(p.planning.objective);
  planning["time_limit"] = p.planning.time_limit;
  planning["clearance"] = p.planning.clearance;

  py::dict all;
  all["name"] = p.name;
  all["structure"] = structure;
  all["initial"] = initial;
  all["target"] = target;
  all["control"] = control;
  all["obstacles"] = obstacles;
  all["planning"] = planning;
  return all;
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
      .def_property_readonly("source", [](const Problem& p) { return p.problem.source; }, "Where it was read from.")
      .def_property_readonly("n_links", [](const Problem& p) { return p.problem.chain.numLinks(); })
      .def("_fields", [](const Problem& p) { return fields(p.problem); },
           "The fields as nested dicts, named as in the file, in the file's units.")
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
  }, py::arg("text"), py::arg("source") = "<string>", "Parses and validates problem YAML text.");
}

}  // namespace symdock::python
