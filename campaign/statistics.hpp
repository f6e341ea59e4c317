// symdock campaign — sample statistics of the campaign summaries.
#pragma once

#include <cstddef>
#include <vector>

namespace symdock {

/// The p-quantile (p in [0, 1], clamped) of the finite values of `values`, linear interpolation
/// between order statistics (Hyndman & Fan type 7, the default of R and NumPy): with the n finite
/// values sorted, x_(lo) + (h - lo) (x_(lo+1) - x_(lo)) at h = (n - 1) p, lo = floor(h).
/// NaN and +-inf are ignored; NaN when no finite value is left.
double quantile(std::vector<double> values, double p);

/// The largest finite value; NaN when there is none.
double maxFinite(const std::vector<double>& values);

/// A closed interval [low, high] of a proportion.
struct Interval {
  double low = 0.0, high = 1.0;
};

/// Wilson score interval of the binomial proportion k / n (k <= n) at the given confidence
/// (in (0, 1)): centre (p + z^2 / 2n) / (1 + z^2 / n), half width
/// z / (1 + z^2 / n) sqrt(p (1 - p) / n + z^2 / 4n^2), p = k / n, z the standard normal's
/// 1 - alpha / 2 quantile (alpha = 1 - confidence; Boost.Math), clipped to [0, 1]. n = 0: [0, 1].
/// Throws std::invalid_argument for k > n or a confidence outside (0, 1).
Interval wilsonInterval(std::size_t k, std::size_t n, double confidence = 0.95);

}  // namespace symdock
