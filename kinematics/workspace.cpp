#include "kinematics/workspace.hpp"

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/tools/toms748_solve.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

namespace symdock {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Termination of TOMS 748 in u = ln(lambda): an absolute width in u, i.e. a relative one in
/// lambda (eps_tolerance is relative in u and never met when the root is u = 0, lambda = 1).
struct LogTolerance {
  double width;
  bool operator()(double a, double b) const {
    return std::abs(a - b) <= width * std::max(1.0, std::max(std::abs(a), std::abs(b)));
  }
};

/// M_i with the flat-top convention of the header (M_i <= kFlatTopM -> 0).
inline double effectiveM(const SymmetricModel& model, Eigen::Index i) {
  const double M = model.M(i);
  return M <= kFlatTopM ? 0.0 : M;
}

/// Sums that describe the top of the workspace (docs/physics.md §5, flat top).
struct TopSums {
  double w = 0.0;       ///< half-width of the flat top: sum_{M_i=0} l_i [m]
  double b = 0.0;       ///< height of the top: sum_{M_i>0} M_i l_i [m]
  double l_pos = 0.0;   ///< sum_{M_i>0} l_i = a - w [m]
  double inv_m = 0.0;   ///< sum_{M_i>0} l_i / M_i [m]
  double s2 = 0.0;      ///< sum_{M_i>0} l_i M_i^2 [m]
};

TopSums topSums(const SymmetricModel& model) {
  TopSums t;
  for (Eigen::Index i = 0; i < model.N; ++i) {
    const double M = effectiveM(model, i), l = model.l(i);
    if (M == 0.0) {
      t.w += l;
    } else {
      t.b += l * M;
      t.l_pos += l;
      t.inv_m += l / M;
      t.s2 += l * M * M;
    }
  }
  return t;
}

/// a - (X(lambda) - l*) = sum_{M_i>0} l_i M_i^2 / (r_i (r_i + lambda)) for lambda > 0 (no cancellation).
double tipGap(const SymmetricModel& model, double lambda) {
  double g = 0.0;
  for (Eigen::Index i = 0; i < model.N; ++i) {
    const double M = effectiveM(model, i);
    if (M == 0.0) continue;
    const double r = std::sqrt(M * M + lambda * lambda);
    g += model.l(i) * M * M / (r * (r + lambda));
  }
  return g;
}

/// Y(lambda) of Eq. 25 (dimensional), lambda >= 0.
double heightAt(const SymmetricModel& model, double lambda) {
  double y = 0.0;
  for (Eigen::Index i = 0; i < model.N; ++i) {
    const double M = effectiveM(model, i);
    if (M == 0.0) continue;
    y += model.l(i) * M * (M / std::sqrt(M * M + lambda * lambda));
  }
  return y;
}

}  // namespace

Vec2 boundaryPoint(const SymmetricModel& model, double lambda) {
  if (std::isnan(lambda)) throw std::invalid_argument("boundaryPoint: lambda is NaN");
  double X = model.l_star, Y = 0.0;
  for (Eigen::Index i = 0; i < model.N; ++i) {  // Eqs. 23-25: phi_i = atan2(M_i, lambda)
    const double M = effectiveM(model, i), l = model.l(i);
    double c = 1.0, s = 0.0;
    if (std::isinf(lambda)) {
      c = lambda > 0.0 ? 1.0 : -1.0;
    } else {
      const double r = std::hypot(M, lambda);
      if (r > 0.0) {  // r == 0 (M_i = 0, lambda = 0): the limit lambda -> 0+, phi_i = 0
        c = lambda / r;
        s = M / r;
      }
    }
    X += l * c;
    Y += l * M * s;
  }
  return {X, Y};
}

Vec2 boundaryPointNormalised(const SymmetricModel& model, double lambda) {
  return boundaryPoint(model, lambda) * (2.0 / model.total_length);
}

double boundaryHeight(const SymmetricModel& model, double X) {
  const double a = model.ellipseA();
  const double d = a - std::abs(X - model.l_star);  // distance from the tip, >= 0 inside
  if (!(d > 0.0)) return 0.0;                        // outside, at the tip, or NaN
  const TopSums t = topSums(model);
  if (d >= t.l_pos) return t.b;  // |X - l*| <= w: the (flat) top
  // Solve G(lambda) = d, G = tipGap decreasing from l_pos (lambda = 0+) to 0 (lambda = inf).
  // Bracket: l_pos - lambda * inv_m <= G(lambda) <= s2 / (2 lambda^2).
  const double lam_lo = (t.l_pos - d) / t.inv_m;
  const double lam_hi = std::sqrt(t.s2 / (2.0 * d));
  if (!(lam_lo > 0.0)) return t.b;
  // Within ~1e-300 of the tip: the asymptote Y^2 = 2 s2 d (relative error O(1/lambda^2)); this
  // also keeps lambda^2 finite in tipGap/heightAt (plain sqrt, no hypot).
  if (!(lam_hi < 1e150)) return std::sqrt(2.0 * t.s2 * d);
  auto f = [&](double u) { return tipGap(model, std::exp(u)) - d; };
  double u_lo = std::log(lam_lo), u_hi = std::log(lam_hi);
  const double f_lo = f(u_lo), f_hi = f(u_hi);
  double lambda = 0.0;
  if (f_lo <= 0.0) {
    lambda = lam_lo;
  } else if (f_hi >= 0.0) {
    lambda = lam_hi;
  } else {
    std::uintmax_t max_iter = 200;
    const auto r = boost::math::tools::toms748_solve(f, u_lo, u_hi, f_lo, f_hi,
                                                     LogTolerance{2e-15}, max_iter);
    lambda = std::exp(0.5 * (r.first + r.second));
  }
  return heightAt(model, lambda);
}

Points2 workspaceBoundary(const SymmetricModel& model, int samples_per_quarter) {
  if (samples_per_quarter < 2) {
    throw std::invalid_argument("workspaceBoundary: samples_per_quarter must be >= 2, got " +
                                std::to_string(samples_per_quarter));
  }
  const int K = samples_per_quarter;
  const TopSums t = topSums(model);
  const bool flat = t.w > 0.0;
  const double ls = model.l_star;
  if (!(t.l_pos > 0.0)) {  // b = 0: the workspace degenerates to the segment Y = 0
    Points2 seg(2, 2);
    seg << ls + model.ellipseA(), ls - model.ellipseA(), 0.0, 0.0;
    return seg;
  }
  // Angle-like parameter g(lambda) = (2/pi) sum_{M_i>0} w_i atan(M_i / lambda), w_i = l_i / l_pos:
  // decreasing from 1 (lambda = 0) to 0 (lambda = inf); each link's quarter ellipse gets samples in
  // proportion to its length, also when the M_i differ by orders of magnitude.
  double sum_w_over_m = 0.0, sum_w_m = 0.0;
  for (Eigen::Index i = 0; i < model.N; ++i) {
    const double M = effectiveM(model, i);
    if (M == 0.0) continue;
    sum_w_over_m += model.l(i) / (t.l_pos * M);
    sum_w_m += model.l(i) * M / t.l_pos;
  }
  auto g = [&](double lambda) {
    double v = 0.0;
    for (Eigen::Index i = 0; i < model.N; ++i) {
      const double M = effectiveM(model, i);
      if (M != 0.0) v += model.l(i) / t.l_pos * std::atan(M / lambda);
    }
    return v * (2.0 / std::numbers::pi);
  };
  // Upper-right quarter from the tip (lambda = inf, g = 0) to the top corner (lambda = 0, g = 1).
  Points2 q(2, K + 1);
  for (int k = 0; k <= K; ++k) {
    double lambda = kInf;
    if (k == K) {
      lambda = 0.0;
    } else if (k > 0) {
      const double gk = static_cast<double>(k) / K;
      // Brackets: g(lambda) <= (2/pi) sum w_i M_i / lambda and 1 - g(lambda) <= (2/pi) lambda sum w_i / M_i.
      const double lam_lo = 0.5 * std::numbers::pi * (1.0 - gk) / sum_w_over_m;
      const double lam_hi = 2.0 / std::numbers::pi * sum_w_m / gk;
      auto f = [&](double u) { return g(std::exp(u)) - gk; };
      const double u_lo = std::log(lam_lo), u_hi = std::log(lam_hi);
      const double f_lo = f(u_lo), f_hi = f(u_hi);
      if (f_lo <= 0.0) {
        lambda = lam_lo;
      } else if (f_hi >= 0.0) {
        lambda = lam_hi;
      } else {
        std::uintmax_t max_iter = 100;
        const auto r = boost::math::tools::toms748_solve(f, u_lo, u_hi, f_lo, f_hi,
                                                         LogTolerance{1e-10}, max_iter);
        lambda = std::exp(0.5 * (r.first + r.second));
      }
    }
    q.col(k) = boundaryPoint(model, lambda);
  }
  q.col(0) = Vec2(ls + model.ellipseA(), 0.0);  // the tip exactly (a = l/2 - l*)
  const int n = 4 * K + (flat ? 2 : 0);
  Points2 poly(2, n);
  int j = 0;
  auto push = [&](double x, double y) { poly.col(j++) = Vec2(x, y); };
  for (int k = 0; k <= K; ++k) push(q(0, k), q(1, k));                             // upper right
  for (int k = flat ? K : K - 1; k >= 0; --k) push(2.0 * ls - q(0, k), q(1, k));   // upper left
  for (int k = 1; k <= K; ++k) push(2.0 * ls - q(0, k), -q(1, k));                  // lower left
  for (int k = flat ? K : K - 1; k >= 1; --k) push(q(0, k), -q(1, k));              // lower right
  if (j != n) throw std::logic_error("workspaceBoundary: vertex count mismatch");
  return poly;
}

double workspaceArea(const SymmetricModel& model) {
  const TopSums t = topSums(model);
  std::vector<double> logs;
  for (Eigen::Index i = 0; i < model.N; ++i) {
    const double M = effectiveM(model, i);
    if (M > 0.0) logs.push_back(std::log(M));
  }
  double quarter = 0.0;  // integral of Y dX over the upper-right arc [m^2]
  if (!logs.empty()) {
    std::sort(logs.begin(), logs.end());
    // Eq. 32: sum_ij eps_i eps_j M_i^2 M_j^2 r_i^-1 r_j^-3 = y(lambda) x'(lambda); in u = ln(lambda)
    // each term is a bump of unit width around ln M_i, decaying like e^u and e^{-3u}: the pieces
    // [ln M_min - 40, ..., ln M_max + 40] leave tails below 1e-17 of the area.
    std::vector<double> breaks{logs.front() - 40.0};
    for (double u : logs) {
      if (u - breaks.back() > 0.25) breaks.push_back(u);
    }
    breaks.push_back(logs.back() + 40.0);
    auto integrand = [&](double u) {
      const double lambda = std::exp(u);
      double y = 0.0, xp = 0.0;
      for (Eigen::Index i = 0; i < model.N; ++i) {
        const double M = effectiveM(model, i);
        if (M == 0.0) continue;
        const double r = std::sqrt(M * M + lambda * lambda);
        const double lm2 = model.l(i) * M * M;
        y += lm2 / r;
        xp += lm2 / (r * r * r);
      }
      return lambda * y * xp;
    };
    for (std::size_t k = 0; k + 1 < breaks.size(); ++k) {
      quarter += boost::math::quadrature::gauss_kronrod<double, 61>::integrate(integrand, breaks[k], breaks[k + 1],
                                                                               20, 1e-13);
    }
  }
  return 4.0 * (quarter + t.w * t.b);  // four quarters, plus the flat-top rectangle 4 w b
}

double polygonArea(const Points2& polygon) {
  const Eigen::Index n = polygon.cols();
  if (n < 3) return 0.0;
  const Vec2 o = polygon.col(0);  // shift for accuracy
  double s = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec2 p = polygon.col(i) - o, r = polygon.col((i + 1) % n) - o;
    s += p.x() * r.y() - r.x() * p.y();
  }
  return 0.5 * s;
}

double Ellipse::area() const { return std::numbers::pi * a * b; }

Ellipse innerEllipse(const SymmetricModel& model) {
  return Ellipse{model.ellipseA(), model.ellipseB(), model.l_star};  // docs/physics.md §5, Eq. 40 corrected
}

Points2 ellipsePolygon(const Ellipse& ellipse, int samples) {
  if (samples < 3) throw std::invalid_argument("ellipsePolygon: samples must be >= 3, got " + std::to_string(samples));
  Points2 p(2, samples);
  for (int k = 0; k < samples; ++k) {
    const double t = 2.0 * std::numbers::pi * k / samples;
    p.col(k) = Vec2(ellipse.centre_x + ellipse.a * std::cos(t), ellipse.b * std::sin(t));
  }
  return p;
}

double dockingMeasure(const SymmetricModel& model, const Vec2& target) {
  const double a = model.ellipseA(), b = model.ellipseB();
  const double u = (std::abs(target.x()) - model.l_star) / a;  // Eq. 41 corrected
  if (b == 0.0) return target.y() == 0.0 ? 1.0 - u * u : -kInf;
  const double v = target.y() / b;
  return 1.0 - u * u - v * v;
}

bool insideEllipse(const SymmetricModel& model, const Vec2& target) { return dockingMeasure(model, target) > 0.0; }

bool insideWorkspace(const SymmetricModel& model, const Vec2& target) {
  const double tol = kWorkspaceTolerance * model.total_length;
  const double dx = std::abs(target.x() - model.l_star);
  if (!(dx <= model.ellipseA() + tol) || std::isnan(target.y())) return false;
  const double h = boundaryHeight(model, model.l_star + std::max(0.0, dx - tol));
  return std::abs(target.y()) <= h + tol;
}

WorkspaceSummary summarizeWorkspace(const SymmetricModel& model) {
  WorkspaceSummary s;
  s.area = workspaceArea(model);
  s.ellipse_area = innerEllipse(model).area();
  s.ellipse_ratio = s.area > 0.0 ? s.ellipse_area / s.area : 0.0;
  const double a = model.ellipseA();
  s.x_min = model.l_star - a;
  s.x_max = model.l_star + a;
  s.y_max = topSums(model).b;
  return s;
}

}  // namespace symdock
