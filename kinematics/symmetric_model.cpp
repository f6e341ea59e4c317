#include "kinematics/symmetric_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace symdock {

namespace {
double relDiff(double x, double y) { return std::abs(x - y) / (0.5 * (x + y)); }
}  // namespace

SymmetricModel makeSymmetricModel(const ChainModel& chain) {
  validate(chain);
  SymmetricModel model;
  const int n = chain.numLinks();
  const int N = halfCount(n);
  model.n_links = n;
  model.N = N;
  model.parity = (n % 2 == 0) ? Parity::Even : Parity::Odd;
  model.l.resize(N);
  model.m.resize(N);
  model.I.resize(N);
  model.s.resize(N);
  Asymmetry& asym = model.asymmetry;
  for (int i = 0; i < N; ++i) {
    const Link& a = chain.links[static_cast<std::size_t>(i)];
    const Link& b = chain.links[static_cast<std::size_t>(n - 1 - i)];
    model.l(i) = 0.5 * (a.length + b.length);
    model.m(i) = 0.5 * (a.mass + b.mass);
    model.I(i) = 0.5 * (a.inertia + b.inertia);
    // Half link i's outer end is its A-side end; the mirror's outer end is its B-side end.
    model.s(i) = 0.5 * (a.com_from_a + (1.0 - b.com_from_a));
    asym.length = std::max(asym.length, relDiff(a.length, b.length));
    asym.mass = std::max(asym.mass, relDiff(a.mass, b.mass));
    asym.inertia = std::max(asym.inertia, relDiff(a.inertia, b.inertia));
    asym.com = std::max(asym.com, std::abs(a.com_from_a - (1.0 - b.com_from_a)));
  }
  if (model.parity == Parity::Odd) {
    const Link& mid = chain.links[static_cast<std::size_t>(N)];
    model.l_mid = mid.length;
    model.m_mid = mid.mass;
    model.I_mid = mid.inertia;
    asym.com = std::max(asym.com, std::abs(mid.com_from_a - 0.5));
  }
  model.total_mass = 2.0 * model.m.sum() + model.m_mid;
  model.total_length = 2.0 * model.l.sum() + model.l_mid;
  model.l_star = 0.5 * model.l_mid;  // Eq. 3
  model.rho = 2.0 * model.m / model.total_mass;
  model.M.resize(N);
  double cum = 0.0;
  for (int i = 0; i < N; ++i) {
    cum += model.rho(i);
    // Eq. 4 with s_i from the outer end; clamp round-off below zero (M_i >= 0 always).
    model.M(i) = std::max(0.0, 1.0 - cum + model.s(i) * model.rho(i));
  }
  model.c = VecX::Ones(N);
  if (model.parity == Parity::Even) model.c(N - 1) = 0.5;  // Eq. 9
  model.Ml = model.M.cwiseProduct(model.l);
  return model;
}

ChainModel SymmetricModel::symmetricChain(const ChainModel* radius_source) const {
  ChainModel chain;
  chain.links.resize(static_cast<std::size_t>(n_links));
  auto radius = [&](int k) {
    return radius_source ? radius_source->links[static_cast<std::size_t>(k)].radius : 0.0;
  };
  for (int i = 0; i < N; ++i) {
    const int j = n_links - 1 - i;
    const double r = 0.5 * (radius(i) + radius(j));
    chain.links[static_cast<std::size_t>(i)] = Link{l(i), m(i), I(i), s(i), r};
    chain.links[static_cast<std::size_t>(j)] = Link{l(i), m(i), I(i), 1.0 - s(i), r};
  }
  if (parity == Parity::Odd) chain.links[static_cast<std::size_t>(N)] = Link{l_mid, m_mid, I_mid, 0.5, radius(N)};
  return chain;
}

SymmetricData::SymmetricData(const SymmetricModel& model)
    : phi(VecX::Zero(model.N)),
      cos_phi(VecX::Zero(model.N)),
      sin_phi(VecX::Zero(model.N)),
      J_v(PlanarJacobian::Zero(2, model.N)) {}

void forwardKinematics(const SymmetricModel& model, SymmetricData& data, const RefVecConst& q) {
  const int N = model.N;
  checkSize("forwardKinematics: q", q.size(), N);
  double acc = 0.0;
  for (int i = N - 1; i >= 0; --i) {  // phi_i = sum_{j>=i} c_j theta_j
    acc += model.c(i) * q(i);
    data.phi(i) = acc;
  }
  double X = model.l_star, Y = 0.0;
  for (int i = 0; i < N; ++i) {  // Eq. 2
    const double ci = std::cos(data.phi(i)), si = std::sin(data.phi(i));
    data.cos_phi(i) = ci;
    data.sin_phi(i) = si;
    X += model.l(i) * ci;
    Y += model.Ml(i) * si;
  }
  data.p_A = Vec2(X, Y);
}

void computeJacobian(const SymmetricModel& model, SymmetricData& data, const RefVecConst& q) {
  forwardKinematics(model, data, q);
  double sx = 0.0, sy = 0.0;
  for (int i = 0; i < model.N; ++i) {  // Eq. 11: prefix sums over j <= i
    sx += model.l(i) * data.sin_phi(i);
    sy += model.Ml(i) * data.cos_phi(i);
    data.J_v(0, i) = -model.c(i) * sx;
    data.J_v(1, i) = model.c(i) * sy;
  }
}

Vec2 endA(const SymmetricModel& model, const RefVecConst& q) {
  checkSize("endA: q", q.size(), model.N);
  double acc = 0.0, X = model.l_star, Y = 0.0;
  for (int i = model.N - 1; i >= 0; --i) {
    acc += model.c(i) * q(i);
    X += model.l(i) * std::cos(acc);
    Y += model.Ml(i) * std::sin(acc);
  }
  return {X, Y};
}

void poseJacobian(const SymmetricModel& model, const SymmetricData& data, PoseJacobian& J_p) {
  J_p.resize(3, model.N);
  J_p.topRows<2>() = data.J_v;
  J_p.row(2) = model.c.transpose();
}

double jacobianDeterminant(const SymmetricData& data) {
  const double xx = data.J_v.row(0).squaredNorm();
  const double yy = data.J_v.row(1).squaredNorm();
  const double xy = data.J_v.row(0).dot(data.J_v.row(1));
  return xx * yy - xy * xy;
}

double squareJacobianDeterminant(const SymmetricData& data) {
  const PlanarJacobian& J = data.J_v;
  if (J.cols() != 2) throw std::invalid_argument("squareJacobianDeterminant: needs N = 2, got N = " + std::to_string(J.cols()));
  return J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
}

RateSolveInfo solveRate(const SymmetricData& data, const Vec2& v, RefVec qdot, const RateSolveOptions& options) {
  return solvePlanarRate(data.J_v, v, qdot, options);
}

double planarSigmaMin(const PlanarJacobian& J) {
  const double g11 = J.row(0).squaredNorm(), g22 = J.row(1).squaredNorm(), g12 = J.row(0).dot(J.row(1));
  if (J.cols() == 1) return std::sqrt(g11 + g22);
  const double mean = 0.5 * (g11 + g22);
  return std::sqrt(std::max(0.0, mean - std::hypot(0.5 * (g11 - g22), g12)));
}

RateSolveInfo solvePlanarRate(const PlanarJacobian& J, const Vec2& v, RefVec qdot, const RateSolveOptions& options) {
  const Eigen::Index N = J.cols();
  if (N < 1) throw std::invalid_argument("solveRate: J has no columns");
  checkSize("solveRate: qdot", qdot.size(), N);
  const double g11 = J.row(0).squaredNorm(), g22 = J.row(1).squaredNorm(), g12 = J.row(0).dot(J.row(1));
  const double mean = 0.5 * (g11 + g22);
  const double rad = std::hypot(0.5 * (g11 - g22), g12);
  RateSolveInfo info;
  info.sigma_max = std::sqrt(std::max(0.0, mean + rad));
  // N = 1: J_v is 2 x 1 with the single singular value |J_v|.
  info.sigma_min = (N == 1) ? info.sigma_max : std::sqrt(std::max(0.0, mean - rad));

  RateSolveMethod method = options.method;
  double lambda2 = 0.0;
  if (method == RateSolveMethod::Auto) {
    if (info.sigma_min < options.sigma_threshold) {
      const double r = info.sigma_min / options.sigma_threshold;
      lambda2 = (1.0 - r * r) * options.damping * options.damping;
      method = RateSolveMethod::Damped;
    } else {
      method = (N == 2) ? RateSolveMethod::Exact : RateSolveMethod::PseudoInverse;
    }
  } else if (method == RateSolveMethod::Damped) {
    lambda2 = options.damping * options.damping;
  }

  if (method == RateSolveMethod::Exact) {
    if (N != 2) throw std::invalid_argument("solveRate: the exact inverse needs N = 2, got N = " + std::to_string(N));
    const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    if (det == 0.0) throw std::domain_error("solveRate: J_v is singular");
    qdot(0) = (J(1, 1) * v.x() - J(0, 1) * v.y()) / det;
    qdot(1) = (-J(1, 0) * v.x() + J(0, 0) * v.y()) / det;
    return info;
  }
  if (N == 1 && lambda2 == 0.0) {  // Moore-Penrose for a 2 x 1 J: least squares (J^T J)^{-1} J^T v
    const double jj = g11 + g22;
    if (jj == 0.0) throw std::domain_error("solveRate: J_v is zero");
    qdot(0) = (J(0, 0) * v.x() + J(1, 0) * v.y()) / jj;
    return info;
  }
  // qdot = J^T (J J^T + lambda^2 I)^{-1} v  (= (J^T J + lambda^2 I)^{-1} J^T v, also for N = 1)
  const double a11 = g11 + lambda2, a22 = g22 + lambda2;
  const double det = a11 * a22 - g12 * g12;
  if (det == 0.0) throw std::domain_error("solveRate: J_v J_v^T is singular");
  const double w1 = (a22 * v.x() - g12 * v.y()) / det;
  const double w2 = (-g12 * v.x() + a11 * v.y()) / det;
  qdot.noalias() = J.row(0).transpose() * w1 + J.row(1).transpose() * w2;
  info.lambda = std::sqrt(lambda2);
  return info;
}

void halfChainPoints(const SymmetricModel& model, const RefVecConst& q, Points2& points) {
  checkSize("halfChainPoints: q", q.size(), model.N);
  points.resize(2, model.N + 1);
  points.col(0) = endA(model, q);
  double acc = 0.0;
  VecX phi(model.N);  // small; this is a drawing/collision helper, not the control hot path
  for (int i = model.N - 1; i >= 0; --i) {
    acc += model.c(i) * q(i);
    phi(i) = acc;
  }
  for (int i = 0; i < model.N; ++i) {
    points.col(i + 1) = points.col(i) - model.l(i) * Vec2(std::cos(phi(i)), std::sin(phi(i)));
  }
}

void fullChainPoints(const SymmetricModel& model, const RefVecConst& q, Points2& points) {
  Points2 half;
  halfChainPoints(model, q, half);
  const int n = model.n_links;
  points.resize(2, n + 1);
  for (int i = 0; i <= model.N; ++i) {
    points.col(i) = half.col(i);
    points.col(n - i) = Vec2(-half(0, i), half(1, i));
  }
}

void postureAngles(const SymmetricModel& model, const RefVecConst& q, RefVec psi) {
  checkSize("postureAngles: q", q.size(), model.N);
  checkSize("postureAngles: psi", psi.size(), model.n_links);
  double phi1 = 0.0;
  for (int i = 0; i < model.N; ++i) phi1 += model.c(i) * q(i);
  VecX theta(model.n_links - 1);
  fullJoints(model.n_links, q, theta);
  absoluteAngles(phi1 + std::numbers::pi, theta, psi);
}

}  // namespace symdock
