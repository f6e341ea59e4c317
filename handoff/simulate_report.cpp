#include "handoff/simulate_report.hpp"

#include "handoff/svg.hpp"

#include "dynamics/problem_setup.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace symdock {

std::vector<TraceColumn> simulateTraceColumns(const DockingResult& r) {
  const DockingTrace& tr = r.trace;
  const Eigen::Index nj = tr.theta.empty() ? 0 : tr.theta.front().size();
  std::vector<TraceColumn> c;
  const auto add = [&](std::string name, std::string unit, const char* format, auto value) {
    std::vector<double> v(tr.size());
    for (std::size_t i = 0; i < tr.size(); ++i) v[i] = value(i);
    c.push_back({std::move(name), std::move(unit), format, std::move(v)});
  };
  constexpr const char* g12 = "{:.12g}";
  add("t", "s", "{:.10g}", [&](std::size_t i) { return tr.t[i]; });
  for (Eigen::Index j = 0; j < nj; ++j) {
    add(fmt::format("theta_{}", j + 1), "rad", g12, [&](std::size_t i) { return tr.theta[i](j); });
  }
  add("psi_1", "rad", g12, [&](std::size_t i) { return tr.psi[i](0); });
  add("end_a_x", "m", g12, [&](std::size_t i) { return tr.end_a[i].x(); });
  add("end_a_y", "m", g12, [&](std::size_t i) { return tr.end_a[i].y(); });
  add("end_b_x", "m", g12, [&](std::size_t i) { return tr.end_b[i].x(); });
  add("end_b_y", "m", g12, [&](std::size_t i) { return tr.end_b[i].y(); });
  add("v_a_x", "m/s", g12, [&](std::size_t i) { return tr.v_a[i].x(); });
  add("v_a_y", "m/s", g12, [&](std::size_t i) { return tr.v_a[i].y(); });
  for (Eigen::Index j = 0; j < nj; ++j) {
    add(fmt::format("cmd_{}", j + 1), "rad/s", g12, [&](std::size_t i) { return tr.command[i](j); });
  }
  add("L", "kg m^2/s", "{:.6e}", [&](std::size_t i) { return tr.L[i]; });
  add("p_x", "kg m/s", "{:.6e}", [&](std::size_t i) { return tr.p[i].x(); });
  add("p_y", "kg m/s", "{:.6e}", [&](std::size_t i) { return tr.p[i].y(); });
  add("T", "J", g12, [&](std::size_t i) { return tr.T[i]; });
  add("W", "J", g12, [&](std::size_t i) { return tr.W[i]; });
  add("target_x", "m", g12, [&](std::size_t i) { return tr.target[i].x(); });
  add("target_y", "m", g12, [&](std::size_t i) { return tr.target[i].y(); });
  return c;
}

std::string simulateTraceCsv(const DockingResult& r) {
  const std::vector<TraceColumn> columns = simulateTraceColumns(r);
  std::string s;
  for (const TraceColumn& c : columns) s += fmt::format("{}{} [{}]", s.empty() ? "" : ",", c.name, c.unit);
  s += '\n';
  for (std::size_t i = 0; i < r.trace.size(); ++i) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      if (k > 0) s += ',';
      s += fmt::format(fmt::runtime(columns[k].format), columns[k].values[i]);
    }
    s += '\n';
  }
  return s;
}

std::string simulateTraceSvg(const DockingProblem& problem, const std::string& label, const DockingResult& r) {
  const DockingTrace& tr = r.trace;
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  SvgPlot plot(900, 640, /*equal_aspect=*/true);
  plot.setTitle(fmt::format("{}: {} ({} drive), {} at t = {:.2f} s", problem.name, label, toString(r.drive),
                            toString(r.status), r.time));
  plot.setXLabel("X [m] (inertial, reference frame at t = 0)");
  plot.setYLabel("Y [m]");
  // The docking ellipse of the symmetric model (docs/physics.md §5) in the reference frame measured at t = 0.
  const Mat2 R0 = rotation(tr.frame_angle.front());
  Points2 ellipse = ellipsePolygon(innerEllipse(model), 360);
  for (Eigen::Index i = 0; i < ellipse.cols(); ++i) ellipse.col(i) = R0 * ellipse.col(i);
  // Data range with head room above for the legend.
  BoundingBox box;
  box.add(ellipse);
  for (std::size_t i = 0; i < tr.size(); ++i) {
    box.add(tr.points[i]);
    box.add(tr.target[i]);
  }
  box.applyWithLegendRoom(plot);
  plot.polygon(ellipse, Style{"#2a8a3e", 1.2, "none", 1.0, "7,4", 0.9}, "docking ellipse at t = 0 (Eq. 40 corr.)");
  // Snapshots every few seconds (at most ~8).
  const double t_end = tr.t.back();
  const double every = std::max(1.0, std::ceil(t_end / 8.0));
  bool first = true;
  double next = every;
  for (std::size_t i = 1; i + 1 < tr.size(); ++i) {
    if (tr.t[i] + 1e-9 < next) continue;
    plot.polyline(tr.points[i], Style{"#7f8c8d", 1.2, "none", 1.0, "", 0.55},
                  first ? fmt::format("structure every {:g} s", every) : "");
    first = false;
    next += every;
  }
  plot.polyline(toPoints(tr.end_b), Style{"#95a5a6", 1.0, "none", 1.0, "3,3", 1.0}, "end B path");
  plot.polyline(toPoints(tr.end_a), Style{"#e67e22", 2.0, "none", 1.0, "", 1.0}, "end A path");
  plot.polyline(tr.points.front(), Style{"#333333", 3.0, "none", 1.0, "", 1.0}, "initial posture");
  plot.polyline(tr.points.back(), Style{"#1f5fa8", 3.0, "none", 1.0, "", 1.0}, "final posture");
  for (const Points2* P : {&tr.points.front(), &tr.points.back()}) {
    for (Eigen::Index i = 1; i + 1 < P->cols(); ++i) plot.marker(P->col(i), "dot", 5, Style{"#333333", 1.0, "white", 1.0, "", 1.0});
  }
  plot.marker(tr.end_a.front(), "dot", 8, Style{"#e67e22", 1.5, "#e67e22", 1.0, "", 1.0}, "end A (docking end)");
  plot.marker(Vec2::Zero(), "cross", 8, Style{"#555555", 1.2, "none", 1.0, "", 1.0}, "system CoM");
  const bool moving = (tr.target.back() - tr.target.front()).norm() > 1e-12;
  if (moving) plot.polyline(toPoints(tr.target), Style{"#8e44ad", 1.2, "none", 1.0, "5,3", 1.0}, "target path");
  plot.marker(tr.target.back(), "diamond", 12, Style{"#8e44ad", 2.0, "none", 1.0, "", 1.0}, "target");
  return plot.render();
}

std::string simulateSpeedSvg(const DockingProblem& problem, const std::string& label, const DockingResult& r) {
  const DockingTrace& tr = r.trace;
  const double Ve = problem.control.speed;
  SvgPlot plot(900, 440, /*equal_aspect=*/false);
  plot.setTitle(fmt::format("{}: end A speed, {} ({} drive)", problem.name, label, toString(r.drive)));
  plot.setXLabel("t [s]");
  plot.setYLabel("speed [m/s]");
  Points2 inst(2, static_cast<Eigen::Index>(tr.size()));
  double vmax = Ve;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    inst.col(static_cast<Eigen::Index>(i)) = Vec2(tr.t[i], tr.v_a[i].norm());
    vmax = std::max(vmax, tr.v_a[i].norm());
  }
  plot.setRange(0.0, std::max(tr.t.back(), 1e-3), 0.0, 1.5 * vmax);  // head room for the legend
  Points2 ve(2, 2);
  ve << 0.0, std::max(tr.t.back(), 1e-3), Ve, Ve;
  plot.polyline(ve, Style{"#2a8a3e", 1.5, "none", 1.0, "7,4", 1.0}, "expected speed V_e");
  plot.polyline(inst, Style{"#95a5a6", 1.2, "none", 1.0, "", 1.0}, "instantaneous |v_A|");
  // Sampled (measured) speed |P_A(k+1) - P_A(k)| / dT at the middle of each held step (paper Fig. 6b).
  const auto& log = r.sample_log;
  if (log.size() >= 2) {
    Points2 sampled(2, static_cast<Eigen::Index>(log.size() - 1));
    Eigen::Index m = 0;
    for (std::size_t k = 0; k + 1 < log.size(); ++k) {
      if (log[k].hold <= 0.0) continue;
      sampled.col(m++) = Vec2(log[k].t + 0.5 * log[k].hold, (log[k + 1].end_a - log[k].end_a).norm() / log[k].hold);
    }
    sampled.conservativeResize(2, m);
    if (m > 0) {
      plot.polyline(sampled, Style{"#e67e22", 2.0, "none", 1.0, "", 1.0}, "sampled speed |dP_A| / dT");
      for (Eigen::Index i = 0; i < m; ++i) plot.marker(sampled.col(i), "dot", 5, Style{"#e67e22", 1.0, "#e67e22", 1.0, "", 1.0});
    }
  }
  return plot.render();
}

Json simulateJson(const DockingProblem& problem, const std::string& label, const DockingResult& r) {
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const Vec2 target_now = problem.target.position + problem.target.velocity * r.time;
  Json j;
  j["problem"] = textJson(problem.name);
  j["status"] = toString(r.status);
  j["controller"] = label;
  j["drive"] = toString(r.drive);
  j["time"] = roundSig(r.time);
  j["final_error"] = roundSig(r.final_error);
  j["samples"] = r.samples;
  if (r.speed_ratio.count > 0) {
    j["speed_ratio"] = {{"mean", roundSig(r.speed_ratio.mean)},
                        {"min", roundSig(r.speed_ratio.min)},
                        {"max", roundSig(r.speed_ratio.max)},
                        {"count", r.speed_ratio.count}};
  } else {
    j["speed_ratio"] = {{"mean", nullptr}, {"min", nullptr}, {"max", nullptr}, {"count", 0}};
  }
  j["frame_rotation_deg"] = roundSig(r.frame_rotation * kRadToDeg);
  j["initial_end_a"] = pointJson(r.initial_end_a);
  j["final_end_a"] = pointJson(r.final_end_a);
  j["final_joints_deg"] = vecJson(r.final_joints, kRadToDeg);
  j["final_base_attitude"] = roundSig(r.final_base_attitude);
  j["max_angular_momentum"] = roundSig(r.max_angular_momentum);
  j["max_linear_momentum"] = roundSig(r.max_linear_momentum);
  j["energy_error"] = r.energy_error ? Json(roundSig(*r.energy_error)) : Json(nullptr);
  j["target"] = {{"position", pointJson(problem.target.position)},
                 {"velocity", pointJson(problem.target.velocity)},
                 {"final_position", pointJson(target_now)},
                 {"D", roundSig(dockingMeasure(model, problem.target.position))},
                 {"inside_workspace", insideWorkspace(model, problem.target.position)}};
  j["rate_limited_samples"] = r.rate_limited_samples;
  j["joint_limit_excursion_deg"] = roundSig(jointLimitExcursion(problem, r.trace.theta) * kRadToDeg);
  if (r.controller) {
    j["min_sigma"] = roundSig(r.min_sigma);
    j["singular_threshold"] = roundSig(r.singular_threshold);
  } else {
    j["min_sigma"] = nullptr;
    j["singular_threshold"] = nullptr;
  }
  j["message"] = textJson(r.message);
  return j;
}

std::vector<std::pair<std::string, std::string>> renderSimulateDirectory(const DockingProblem& problem,
                                                                         const std::string& controller,
                                                                         const DockingResult& result) {
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back(kSimulateSummaryFile, simulateJson(problem, controller, result).dump(2) + "\n");
  files.emplace_back("trace.csv", simulateTraceCsv(result));
  files.emplace_back("trace.svg", simulateTraceSvg(problem, controller, result));
  files.emplace_back("speed.svg", simulateSpeedSvg(problem, controller, result));
  return files;
}

OutputSet simulateDirectoryOutput(const std::filesystem::path& dir) {
  return OutputSet::directory(dir.string(), kSimulateSummaryFile);
}

void saveSimulateDirectory(OutputSet& out, const DockingProblem& problem, const std::string& controller,
                           const DockingResult& result) {
  for (auto& [name, content] : renderSimulateDirectory(problem, controller, result)) out.add(name, std::move(content));
  out.commit();
}

void saveSimulateDirectory(const std::filesystem::path& dir, const DockingProblem& problem, const std::string& controller,
                           const DockingResult& result) {
  OutputSet out = simulateDirectoryOutput(dir);
  saveSimulateDirectory(out, problem, controller, result);
}

}  // namespace symdock
