#include "export_table.hpp"

#include "dynamics/symmetric_dynamics.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/collocation.hpp"

#include <boost/crc.hpp>
#include <fmt/format.h>
#include <openssl/evp.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

namespace symdock::cli {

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

[[noreturn]] void bad(const fs::path& file, const std::string& field, const std::string& why) {
  throw Error(kExitProblem, fmt::format("{}: {}: {}", file.string(), field, why));
}

std::vector<double> numbers(const fs::path& file, const Json& j, const std::string& field) {
  if (!j.is_array()) bad(file, field, "must be an array of numbers");
  std::vector<double> v;
  for (const Json& x : j) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) bad(file, field, "must be an array of finite numbers");
    v.push_back(x.get<double>());
  }
  return v;
}

MatX knotMatrix(const fs::path& file, const Json& j, const std::string& field, int K) {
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

/// Linear interpolation in a trace with possibly repeated times: value and slope at t.
struct TraceInterp {
  const std::vector<double>& t;
  std::size_t segment(double x) const {  // index i with t[i] <= x < t[i+1], t[i+1] > t[i]
    auto it = std::upper_bound(t.begin(), t.end(), x);
    std::size_t i = it == t.begin() ? 0 : static_cast<std::size_t>(it - t.begin()) - 1;
    if (i + 1 >= t.size()) i = t.size() - 2;
    while (i > 0 && t[i + 1] <= t[i]) --i;  // a repeated time at the end: the segment before it
    return i;
  }
  template <typename V>
  V value(const std::vector<V>& v, double x, V* slope) const {
    const std::size_t i = segment(x);
    const double h = t[i + 1] - t[i];
    if (!(h > 0.0)) {
      if (slope) *slope = v[i] * 0.0;
      return v[i];
    }
    const double s = std::clamp((x - t[i]) / h, 0.0, 1.0);
    if (slope) *slope = (v[i + 1] - v[i]) / h;
    return v[i] + (v[i + 1] - v[i]) * s;
  }
};

}  // namespace

std::string planDataJson(const PlanData& d) {
  const Trajectory& tr = d.trajectory;
  Json j;
  j["schema"] = kPlanDataSchema;
  j["version"] = kPlanDataVersion;
  j["symdock_version"] = kSymdockVersion;
  j["problem"] = {{"name", d.problem_name}, {"file", kPlanProblemFile}, {"sha256", d.problem_sha256}};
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
  Json j;
  try {
    j = Json::parse(readBytes(file, kExitProblem));
  } catch (const Json::parse_error& e) {
    bad(file, "(file)", fmt::format("not JSON: {}", e.what()));
  }
  if (!j.is_object() || j.value("schema", "") != kPlanDataSchema) bad(file, "schema", fmt::format("must be \"{}\"", kPlanDataSchema));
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

std::string sha256Hex(const std::string& bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), md, &len, EVP_sha256(), nullptr) != 1) {
    throw InternalError("internal error: OpenSSL EVP_Digest(SHA-256) failed");
  }
  std::string hex;
  for (unsigned int i = 0; i < len; ++i) hex += fmt::format("{:02x}", md[i]);
  return hex;
}

std::uint32_t crc32(const std::string& bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

std::uint32_t crc32Doubles(const std::vector<double>& values) {
  boost::crc_32_type crc;
  unsigned char b[8];
  for (double v : values) {
    const auto u = std::bit_cast<std::uint64_t>(v);
    for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(u >> (8 * i));  // little-endian
    crc.process_bytes(b, 8);
  }
  return crc.checksum();
}

std::string crcHex(std::uint32_t crc) { return fmt::format("0x{:08x}", crc); }

std::string readBytes(const fs::path& path, ExitCode code) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(code, fmt::format("{}: cannot be read", path.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> jointNames(int joints) {
  std::vector<std::string> v;
  for (int j = 1; j <= joints; ++j) v.push_back(fmt::format("joint_{}", j));
  return v;
}

std::vector<Column> tableColumns(int J) {
  std::vector<Column> c{{"t", "s"}};
  for (int j = 1; j <= J; ++j) c.push_back({fmt::format("theta_{}", j), "rad"});
  for (int j = 1; j <= J; ++j) c.push_back({fmt::format("thetadot_{}", j), "rad/s"});
  for (int j = 1; j <= J; ++j) c.push_back({fmt::format("thetaddot_{}", j), "rad/s^2"});
  for (int j = 1; j <= J; ++j) c.push_back({fmt::format("tau_{}", j), "N m"});
  c.push_back({"end_a_x", "m"});
  c.push_back({"end_a_y", "m"});
  c.push_back({"base_attitude", "rad"});
  c.push_back({"base_rate", "rad/s"});
  return c;
}

PlanPeaks planPeaks(const DockingProblem& problem, const PlanData& d) {
  const TrajectoryPeaks p = d.trajectory.peaks();
  PlanPeaks out;
  out.rate = p.maxRate();
  out.accel = p.maxAccel();
  if (problem.joints.max_torque) {
    out.torque = peakTorque(SymmetricDynamics(makeSymmetricModel(problem.chain)), d.trajectory,
                            CollocationOptions{}.clearance_check_samples);
  }
  return out;
}

SampleTable sampleTable(const DockingProblem& problem, const PlanData& d, double rate) {
  const int n = problem.chain.numLinks();
  const int J = n - 1;
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const int N = model.N;
  if (d.trajectory.dimension() != N) {
    throw Error(kExitProblem, fmt::format("{}: the plan has {} symmetric joints, the problem {}", kPlanDataFile,
                                             d.trajectory.dimension(), N));
  }
  const SymmetricDynamics dyn(model);
  SymmetricDynamicsData dd(dyn);
  SampleTable tab;
  tab.joints = J;
  tab.columns = tableColumns(J);
  const double T = d.trajectory.duration();
  std::vector<double> ts;
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) / rate;
    if (!(t < T - 1e-9 / rate)) break;
    ts.push_back(t);
  }
  ts.push_back(T);
  VecX q(N), qd(N), qdd(N), tau(N), th(J), thd(J), thdd(J);
  // The flight's end A and psi_1 as the plan's own kinematics plus the flight's deviation from them
  // (tracking error, frame rotation, asymmetry), which varies slowly and is interpolated linearly in
  // the trace: end_a = p_A(q(t)) + e(t), psi_1 = c^T q(t) + pi + r(t) (phi_1 = c^T q, SPEC §2), so
  // base_rate = c^T qdot(t) + r'(t) is exact for the plan's part (0 at rest, not a trace slope).
  const TraceInterp interp{d.trace_t};
  std::vector<Vec2> e_res;
  std::vector<double> r_res;
  for (std::size_t i = 0; i < d.trace_t.size(); ++i) {
    d.trajectory.evaluate(std::min(d.trace_t[i], T), q, qd, qdd);
    e_res.push_back(d.trace_end_a[i] - endA(model, q));
    const double raw = d.trace_base_attitude[i] - model.c.dot(q);
    r_res.push_back(i == 0 ? raw : r_res.back() + std::remainder(raw - r_res.back(), 2.0 * std::numbers::pi));
  }
  for (const double t : ts) {
    const double tp = std::min(t, T);
    d.trajectory.evaluate(tp, q, qd, qdd);
    fullJoints(n, q, th);
    fullJoints(n, qd, thd);
    fullJoints(n, qdd, thdd);
    symmetricTorques(dyn, dd, q, qd, qdd, tau);
    tab.data.push_back(t);
    for (const VecX* v : {&th, &thd, &thdd}) {
      for (int j = 0; j < J; ++j) tab.data.push_back((*v)(j));
    }
    for (int j = 0; j < J; ++j) tab.data.push_back(dd.tau_full(j));
    const Vec2 a = endA(model, q) + interp.value(e_res, tp, static_cast<Vec2*>(nullptr));
    double r_rate = 0.0;
    // At T the left-hand slope (the flight before contact), elsewhere the right-hand one.
    interp.value(r_res, t == T ? std::nextafter(T, 0.0) : tp, &r_rate);
    const double base = model.c.dot(q) + interp.value(r_res, tp, static_cast<double*>(nullptr));
    const double base_rate = model.c.dot(qd) + r_rate;
    tab.data.push_back(a.x());
    tab.data.push_back(a.y());
    tab.data.push_back(base);
    tab.data.push_back(base_rate);
  }
  for (double v : tab.data) {
    if (!std::isfinite(v)) throw InternalError("internal error: a sample is not finite");
  }
  return tab;
}

Limits limitsOf(const DockingProblem& problem) {
  Limits l;
  l.position_min = problem.joints.limit_min;
  l.position_max = problem.joints.limit_max;
  l.rate = problem.joints.max_rate;
  l.accel = problem.joints.max_accel;
  l.torque = problem.joints.max_torque;
  return l;
}

Json limitsJson(const Limits& l) {
  return Json{{"position", {l.position_min, l.position_max}},
              {"rate", l.rate},
              {"acceleration", l.accel},
              {"torque", l.torque ? Json(*l.torque) : Json(nullptr)},
              {"relative_tolerance", kLimitTolerance}};
}

Limits limitsFromJson(const Json& j) {
  try {
    Limits l;
    l.position_min = j.at("position").at(0).get<double>();
    l.position_max = j.at("position").at(1).get<double>();
    l.rate = j.at("rate").get<double>();
    l.accel = j.at("acceleration").get<double>();
    if (!j.at("torque").is_null()) l.torque = j.at("torque").get<double>();
    return l;
  } catch (const Json::exception& e) {
    throw CorruptError(fmt::format("metadata.limits: malformed ({})", e.what()));
  }
}

std::optional<std::string> checkLimits(const SampleTable& tab, const Limits& l) {
  struct Worst {
    double excess = 0.0;
    int row = -1, joint = -1;
    double value = 0.0, limit = 0.0;
    const char* what = "";
    const char* unit = "";
  } worst;
  int count = 0;
  std::map<std::string, int> by_limit;
  auto check = [&](int row, int joint, double value, double limit, bool upper, const char* what, const char* unit) {
    const double excess = upper ? value - limit : limit - value;
    const double rel = excess / std::max(std::abs(limit), 1e-300);
    if (rel > kLimitTolerance) {
      ++count;
      ++by_limit[what];
      if (rel > worst.excess) worst = {rel, row, joint, value, limit, what, unit};
    }
  };
  for (int r = 0; r < tab.rows(); ++r) {
    for (int j = 0; j < tab.joints; ++j) {
      const double th = tab.at(r, tab.colTheta(j)), rate = tab.at(r, tab.colRate(j)), acc = tab.at(r, tab.colAccel(j));
      check(r, j, th, l.position_max, true, "position (max limit)", "rad");
      check(r, j, th, l.position_min, false, "position (min limit)", "rad");
      check(r, j, std::abs(rate), l.rate, true, "rate |thetadot| (max_rate)", "rad/s");
      check(r, j, std::abs(acc), l.accel, true, "acceleration |thetaddot| (max_accel)", "rad/s^2");
      if (l.torque) check(r, j, std::abs(tab.at(r, tab.colTorque(j))), *l.torque, true, "torque |tau| (max_torque)", "N m");
    }
  }
  if (count == 0) return std::nullopt;
  std::string counts;
  for (const auto& [what, k] : by_limit) counts += fmt::format("{}{} {}", counts.empty() ? "" : ", ", k, what);
  return fmt::format("joint_{} {} = {:.10g} {} at t = {:.6g} s is beyond the limit {:.10g} {} by {:.3g} relative "
                     "(tolerance {:g}; {} sample value(s) beyond limits: {})",
                     worst.joint + 1, worst.what, worst.value, worst.unit, tab.at(worst.row, 0), worst.limit, worst.unit,
                     worst.excess, kLimitTolerance, count, counts);
}

Json exportMetadata(const DockingProblem& problem, const PlanData& d, const SampleTable& tab, double rate,
                    const std::string& format, const std::string& created, const std::string& epoch) {
  Json m;
  m["schema"] = kExportSchema;
  m["schema_version"] = kExportVersion;
  m["format"] = format;
  m["symdock_version"] = kSymdockVersion;
  m["problem"] = {{"name", problem.name}, {"sha256", d.problem_sha256}};
  m["objective"] = d.objective;
  m["planner"] = d.planner;
  m["seed"] = d.seed;
  m["nodes"] = d.nodes;
  m["drive"] = d.drive;
  m["target"] = {problem.target.position.x(), problem.target.position.y()};
  m["duration"] = tab.at(tab.rows() - 1, 0);
  m["planned_duration"] = d.trajectory.duration();
  m["time_scale"] = d.retime_factor.value_or(1.0);  // the planner's retime factor: the export never retimes
  m["rate"] = rate;
  m["sample_period"] = 1.0 / rate;
  m["sample_count"] = tab.rows();
  m["joint_count"] = tab.joints;
  m["joint_names"] = jointNames(tab.joints);
  m["joint_convention"] = "theta_j = psi_j - psi_{j+1} (SPEC §1), joints from end A to end B; mirrored joints expanded";
  Json cols = Json::array(), units = Json::array();
  for (const Column& c : tab.columns) {
    cols.push_back(c.name);
    units.push_back(c.unit);
  }
  m["columns"] = cols;
  m["units"] = units;
  m["frames"] = {
      {"inertial", "SYMDOCK_INERTIAL: origin at the system CoM, axes along the reference frame at t = 0 (SPEC §2), Z the structure's normal"},
      {"end_a", "end A (docking end) of the true chain, inertial frame, from the validation flight"},
      {"base_attitude", "psi_1: absolute angle of link 1 (the end A link) about Z, inertial, from the validation flight"},
      {"torque_model", "inverse dynamics of the symmetric chain's true free-floating dynamics (SPEC §5)"}};
  m["limits"] = limitsJson(limitsOf(problem));
  m["validation"] = d.validation;
  m["created"] = created;
  m["epoch"] = epoch;
  m["crc32"] = crcHex(tab.crc());
  m["crc32_algorithm"] = "CRC-32/ISO-HDLC over the sample table as little-endian IEEE-754 float64, row-major";
  return m;
}

std::string utcNow() {
  const auto now = std::chrono::system_clock::now();
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count();
  const std::int64_t s = ns / 1000000000;
  const std::int64_t ms = (ns % 1000000000) / 1000000;
  return formatIso8601(s, ms * 1000000).substr(0, 23) + "Z";
}

std::optional<std::pair<std::int64_t, std::int64_t>> parseIso8601(const std::string& text) {
  int Y = 0, M = 0, D = 0, h = 0, m = 0, s = 0, used = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%n", &Y, &M, &D, &h, &m, &s, &used) != 6 || used != 19) {
    return std::nullopt;
  }
  if (Y < 1970 || Y > 9999 || M < 1 || M > 12 || D < 1 || D > 31 || h > 23 || m > 59 || s > 59) return std::nullopt;
  std::size_t i = 19;
  std::int64_t ns = 0;
  if (i < text.size() && text[i] == '.') {
    ++i;
    int digits = 0;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
      if (digits < 9) ns = ns * 10 + (text[i] - '0');
      ++digits;
      ++i;
    }
    if (digits == 0) return std::nullopt;
    for (int k = digits; k < 9; ++k) ns *= 10;
  }
  if (i < text.size() && text[i] == 'Z') ++i;
  if (i != text.size()) return std::nullopt;
  std::tm tm{};
  tm.tm_year = Y - 1900;
  tm.tm_mon = M - 1;
  tm.tm_mday = D;
  tm.tm_hour = h;
  tm.tm_min = m;
  tm.tm_sec = s;
  const std::time_t t = timegm(&tm);
  std::tm back{};
  gmtime_r(&t, &back);
  if (back.tm_mday != D || back.tm_mon != M - 1) return std::nullopt;  // 2026-02-31
  return std::make_pair(static_cast<std::int64_t>(t), ns);
}

std::string formatIso8601(std::int64_t seconds, std::int64_t nanoseconds) {
  seconds += nanoseconds / 1000000000;
  nanoseconds %= 1000000000;
  const std::time_t t = static_cast<std::time_t>(seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  return fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}.{:09d}", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                     tm.tm_hour, tm.tm_min, tm.tm_sec, nanoseconds);
}

}  // namespace symdock::cli
