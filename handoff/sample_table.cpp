#include "handoff/sample_table.hpp"

#include "dynamics/symmetric_dynamics.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/collocation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace symdock {

namespace {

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

SampleTable emptyTable(int joints) {
  SampleTable t;
  t.joints = joints;
  t.columns = tableColumns(joints);
  return t;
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
  // the trace: end_a = p_A(q(t)) + e(t), psi_1 = c^T q(t) + pi + r(t) (phi_1 = c^T q, docs/physics.md §3), so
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

}  // namespace symdock
