#include "kinematics/chain.hpp"

#include <cmath>
#include <string>

namespace symdock {

double ChainModel::totalMass() const {
  double s = 0.0;
  for (const Link& k : links) s += k.mass;
  return s;
}

double ChainModel::totalLength() const {
  double s = 0.0;
  for (const Link& k : links) s += k.length;
  return s;
}

void validate(const ChainModel& chain) {
  if (chain.numLinks() < 2) {
    throw std::invalid_argument("chain: needs at least 2 links, got " + std::to_string(chain.numLinks()));
  }
  for (int i = 0; i < chain.numLinks(); ++i) {
    const Link& k = chain.links[static_cast<std::size_t>(i)];
    const std::string where = "links[" + std::to_string(i) + "].";
    auto positive = [&](double v, const char* name) {
      if (!std::isfinite(v) || v <= 0.0) {
        throw std::invalid_argument(where + name + ": must be finite and > 0, got " + std::to_string(v));
      }
    };
    positive(k.length, "length");
    positive(k.mass, "mass");
    positive(k.inertia, "inertia");
    if (!std::isfinite(k.com_from_a) || k.com_from_a < 0.0 || k.com_from_a > 1.0) {
      throw std::invalid_argument(where + "com_from_a: must be in [0, 1], got " + std::to_string(k.com_from_a));
    }
    if (!std::isfinite(k.radius) || k.radius < 0.0) {
      throw std::invalid_argument(where + "radius: must be finite and >= 0, got " + std::to_string(k.radius));
    }
  }
}

ChainCoefficients::ChainCoefficients(const ChainModel& chain) {
  validate(chain);
  const int n = chain.numLinks();
  l.resize(n);
  m.resize(n);
  I.resize(n);
  a.resize(n);
  for (int i = 0; i < n; ++i) {
    const Link& k = chain.links[static_cast<std::size_t>(i)];
    l(i) = k.length;
    m(i) = k.mass;
    I(i) = k.inertia;
    a(i) = k.com_from_a;
  }
  total_mass = m.sum();
  // B_ik = 1 (k < i), a_i (k = i), 0 (k > i); b = mu^T B; A = B - 1 b^T  (docs/physics.md §7).
  MatX B = MatX::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < i; ++k) B(i, k) = 1.0;
    B(i, i) = a(i);
  }
  const VecX mu = m / total_mass;
  b = B.transpose() * mu;
  A = B - VecX::Ones(n) * b.transpose();
}

void absoluteAngles(double psi1, const RefVecConst& theta, RefVec psi) {
  checkSize("absoluteAngles: psi", psi.size(), theta.size() + 1);
  psi(0) = psi1;
  // theta_j = psi_j - psi_{j+1}  (docs/physics.md §1)
  for (Eigen::Index j = 0; j < theta.size(); ++j) psi(j + 1) = psi(j) - theta(j);
}

void jointAngles(const RefVecConst& psi, RefVec theta) {
  checkSize("jointAngles: theta", theta.size(), psi.size() - 1);
  for (Eigen::Index j = 0; j < theta.size(); ++j) theta(j) = psi(j) - psi(j + 1);
}

void jointPositions(const ChainModel& chain, const RefVecConst& psi, Points2& points) {
  const int n = chain.numLinks();
  checkSize("jointPositions: psi", psi.size(), n);
  points.resize(2, n + 1);
  // P_0 = -sum_k b_k l_k e_k with b_k = mu_k a_k + sum_{i>k} mu_i, computed in O(n) from the B side.
  const double M = chain.totalMass();
  double tail = 0.0;  // sum_{i>k} mu_i
  Vec2 p0 = Vec2::Zero();
  for (int k = n - 1; k >= 0; --k) {
    const Link& lk = chain.links[static_cast<std::size_t>(k)];
    const double mu = lk.mass / M;
    const double bk = mu * lk.com_from_a + tail;
    tail += mu;
    p0 -= bk * lk.length * Vec2(std::cos(psi(k)), std::sin(psi(k)));
  }
  points.col(0) = p0;
  for (int k = 0; k < n; ++k) {
    const double lk = chain.links[static_cast<std::size_t>(k)].length;
    points.col(k + 1) = points.col(k) + lk * Vec2(std::cos(psi(k)), std::sin(psi(k)));
  }
}

void linkCentres(const ChainModel& chain, const Points2& points, Points2& centres) {
  const int n = chain.numLinks();
  checkSize("linkCentres: points", points.cols(), n + 1);
  centres.resize(2, n);
  for (int i = 0; i < n; ++i) {
    const double a = chain.links[static_cast<std::size_t>(i)].com_from_a;
    centres.col(i) = (1.0 - a) * points.col(i) + a * points.col(i + 1);
  }
}

Vec2 centreOfMass(const ChainModel& chain, const Points2& points) {
  const int n = chain.numLinks();
  checkSize("centreOfMass: points", points.cols(), n + 1);
  Vec2 c = Vec2::Zero();
  double M = 0.0;
  for (int i = 0; i < n; ++i) {
    const Link& k = chain.links[static_cast<std::size_t>(i)];
    c += k.mass * ((1.0 - k.com_from_a) * points.col(i) + k.com_from_a * points.col(i + 1));
    M += k.mass;
  }
  return c / M;
}

ReferenceFrame measuredFrame(const ChainModel& chain, const Points2& points) {
  const int n = chain.numLinks();
  checkSize("measuredFrame: points", points.cols(), n + 1);
  const int N = halfCount(n);
  // docs/physics.md §2: X parallel to P_{N+1} -> P_{N-1} (even n) or P_{N+1} -> P_N (odd n).
  const Vec2 x_axis = (n % 2 == 0) ? Vec2(points.col(N - 1) - points.col(N + 1))
                                   : Vec2(points.col(N) - points.col(N + 1));
  return ReferenceFrame{centreOfMass(chain, points), std::atan2(x_axis.y(), x_axis.x())};
}

void symmetricJoints(int n_links, const RefVecConst& theta, RefVec q) {
  const int N = halfCount(n_links);
  checkSize("symmetricJoints: theta", theta.size(), n_links - 1);
  checkSize("symmetricJoints: q", q.size(), N);
  // q_j = (theta_j + theta_{n-j}) / 2 for j = 1..N; for even n and j = N both are the middle joint.
  for (int j = 1; j <= N; ++j) q(j - 1) = 0.5 * (theta(j - 1) + theta(n_links - j - 1));
}

void fullJoints(int n_links, const RefVecConst& q, RefVec theta) {
  const int N = halfCount(n_links);
  checkSize("fullJoints: q", q.size(), N);
  checkSize("fullJoints: theta", theta.size(), n_links - 1);
  for (int j = 1; j <= N; ++j) {
    theta(j - 1) = q(j - 1);
    theta(n_links - j - 1) = q(j - 1);
  }
}

}  // namespace symdock
