#include "campaign/statistics.hpp"

#include <boost/math/distributions/normal.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace symdock {

double quantile(std::vector<double> values, double p) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const double h = (static_cast<double>(values.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

double maxFinite(const std::vector<double>& values) {
  double m = std::nan("");
  for (double v : values) {
    if (std::isfinite(v) && !(m >= v)) m = v;
  }
  return m;
}

Interval wilsonInterval(std::size_t k, std::size_t n, double confidence) {
  if (k > n) throw std::invalid_argument(fmt::format("wilsonInterval: k = {} successes of n = {} trials", k, n));
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument(fmt::format("wilsonInterval: confidence must be in (0, 1), got {}", confidence));
  }
  if (n == 0) return {};
  const double z = boost::math::quantile(boost::math::normal_distribution<double>(), 0.5 + 0.5 * confidence);
  const double nn = static_cast<double>(n), phat = static_cast<double>(k) / nn, z2 = z * z;
  const double centre = (phat + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half = z / (1.0 + z2 / nn) * std::sqrt(phat * (1.0 - phat) / nn + z2 / (4.0 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}


}  // namespace symdock
