#include "handoff/json_numbers.hpp"

#include "problems/errors.hpp"

#include <cmath>

namespace symdock {

double roundSig(double v, int digits) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  const double mag = std::pow(10.0, digits - 1 - static_cast<int>(std::floor(std::log10(std::abs(v)))));
  return std::round(v * mag) / mag;
}

Json numOrNull(double v) { return std::isfinite(v) ? Json(roundSig(v)) : Json(nullptr); }

Json vecJson(const VecX& v, double scale) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(roundSig(scale * v(i)));
  return a;
}

Json pointJson(const Vec2& p) { return Json::array({roundSig(p.x()), roundSig(p.y())}); }

Json textJson(std::string_view text) { return Json(printable(text)); }

}  // namespace symdock
