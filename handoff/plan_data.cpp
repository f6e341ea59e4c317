#include "handoff/plan_data.hpp"

#include "handoff/checksum.hpp"
#include "planner/robust_certificate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace symdock {

namespace fs = std::filesystem;

namespace {

Json matJson(const MatX& m) {  // K knots as rows: [[x_1..x_N] per knot]
  Json a = Json::array();
  for (Eigen::Index k = 0; k < m.cols(); ++k) {
    Json row = Json::array();
    for (Eigen::Index i = 0; i < m.rows(); ++i) row.push_back(m(i, k));
    a.push_back(row);
  }
  return a;
}

[[noreturn]] void bad(const std::string& file, const std::string& field, const std::string& why) {
  throw Error(kExitProblem, fmt::format("{}: {}: {}", file, field, why));
}

std::vector<double> numbers(const std::string& file, const Json& j, const std::string& field) {
  if (!j.is_array()) bad(file, field, "must be an array of numbers");
  std::vector<double> v;
  for (const Json& x : j) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) bad(file, field, "must be an array of finite numbers");
    v.push_back(x.get<double>());
  }
  return v;
}

MatX knotMatrix(const std::string& file, const Json& j, const std::string& field, int K) {
  if (!j.is_array() || static_cast<int>(j.size()) != K) bad(file, field, fmt::format("must hold {} knots", K));
  MatX m;
  for (int k = 0; k < K; ++k) {
    const std::vector<double> col = numbers(file, j[k], fmt::format("{}[{}]", field, k));
    if (k == 0) m.resize(static_cast<Eigen::Index>(col.size()), K);
    if (col.empty() || static_cast<Eigen::Index>(col.size()) != m.rows()) bad(file, field, "knots of different sizes");
    for (std::size_t i = 0; i < col.size(); ++i) m(static_cast<Eigen::Index>(i), k) = col[i];
  }
  return m;
}

PlanData planDataOf(const Json& j, const std::string& file);  // below parsePlanData

}  // namespace

ValidationOptions onboardOptions(const PlanData& data) {
  ValidationOptions vo;
  if (data.feedback_speed) vo.feedback_speed = *data.feedback_speed;
  if (data.extra_time) vo.extra_time = *data.extra_time;
  return vo;
}

std::string planDataJson(const PlanData& d) {
  const Trajectory& tr = d.trajectory;
  Json j;
  j["schema"] = kPlanDataSchema;
  j["version"] = kPlanDataVersion;
  j["symdock_version"] = kSymdockVersion;
  j["problem"] = {{"name", textJson(d.problem_name)}, {"file", kPlanProblemFile}, {"sha256", d.problem_sha256}};
  j["objective"] = d.objective;
  j["planner"] = d.planner;
  j["seed"] = d.seed;
  j["nodes"] = d.nodes;
  j["drive"] = d.drive;
  j["target_override"] = d.target_override ? Json{d.target_override->x(), d.target_override->y()} : Json(nullptr);
  j["interpolation"] = toString(tr.interpolation());
  if (d.retime_factor) j["retime_factor"] = *d.retime_factor;
  Json knots;
  knots["t"] = std::vector<double>(tr.times().data(), tr.times().data() + tr.times().size());
  knots["q"] = matJson(tr.knotPositions());
  knots["qdot"] = matJson(tr.knotVelocities());
  knots["u"] = matJson(tr.knotAccelerations());
  j["knots"] = knots;
  j["validation"] = d.validation;
  if (!d.robust.is_null()) j["robust"] = d.robust;
  if (d.feedback_speed) j["feedback_speed"] = *d.feedback_speed;
  if (d.extra_time) j["extra_time"] = *d.extra_time;
  Json trace;
  trace["t"] = d.trace_t;
  std::vector<double> x, y;
  for (const Vec2& p : d.trace_end_a) {
    x.push_back(p.x());
    y.push_back(p.y());
  }
  trace["end_a_x"] = x;
  trace["end_a_y"] = y;
  trace["base_attitude"] = d.trace_base_attitude;
  j["validation_trace"] = trace;
  return j.dump() + "\n";  // compact: full-precision doubles
}

PlanData readPlanData(const fs::path& dir) {
  const fs::path file = dir / kPlanDataFile;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UsageError(fmt::format("{}: not a directory (a `symdock plan --out` directory)", dir.string()));
  if (!fs::exists(file, ec)) {
    throw UsageError(fmt::format("{}: no {} (not written by `symdock plan --out` of this version)", dir.string(), kPlanDataFile));
  }
  return parsePlanData(readBytes(file, kExitProblem), file.string());
}

PlanData parsePlanData(const std::string& text, const std::string& file) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    bad(file, "(file)", fmt::format("not JSON: {}", e.what()));
  }
  try {
    return planDataOf(j, file);
  } catch (const Json::exception& e) {  // a field of an unexpected JSON type
    bad(file, "(fields)", e.what());
  }
}

namespace {

PlanData planDataOf(const Json& j, const std::string& file) {
  if (!j.is_object() || !j.contains("schema") || j["schema"] != kPlanDataSchema) bad(file, "schema", fmt::format("must be \"{}\"", kPlanDataSchema));
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != kPlanDataVersion) {
    bad(file, "version", fmt::format("must be {} (this symdock reads only version {}; re-run `symdock plan --out`)",
                                     kPlanDataVersion, kPlanDataVersion));
  }
  PlanData d;
  try {
    d.problem_name = j.at("problem").at("name").get<std::string>();
    d.problem_sha256 = j.at("problem").at("sha256").get<std::string>();
    d.objective = j.at("objective").get<std::string>();
    d.planner = j.at("planner").get<std::string>();
    d.drive = j.at("drive").get<std::string>();
    d.seed = j.at("seed").get<std::uint64_t>();
    d.nodes = j.at("nodes").get<int>();
    d.validation = j.at("validation");
    if (j.contains("feedback_speed")) {
      const Json& fs = j["feedback_speed"];
      if (!fs.is_number() || !(fs.get<double>() > 0.0 && fs.get<double>() <= plausible::kMaxSpeed)) {
        bad(file, "feedback_speed", "must be a number in (0, 10] m/s");
      }
      d.feedback_speed = fs.get<double>();
    }
    if (j.contains("extra_time")) {
      const Json& et = j["extra_time"];
      if (!et.is_number() || !(et.get<double>() >= 0.0 && et.get<double>() <= kMaxRobustExtraTime)) {
        bad(file, "extra_time", fmt::format("must be a number in [0, {:g}] s", kMaxRobustExtraTime));
      }
      d.extra_time = et.get<double>();
    }
    if (j.contains("robust") && !j["robust"].is_null()) {
      const Json& rb = j["robust"];
      d.robust = rb;
      if (sha256Hex(rb.at("dispersions").dump()) != rb.at("dispersions_sha256").get<std::string>()) {
        bad(file, "robust.dispersions_sha256", "is not the SHA-256 of robust.dispersions (the certificate was changed)");
      }
      if (rb.at("first_run").get<std::size_t>() < rb.at("sizing_runs").get<std::size_t>() ||
          rb.at("docked_runs").get<std::size_t>() > rb.at("runs").get<std::size_t>()) {
        bad(file, "robust", "its runs must follow its sizing runs and docked_runs be at most runs");
      }
    }
    if (j.contains("retime_factor")) {
      const Json& rf = j["retime_factor"];
      if (!rf.is_number() || !(rf.get<double>() >= 1.0) || !std::isfinite(rf.get<double>())) {
        bad(file, "retime_factor", "must be a finite number >= 1");
      }
      d.retime_factor = rf.get<double>();
    }
    const Json& to = j.at("target_override");
    if (!to.is_null()) d.target_override = Vec2(to.at(0).get<double>(), to.at(1).get<double>());
    if (j.at("interpolation").get<std::string>() != toString(Interpolation::CubicHermite)) {
      bad(file, "interpolation", fmt::format("must be \"{}\"", toString(Interpolation::CubicHermite)));
    }
  } catch (const Json::exception& e) {
    bad(file, "(fields)", e.what());
  }
  if (!j.contains("knots") || !j["knots"].is_object()) bad(file, "knots", "missing");
  const Json& k = j["knots"];
  const std::vector<double> t = numbers(file, k.value("t", Json()), "knots.t");
  const int K = static_cast<int>(t.size());
  if (K < 2) bad(file, "knots.t", "needs at least 2 knots");
  const MatX q = knotMatrix(file, k.value("q", Json()), "knots.q", K);
  const MatX qd = knotMatrix(file, k.value("qdot", Json()), "knots.qdot", K);
  const MatX u = knotMatrix(file, k.value("u", Json()), "knots.u", K);
  if (qd.rows() != q.rows() || u.rows() != q.rows()) bad(file, "knots", "q, qdot and u of different sizes");
  try {
    d.trajectory = Trajectory(Eigen::Map<const VecX>(t.data(), K), q, qd, u, Interpolation::CubicHermite);
  } catch (const std::invalid_argument& e) {
    bad(file, "knots", e.what());
  }
  if (!j.contains("validation_trace") || !j["validation_trace"].is_object()) bad(file, "validation_trace", "missing");
  const Json& tr = j["validation_trace"];
  d.trace_t = numbers(file, tr.value("t", Json()), "validation_trace.t");
  const std::vector<double> x = numbers(file, tr.value("end_a_x", Json()), "validation_trace.end_a_x");
  const std::vector<double> y = numbers(file, tr.value("end_a_y", Json()), "validation_trace.end_a_y");
  d.trace_base_attitude = numbers(file, tr.value("base_attitude", Json()), "validation_trace.base_attitude");
  const std::size_t m = d.trace_t.size();
  if (m < 2 || x.size() != m || y.size() != m || d.trace_base_attitude.size() != m) {
    bad(file, "validation_trace", "t, end_a_x, end_a_y and base_attitude must have the same size >= 2");
  }
  if (!std::is_sorted(d.trace_t.begin(), d.trace_t.end()) || d.trace_t.front() > 0.0 ||
      d.trace_t.back() < d.trajectory.duration()) {
    bad(file, "validation_trace.t", "must be non-decreasing and cover [0, T]");
  }
  for (std::size_t i = 0; i < m; ++i) d.trace_end_a.emplace_back(x[i], y[i]);
  return d;
}

}  // namespace

DockingProblem readPlanProblem(const fs::path& dir, const PlanData& data, std::string* bytes_out) {
  const fs::path file = dir / kPlanProblemFile;
  std::string bytes = readBytes(file, kExitProblem);
  const std::string sha = sha256Hex(bytes);
  if (sha != data.problem_sha256) {
    throw Error(kExitProblem, fmt::format("{}: SHA-256 {} is not the planned problem's {} (the file was changed after "
                                          "`symdock plan`)", file.string(), sha, data.problem_sha256));
  }
  DockingProblem problem = parseProblem(bytes, file.string());
  if (data.target_override) problem.target.position = *data.target_override;
  if (bytes_out) *bytes_out = std::move(bytes);
  return problem;
}

}  // namespace symdock
