#include "kinematics/singularity.hpp"

#include "kinematics/workspace.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace symdock {

namespace {

constexpr double kPi = std::numbers::pi;


inline double effectiveM(const SymmetricModel& model, Eigen::Index i) {
  const double M = model.M(i);
  return M <= kFlatTopM ? 0.0 : M;
}

/// Shared classification. `walk(visit)` calls visit(i, cos phi_i, sin phi_i) for i = 0..N-1 in
/// order; it is called three times.
template <class Walk>
SingularityInfo classifyCore(const SymmetricModel& model, Walk&& walk, double tol) {
  // Pass 1: norms and inner product of J_X and J_Y (Eq. 11, prefix sums).
  double xx = 0.0, yy = 0.0, xy = 0.0;
  {
    double sx = 0.0, sy = 0.0;
    walk([&](Eigen::Index i, double c, double s) {
      sx += model.l(i) * s;
      sy += model.Ml(i) * c;
      const double jx = -model.c(i) * sx, jy = model.c(i) * sy;
      xx += jx * jx;
      yy += jy * jy;
      xy += jx * jy;
    });
  }
  const double nx = std::sqrt(xx), ny = std::sqrt(yy);
  // Pass 2: Gram-Schmidt of the shorter row against the longer one, J = [p 0; q s] in an
  // orthonormal basis (u, v) of the row space; |r| = s is accurate to round-off, unlike
  // sqrt(xx yy - xy^2).
  const bool x_longer = nx >= ny;
  const double p = x_longer ? nx : ny;
  double q = 0.0, s = 0.0;
  if (p > 0.0) {
    q = xy / p;
    const double alpha = xy / (p * p);
    double rr = 0.0, sx = 0.0, sy = 0.0;
    walk([&](Eigen::Index i, double c, double sn) {
      sx += model.l(i) * sn;
      sy += model.Ml(i) * c;
      const double jx = -model.c(i) * sx, jy = model.c(i) * sy;
      const double r = x_longer ? jy - alpha * jx : jx - alpha * jy;
      rr += r * r;
    });
    s = std::sqrt(rr);
  }
  SingularityInfo info;
  const double D = p * s;  // |det A| with A = [[p, q], [0, s]] acting on (w_long, w_short)
  info.det = D * D;
  const double T = p * p + q * q + s * s;
  const double mu_max = 0.5 * (T + std::sqrt(std::max(0.0, T * T - 4.0 * D * D)));
  const double mu_min = mu_max > 0.0 ? D * D / mu_max : 0.0;
  info.sigma_min = std::sqrt(mu_min);
  // Right singular vector of A for mu_min: (A^T A - mu I) w = 0, A^T A = [[p^2, p q], [p q, q^2 + s^2]].
  double w_long = 0.0, w_short = 1.0;
  if (p > 0.0) {
    const double c1 = p * q, c2 = mu_min - p * p;          // from the first row
    const double d1 = mu_min - q * q - s * s, d2 = p * q;  // from the second row
    if (std::hypot(c1, c2) >= std::hypot(d1, d2)) {
      w_long = c1;
      w_short = c2;
    } else {
      w_long = d1;
      w_short = d2;
    }
    const double n = std::hypot(w_long, w_short);
    if (n > 0.0) {
      w_long /= n;
      w_short /= n;
    } else {
      w_long = 0.0;
      w_short = 1.0;
    }
  }
  // A acts on the coefficients of (longer row, shorter row).
  double wx = x_longer ? w_long : w_short, wy = x_longer ? w_short : w_long;
  if (wy < 0.0 || (wy == 0.0 && wx < 0.0)) {
    wx = -wx;
    wy = -wy;
  }
  info.lambda = wy > 0.0 ? wx / wy : std::numeric_limits<double>::infinity();

  const double thr = tol * model.total_length;
  if (!(info.sigma_min <= thr)) {
    info.kind = SingularityKind::Regular;
    return info;
  }
  // Pass 3: the sign pattern sigma_i = sign((w_x, w_y M_i) . (cos phi_i, sin phi_i)).
  int n_pos = 0, n_neg = 0;
  walk([&](Eigen::Index i, double c, double sn) {
    const double M = effectiveM(model, i);
    const double len = std::hypot(wx, wy * M);
    if (len < 1e-8) return;  // M_i = 0 at lambda ~ 0: the link may point anywhere (flat top)
    const double dot = wx * c + wy * M * sn;
    if (dot > 0.0) ++n_pos;
    if (dot < 0.0) ++n_neg;
  });
  const bool boundary = n_pos == 0 || n_neg == 0;
  if (nx <= thr) {
    info.kind = boundary ? SingularityKind::StretchedBoundary : SingularityKind::StretchedInterior;
  } else if (ny <= thr) {
    info.kind = boundary ? SingularityKind::VerticalBoundary : SingularityKind::VerticalInterior;
  } else {
    info.kind = boundary ? SingularityKind::BoundaryBranch : SingularityKind::InteriorFold;
  }
  return info;
}

void checkPattern(const char* what, const SymmetricModel& model, const std::vector<bool>& flipped) {
  checkSize(what, static_cast<Eigen::Index>(flipped.size()), model.N);
}

/// (cos phi_i, sin phi_i) on the branch: sigma_i (lambda, M_i) / r_i, lambda = 0 and M_i = 0 -> (sigma_i, 0).
inline void branchDirection(double M, double lambda, bool flip, double& c, double& s) {
  if (std::isinf(lambda)) {
    c = lambda > 0.0 ? 1.0 : -1.0;
    s = 0.0;
  } else {
    const double r = std::hypot(M, lambda);
    if (r > 0.0) {
      c = lambda / r;
      s = M / r;
    } else {
      c = 1.0;
      s = 0.0;
    }
  }
  if (flip) {
    c = -c;
    s = -s;
  }
}

}  // namespace

const char* toString(SingularityKind kind) {
  switch (kind) {
    case SingularityKind::Regular: return "regular";
    case SingularityKind::StretchedBoundary: return "stretched (J_X = 0, workspace tip)";
    case SingularityKind::StretchedInterior: return "folded (J_X = 0, interior)";
    case SingularityKind::VerticalBoundary: return "vertical (J_Y = 0, workspace top)";
    case SingularityKind::VerticalInterior: return "vertical (J_Y = 0, interior)";
    case SingularityKind::BoundaryBranch: return "boundary branch (Eq. 39)";
    case SingularityKind::InteriorFold: return "interior fold (Eq. 39, mixed branch)";
  }
  return "unknown";
}

SingularityInfo classifySingularity(const SymmetricModel& model, const RefVecConst& q, double tol) {
  checkSize("classifySingularity: q", q.size(), model.N);
  double phi1 = 0.0;
  for (Eigen::Index i = 0; i < model.N; ++i) phi1 += model.c(i) * q(i);  // phi_1 = sum c_j q_j
  auto walk = [&](auto&& visit) {
    double phi = phi1;
    for (Eigen::Index i = 0; i < model.N; ++i) {
      visit(i, std::cos(phi), std::sin(phi));
      phi -= model.c(i) * q(i);  // phi_{i+1} = phi_i - c_i q_i
    }
  };
  return classifyCore(model, walk, tol);
}

SingularityInfo classifySingularity(const SymmetricModel& model, const SymmetricData& data, double tol) {
  checkSize("classifySingularity: data.phi", data.cos_phi.size(), model.N);
  auto walk = [&](auto&& visit) {
    for (Eigen::Index i = 0; i < model.N; ++i) visit(i, data.cos_phi(i), data.sin_phi(i));
  };
  return classifyCore(model, walk, tol);
}

void singularPosture(const SymmetricModel& model, double lambda, const std::vector<bool>& flipped, RefVec q) {
  checkPattern("singularPosture: flipped", model, flipped);
  checkSize("singularPosture: q", q.size(), model.N);
  if (std::isnan(lambda)) throw std::invalid_argument("singularPosture: lambda is NaN");
  const double lam = lambda == 0.0 ? 0.0 : lambda;  // -0 -> +0, so that atan2(0, lam) = 0
  double phi_next = 0.0;
  for (Eigen::Index i = model.N - 1; i >= 0; --i) {
    double phi = std::atan2(effectiveM(model, i), lam);  // Eq. 39 (= Eq. 23)
    if (flipped[static_cast<std::size_t>(i)]) phi += kPi;
    phi = wrapAngle(phi);
    q(i) = (i == model.N - 1) ? phi / model.c(i) : wrapAngle(phi - phi_next);  // Eqs. 5-9 inverted
    phi_next = phi;
  }
}

Points2 foldImage(const SymmetricModel& model, const std::vector<bool>& flipped, int samples) {
  checkPattern("foldImage: flipped", model, flipped);
  if (samples < 1) throw std::invalid_argument("foldImage: samples must be >= 1, got " + std::to_string(samples));
  Points2 p(2, samples);
  for (int k = 0; k < samples; ++k) {
    const double t = -0.5 * kPi + kPi * (k + 0.5) / samples;
    const double lambda = std::tan(t);
    double X = model.l_star, Y = 0.0;
    for (Eigen::Index i = 0; i < model.N; ++i) {  // Eq. 2 on the branch
      double c = 0.0, s = 0.0;
      branchDirection(effectiveM(model, i), lambda, flipped[static_cast<std::size_t>(i)], c, s);
      X += model.l(i) * c;
      Y += model.Ml(i) * s;
    }
    p.col(k) = Vec2(X, Y);
  }
  return p;
}

std::vector<std::vector<bool>> foldPatterns(const SymmetricModel& model, std::size_t max_patterns) {
  const int N = model.N;
  std::vector<std::vector<bool>> out;
  if (N < 2 || max_patterns == 0) return out;
  const auto n = static_cast<std::size_t>(N);
  const bool all = (N - 1) < 63 && ((std::uint64_t{1} << (N - 1)) - 1) <= max_patterns;
  if (all) {
    const std::uint64_t count = (std::uint64_t{1} << (N - 1)) - 1;
    for (std::uint64_t mask = 1; mask <= count; ++mask) {
      std::vector<bool> f(n, false);
      for (int k = 1; k < N; ++k) f[static_cast<std::size_t>(k)] = ((mask >> (k - 1)) & 1U) != 0;
      out.push_back(std::move(f));
    }
    return out;
  }
  auto block = [&](int first, int last) {  // flip links first..last (0-based, within 1..N-1)
    std::vector<bool> f(n, false);
    for (int k = first; k <= last; ++k) f[static_cast<std::size_t>(k)] = true;
    return f;
  };
  auto add = [&](std::vector<bool> f) {
    if (out.size() < max_patterns) out.push_back(std::move(f));
  };
  for (int k = 1; k < N; ++k) add(block(k, k));  // single-link flips of links 2..N
  if (N > 2) add(block(1, N - 1));               // link 1 flipped alone (modulo the global flip)
  for (int len = 2; len <= N - 2; ++len) {
    for (int first = 1; first + len - 1 <= N - 1; ++first) add(block(first, first + len - 1));
  }
  return out;
}

}  // namespace symdock
