#include "handoff/limits.hpp"

#include "problems/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace symdock {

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

}  // namespace symdock
