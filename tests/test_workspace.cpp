// Tests of the closed-form symmetric workspace, its area, the inner ellipse and D (docs/physics.md §5).
#include "kinematics/singularity.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"

#include <gtest/gtest.h>

#include "chains.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

using namespace symdock;
using symdock::testing::Dist;
using symdock::testing::distName;
using symdock::testing::makeChain;

namespace {

constexpr double kPi = std::numbers::pi;


ChainModel homogeneous(int n, double length = 0.3) {
  ChainModel c;
  c.links.assign(static_cast<std::size_t>(n), Link{length, 1.0, 0.0075, 0.5, 0.0});
  return c;
}

/// Flat-top sums computed independently from the model.
struct Top {
  double w = 0.0, b = 0.0;
};
Top topOf(const SymmetricModel& m) {
  Top t;
  for (int i = 0; i < m.N; ++i) {
    if (m.M(i) <= kFlatTopM) t.w += m.l(i);
    else t.b += m.M(i) * m.l(i);
  }
  return t;
}

using Param = std::tuple<int, Dist>;

class WorkspaceChain : public ::testing::TestWithParam<Param> {
 protected:
  void SetUp() override {
    n_ = std::get<0>(GetParam());
    dist_ = std::get<1>(GetParam());
    model_ = makeSymmetricModel(makeChain(n_, dist_, 1000));
    scale_ = model_.total_length;
  }
  int n_ = 0;
  Dist dist_ = Dist::Homogeneous;
  SymmetricModel model_;
  double scale_ = 1.0;
};

std::vector<double> lambdaGrid() {
  return {0.0, 1e-6, 1e-3, 0.01, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 20.0, 100.0, 1e3, 1e5};
}

TEST_P(WorkspaceChain, BoundaryCurveIsConsistent) {
  const SymmetricModel& m = model_;
  const Top top = topOf(m);
  const double a = m.ellipseA();
  // Eq. 24-25 endpoints: lambda = 0 -> right corner of the (flat) top, inf -> the tip.
  const Vec2 p0 = boundaryPoint(m, 0.0), pinf = boundaryPoint(m, std::numeric_limits<double>::infinity());
  EXPECT_NEAR(p0.x(), m.l_star + top.w, 1e-14 * scale_);
  EXPECT_NEAR(p0.y(), top.b, 1e-14 * scale_);
  EXPECT_NEAR(pinf.x(), m.l_star + a, 1e-14 * scale_);
  EXPECT_EQ(pinf.y(), 0.0);
  Vec2 prev = p0;
  for (double lam : lambdaGrid()) {
    const Vec2 P = boundaryPoint(m, lam);
    const Vec2 p = boundaryPointNormalised(m, lam);
    // Normalised form with eps_i = 2 l_i / l, eps* = 2 l*/l, independently of boundaryPoint.
    double x = 2.0 * m.l_star / m.total_length, y = 0.0;
    for (int i = 0; i < m.N; ++i) {
      const double eps = 2.0 * m.l(i) / m.total_length, Mi = m.M(i) <= kFlatTopM ? 0.0 : m.M(i);
      if (Mi > 0.0 || lam > 0.0) {
        x += eps * lam / std::sqrt(Mi * Mi + lam * lam);
        y += eps * Mi * Mi / std::sqrt(Mi * Mi + lam * lam);
      } else {
        x += eps;  // lambda -> 0+ limit of a flat-top link
      }
    }
    EXPECT_NEAR(p.x(), x, 1e-14);
    EXPECT_NEAR(p.y(), y, 1e-14);
    EXPECT_NEAR(p.x(), 2.0 * P.x() / m.total_length, 1e-15);
    EXPECT_GE(P.x(), m.l_star);
    EXPECT_GE(P.x(), prev.x() - 1e-15 * scale_) << "X is monotone in lambda";
    EXPECT_LE(P.y(), prev.y() + 1e-15 * scale_) << "Y decreases along the arc";
    prev = P;
    // boundaryHeight inverts X(lambda), on both sides of X = l*.
    // dY/dX = -lambda: the round-off of P.x() (a few eps * l) moves the height by lambda times it.
    const double tol_h = 1e-12 * scale_ + lam * 4.0 * (m.N + 2) * 2.2e-16 * scale_;
    if (P.x() > m.l_star + top.w + 1e-9 * scale_ || top.w == 0.0) {
      EXPECT_NEAR(boundaryHeight(m, P.x()), P.y(), tol_h) << "lambda " << lam;
      EXPECT_NEAR(boundaryHeight(m, 2.0 * m.l_star - P.x()), P.y(), tol_h) << "lambda " << lam;
    }
    // Negative lambda: the mirror image about X = l*.
    const Vec2 Pm = boundaryPoint(m, -lam);
    if (lam > 0.0) {
      EXPECT_NEAR(Pm.x(), 2.0 * m.l_star - P.x(), 1e-14 * scale_);
      EXPECT_NEAR(Pm.y(), P.y(), 1e-14 * scale_);
    }
  }
  EXPECT_THROW(boundaryPoint(m, std::nan("")), std::invalid_argument);
}

TEST_P(WorkspaceChain, BoundaryHeightRangeAndTop) {
  const SymmetricModel& m = model_;
  const Top top = topOf(m);
  const double a = m.ellipseA();
  EXPECT_NEAR(boundaryHeight(m, m.l_star), top.b, 1e-14 * scale_);
  EXPECT_EQ(boundaryHeight(m, m.l_star + a * (1.0 + 1e-9)), 0.0);
  EXPECT_EQ(boundaryHeight(m, m.l_star - a * (1.0 + 1e-9)), 0.0);
  EXPECT_EQ(boundaryHeight(m, m.l_star + 10.0 * a), 0.0);
  EXPECT_EQ(boundaryHeight(m, m.l_star + a), 0.0);
  if (top.w > 0.0) {
    for (double f : {0.0, 0.3, 0.999999}) {
      EXPECT_NEAR(boundaryHeight(m, m.l_star + f * top.w), top.b, 1e-14 * scale_);
      EXPECT_NEAR(boundaryHeight(m, m.l_star - f * top.w), top.b, 1e-14 * scale_);
    }
  }
  // Non-increasing in |X - l*|, finite, positive inside; close to the tip: Y^2 ~ 2 S (a - |X - l*|).
  double prev = top.b;
  for (int k = 1; k < 400; ++k) {
    const double X = m.l_star + a * k / 400.0;
    const double h = boundaryHeight(m, X);
    ASSERT_TRUE(std::isfinite(h));
    EXPECT_GT(h, 0.0);
    EXPECT_LE(h, prev + 1e-14 * scale_);
    EXPECT_NEAR(h, boundaryHeight(m, 2.0 * m.l_star - X), 1e-13 * scale_);
    prev = h;
  }
  double S = 0.0;
  for (int i = 0; i < m.N; ++i) S += m.l(i) * m.M(i) * m.M(i);
  const double d = 1e-10 * a;
  EXPECT_NEAR(boundaryHeight(m, m.l_star + a - d), std::sqrt(2.0 * S * d), 1e-4 * std::sqrt(2.0 * S * d));
}

TEST_P(WorkspaceChain, QuadratureAreaMatchesPolygon) {
  const SymmetricModel& m = model_;
  const Top top = topOf(m);
  const double area = workspaceArea(m);
  ASSERT_TRUE(std::isfinite(area));
  ASSERT_GT(area, 0.0);
  const Points2 poly = workspaceBoundary(m, 4000);
  EXPECT_EQ(poly.cols(), 4 * 4000 + (top.w > 0.0 ? 2 : 0));
  const double pa = polygonArea(poly);
  EXPECT_GT(pa, 0.0) << "counter-clockwise";
  EXPECT_NEAR(pa / area, 1.0, 1e-6);
  EXPECT_LE(pa, area * (1.0 + 1e-12)) << "chords of the boundary lie inside";
  // Coarse polygon still agrees to the order of its chord error.
  EXPECT_NEAR(polygonArea(workspaceBoundary(m, 200)) / area, 1.0, 1e-3);
  // Every vertex is on the boundary, no vertex repeats, the flat-top corners are vertices.
  bool left_corner = false, right_corner = false;
  for (Eigen::Index k = 0; k < poly.cols(); ++k) {
    const Vec2 p = poly.col(k), nxt = poly.col((k + 1) % poly.cols());
    EXPECT_GT((nxt - p).norm(), 0.0) << "repeated vertex " << k;
    // On the boundary: inside (with insideWorkspace's tolerance), and pushed out radially from the
    // centre (l*, 0) of the convex workspace by a relative 1e-8, outside. (A vertical |Y| - h(X)
    // check is ill-conditioned at the tips, where dY/dX = -lambda is unbounded.)
    const Vec2 c(m.l_star, 0.0);
    EXPECT_TRUE(insideWorkspace(m, p)) << "vertex " << k;
    EXPECT_FALSE(insideWorkspace(m, c + (1.0 + 1e-8) * (p - c))) << "vertex " << k;
    if (std::abs(p.x() - m.l_star) < 0.9 * m.ellipseA()) {  // away from the tips, lambda < ~10
      EXPECT_NEAR(std::abs(p.y()), boundaryHeight(m, p.x()), 1e-11 * scale_) << "vertex " << k;
    }
    if (p.y() == top.b && p.x() == m.l_star + top.w) right_corner = true;
    if (p.y() == top.b && std::abs(p.x() - (m.l_star - top.w)) <= 1e-15 * scale_) left_corner = true;
  }
  EXPECT_TRUE(right_corner);
  EXPECT_TRUE(left_corner);
  EXPECT_NEAR(poly(0, 0), m.l_star + m.ellipseA(), 1e-14 * scale_);
  EXPECT_EQ(poly(1, 0), 0.0);
  // The flat top adds exactly 4 w b to Eq. 32.
  if (top.w > 0.0) {
    EXPECT_GT(area, 4.0 * top.w * top.b);
  }
}

TEST_P(WorkspaceChain, RandomPosturesStayInside) {
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(77 + static_cast<unsigned>(n_));
  std::uniform_real_distribution<double> U(-kPi, kPi);
  VecX q(m.N);
  for (int s = 0; s < 6000; ++s) {
    for (int i = 0; i < m.N; ++i) q(i) = U(rng);
    // Half the samples cover the whole phi_N circle (q_N in (-pi/c_N, pi/c_N]).
    if (s % 2 == 1) q(m.N - 1) /= m.c(m.N - 1);
    const Vec2 p = endA(m, q);
    ASSERT_TRUE(insideWorkspace(m, p)) << "sample " << s << " at " << p.transpose();
    ASSERT_LE(std::abs(p.y()), boundaryHeight(m, p.x()) + 1e-12 * scale_) << "sample " << s;
  }
}

TEST_P(WorkspaceChain, BoundaryPostureMapsOntoCurve) {
  const SymmetricModel& m = model_;
  const std::vector<bool> unflipped(static_cast<std::size_t>(m.N), false);
  std::mt19937_64 rng(5 + static_cast<unsigned>(n_));
  std::normal_distribution<double> G(0.0, 1.0);
  VecX q(m.N), dq(m.N);
  for (double lam : lambdaGrid()) {
    for (double sgn : {1.0, -1.0}) {
      const double L = sgn * lam;
      singularPosture(m, L, unflipped, q);
      const Vec2 p = endA(m, q), b = boundaryPoint(m, L);
      EXPECT_NEAR(p.x(), b.x(), 1e-12 * scale_) << "lambda " << L;
      EXPECT_NEAR(p.y(), b.y(), 1e-12 * scale_) << "lambda " << L;
      EXPECT_TRUE(insideWorkspace(m, p));
      // The boundary is locally maximal: perturbed postures stay inside.
      for (int r = 0; r < 20; ++r) {
        for (int i = 0; i < m.N; ++i) dq(i) = 1e-3 * G(rng);
        const Vec2 pp = endA(m, q + dq);
        EXPECT_TRUE(insideWorkspace(m, pp)) << "lambda " << L;
      }
    }
  }
}

/// Small chains only (N <= 2): uniform sampling gets near the boundary with probability ~ eps^N.
class WorkspaceSmallChain : public WorkspaceChain {};

TEST_P(WorkspaceSmallChain, BoundaryAttainedBySampling) {
  const SymmetricModel& m = model_;
  ASSERT_LE(m.N, 2);
  const double a = m.ellipseA();
  constexpr int kBins = 20;
  std::vector<double> ymax(kBins, 0.0);
  std::mt19937_64 rng(99 + static_cast<unsigned>(n_));
  std::uniform_real_distribution<double> U(-kPi, kPi);
  VecX q(m.N);
  for (int s = 0; s < 200000; ++s) {
    for (int i = 0; i < m.N; ++i) q(i) = U(rng);
    q(m.N - 1) /= m.c(m.N - 1);
    const Vec2 p = endA(m, q);
    const int bin = std::min(kBins - 1, static_cast<int>((p.x() - (m.l_star - a)) / (2.0 * a) * kBins));
    ymax[static_cast<std::size_t>(std::max(0, bin))] = std::max(ymax[static_cast<std::size_t>(std::max(0, bin))], std::abs(p.y()));
  }
  for (int k = 0; k < kBins; ++k) {
    const double x0 = m.l_star - a + 2.0 * a * k / kBins, x1 = x0 + 2.0 * a / kBins;
    // The height is non-increasing in |X - l*|: its sup over the bin is at the point nearest l*,
    // its inf at an end of the bin.
    const double h_sup = boundaryHeight(m, std::clamp(m.l_star, x0, x1));
    const double h_inf = std::min(boundaryHeight(m, x0), boundaryHeight(m, x1));
    const double y = ymax[static_cast<std::size_t>(k)];
    EXPECT_LE(y, h_sup + 1e-12 * scale_) << "bin " << k;
    EXPECT_GE(y, 0.97 * h_inf) << "bin " << k << ": the boundary is attained";
  }
}

TEST_P(WorkspaceChain, SupportFunctionAttainedByHillClimb) {
  // The workspace is convex (along the boundary dY/dX = -lambda decreases), so it is fixed by its
  // support function h(w) = max_q w . p_A(q). For w = (lambda, 1) the maximiser is the boundary
  // point of Eqs. 24-25: a derivative-free random search over q (independent of the closed form)
  // must approach lambda X_b + Y_b and never exceed it. Moves: single joints and single phi_k.
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(17 + static_cast<unsigned>(n_));
  std::normal_distribution<double> G(0.0, 1.0);
  std::uniform_real_distribution<double> U(-kPi, kPi);
  std::uniform_int_distribution<int> pick(0, m.N - 1);
  VecX q(m.N), trial(m.N);
  for (double lam : {-3.0, -0.4, 0.0, 0.25, 1.0, 4.0}) {
    const Vec2 pb = boundaryPoint(m, lam);
    const double support = lam * pb.x() + pb.y();
    for (int i = 0; i < m.N; ++i) q(i) = U(rng);
    auto F = [&](const VecX& v) {
      const Vec2 p = endA(m, v);
      return lam * p.x() + p.y();
    };
    double best = F(q);
    const int iters = 4000 * m.N;
    for (int it = 0; it < iters; ++it) {
      const double step = 1.0 * std::pow(1e-5, static_cast<double>(it) / iters);
      trial = q;
      const int k = pick(rng);
      const double delta = step * G(rng);
      if (it % 2 == 0) {
        trial(k) += delta;  // one joint: moves phi_1..phi_k together
      } else {              // one half-chain angle phi_k alone (q_k += delta, q_{k-1} -= delta)
        trial(k) += (k == m.N - 1) ? delta / m.c(k) : delta;
        if (k > 0) trial(k - 1) -= delta;
      }
      const double f = F(trial);
      ASSERT_LE(f, support + 1e-12 * scale_) << "lambda " << lam;
      if (f > best) {
        best = f;
        q = trial;
      }
    }
    EXPECT_GT(best, support - 1e-6 * scale_) << "lambda " << lam;
  }
}

TEST_P(WorkspaceChain, EllipseInsideWorkspace) {
  const SymmetricModel& m = model_;
  const Ellipse e = innerEllipse(m);
  EXPECT_DOUBLE_EQ(e.a, 0.5 * m.total_length - m.l_star);
  EXPECT_DOUBLE_EQ(e.b, m.Ml.sum());
  EXPECT_DOUBLE_EQ(e.centre_x, m.l_star);
  EXPECT_DOUBLE_EQ(e.area(), kPi * e.a * e.b);
  const Points2 poly = ellipsePolygon(e, 720);
  EXPECT_NEAR(polygonArea(poly) / e.area(), 1.0, 1e-4);
  for (Eigen::Index k = 0; k < poly.cols(); ++k) {
    EXPECT_TRUE(insideWorkspace(m, poly.col(k))) << "ellipse point " << k << " " << poly.col(k).transpose();
  }
  // The ellipse is the image of the postures with all phi_i equal (q_i = 0 for i < N).
  VecX q = VecX::Zero(m.N);
  for (double t : {0.3, 1.2, 2.5, -0.8}) {
    q(m.N - 1) = t / m.c(m.N - 1);
    const Vec2 p = endA(m, q);
    EXPECT_NEAR(p.x(), e.centre_x + e.a * std::cos(t), 1e-13 * scale_);
    EXPECT_NEAR(p.y(), e.b * std::sin(t), 1e-13 * scale_);
  }
  const WorkspaceSummary s = summarizeWorkspace(m);
  EXPECT_DOUBLE_EQ(s.area, workspaceArea(m));
  EXPECT_DOUBLE_EQ(s.ellipse_area, e.area());
  EXPECT_DOUBLE_EQ(s.ellipse_ratio, e.area() / s.area);
  EXPECT_GE(s.ellipse_ratio, kPi / 4.0 - 1e-12);
  EXPECT_LE(s.ellipse_ratio, 1.0 + 1e-9);
  if (m.N == 1) {
    EXPECT_NEAR(s.ellipse_ratio, 1.0, 1e-10) << "N = 1: the boundary is the ellipse";
  }
  EXPECT_DOUBLE_EQ(s.x_min, m.l_star - e.a);
  EXPECT_DOUBLE_EQ(s.x_max, m.l_star + e.a);
  EXPECT_NEAR(s.y_max, boundaryHeight(m, m.l_star), 1e-14 * scale_);
  EXPECT_NEAR(s.y_max, e.b, 1e-11 * scale_);
}

TEST_P(WorkspaceChain, DockingMeasure) {
  const SymmetricModel& m = model_;
  const Ellipse e = innerEllipse(m);
  EXPECT_DOUBLE_EQ(dockingMeasure(m, Vec2(m.l_star, 0.0)), 1.0);
  EXPECT_DOUBLE_EQ(dockingMeasure(m, Vec2(-m.l_star, 0.0)), 1.0);
  EXPECT_TRUE(insideEllipse(m, Vec2(m.l_star, 0.0)));
  for (int k = 0; k < 64; ++k) {
    const double t = 2.0 * kPi * (k + 0.25) / 64;
    const Vec2 on(e.centre_x + e.a * std::cos(t), e.b * std::sin(t));
    if (on.x() < 0.0) continue;  // D uses |X_t|: for X < 0 it measures end B's ellipse
    EXPECT_NEAR(dockingMeasure(m, on), 0.0, 1e-12);
    const Vec2 out(e.centre_x + 1.01 * e.a * std::cos(t), 1.01 * e.b * std::sin(t));
    if (out.x() >= 0.0) {
      EXPECT_LT(dockingMeasure(m, out), 0.0);
      EXPECT_FALSE(insideEllipse(m, out));
    }
    const Vec2 in(e.centre_x + 0.99 * e.a * std::cos(t), 0.99 * e.b * std::sin(t));
    if (in.x() >= 0.0) {
      EXPECT_TRUE(insideEllipse(m, in));
    }
  }
  // Mirror: end B's ellipse.
  EXPECT_NEAR(dockingMeasure(m, Vec2(-(m.l_star + 0.5 * e.a), 0.3 * e.b)), dockingMeasure(m, Vec2(m.l_star + 0.5 * e.a, 0.3 * e.b)), 1e-15);
  // Inside the ellipse (X >= 0) implies inside the workspace; the converse fails near the tips.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> UX(0.0, m.l_star + 1.1 * e.a), UY(-1.1 * e.b, 1.1 * e.b);
  int in_ellipse = 0, in_ws_only = 0;
  for (int s = 0; s < 4000; ++s) {
    const Vec2 t(UX(rng), UY(rng));
    if (insideEllipse(m, t)) {
      ++in_ellipse;
      EXPECT_TRUE(insideWorkspace(m, t)) << t.transpose();
    } else if (insideWorkspace(m, t)) {
      ++in_ws_only;
    }
  }
  EXPECT_GT(in_ellipse, 0);
  if (m.N > 1 && summarizeWorkspace(m).ellipse_ratio < 0.999) {
    EXPECT_GT(in_ws_only, 0);
  }
  // Outside the X range and above the height: outside the workspace.
  EXPECT_FALSE(insideWorkspace(m, Vec2(m.l_star + e.a * 1.001, 0.0)));
  EXPECT_FALSE(insideWorkspace(m, Vec2(m.l_star, e.b * 1.001)));
  EXPECT_TRUE(insideWorkspace(m, Vec2(m.l_star + e.a, 0.0)));
  EXPECT_TRUE(insideWorkspace(m, Vec2(m.l_star, e.b)));
}

std::string paramName(const ::testing::TestParamInfo<Param>& info) {
  return std::string(distName(std::get<1>(info.param))) + "_n" + std::to_string(std::get<0>(info.param));
}

INSTANTIATE_TEST_SUITE_P(Chains, WorkspaceChain,
                         ::testing::Combine(::testing::Values(2, 3, 4, 5, 12, 41),
                                            ::testing::Values(Dist::Homogeneous, Dist::Table1, Dist::Random,
                                                              Dist::Concentrated)),
                         paramName);
INSTANTIATE_TEST_SUITE_P(SmallChains, WorkspaceSmallChain,
                         ::testing::Combine(::testing::Values(2, 3, 4, 5),
                                            ::testing::Values(Dist::Homogeneous, Dist::Table1, Dist::Random,
                                                              Dist::Concentrated)),
                         paramName);

// ---- closed forms (Eqs. 26-30) ----

TEST(WorkspaceClosedForm, Eq26HomogeneousTwoLinks) {
  const SymmetricModel m = makeSymmetricModel(homogeneous(2));
  ASSERT_NEAR(m.M(0), 0.5, 1e-15);
  for (double lam : lambdaGrid()) {
    const Vec2 p = boundaryPointNormalised(m, lam);
    EXPECT_NEAR(p.x() * p.x() + 4.0 * p.y() * p.y(), 1.0, 1e-14) << lam;
  }
  const double half = 0.5 * m.total_length;
  EXPECT_NEAR(workspaceArea(m), kPi * 1.0 * 0.5 * half * half, 1e-12);
  for (int k = 1; k < 100; ++k) {
    const double x = -1.0 + 2.0 * k / 100.0;
    EXPECT_NEAR(2.0 * boundaryHeight(m, half * x) / m.total_length, 0.5 * std::sqrt(1.0 - x * x), 1e-14);
  }
}

TEST(WorkspaceClosedForm, Eq27HomogeneousOddMiddleHinges) {
  for (int N : {1, 2, 3, 5, 20}) {
    const double Nd = N;
    ChainModel c;
    c.links = {Link{Nd, Nd, Nd, 0.5, 0.0}, Link{1.0, 1.0, 1.0, 0.5, 0.0}, Link{Nd, Nd, Nd, 0.5, 0.0}};
    const SymmetricModel m = makeSymmetricModel(c);
    const double x0 = 1.0 / (2 * Nd + 1), ax = 2 * Nd / (2 * Nd + 1), by = 2 * Nd * (Nd + 1) / ((2 * Nd + 1) * (2 * Nd + 1));
    for (double lam : lambdaGrid()) {
      const Vec2 p = boundaryPointNormalised(m, lam);
      const double u = (p.x() - x0) / ax, v = p.y() / by;
      EXPECT_NEAR(u * u + v * v, 1.0, 1e-13) << "N " << N << " lambda " << lam;
    }
    const double half = 0.5 * m.total_length;
    EXPECT_NEAR(workspaceArea(m) / (half * half), kPi * ax * by, 1e-12 * kPi * ax * by);
    const Ellipse e = innerEllipse(m);
    EXPECT_NEAR(e.centre_x / half, x0, 1e-15);
    EXPECT_NEAR(e.a / half, ax, 1e-15);
    EXPECT_NEAR(e.b / half, by, 1e-15);
  }
}

/// Largest deviation of the normalised boundary of the homogeneous even chain n = 2N from Eq. 28.
double eq28Error(int N) {
  const SymmetricModel m = makeSymmetricModel(homogeneous(2 * N, 1.0));
  double err = 0.0;
  for (double lam : {1e-4, 1e-3, 3e-3, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0}) {
    const Vec2 p = boundaryPointNormalised(m, lam);
    const double x = lam * std::asinh(1.0 / lam);
    const double y = 0.5 * lam * (std::cosh(x / lam) - x);
    err = std::max(err, std::hypot(p.x() - x, p.y() - y));
  }
  return err;
}

TEST(WorkspaceClosedForm, Eq28InfiniteChainLimit) {
  const double e50 = eq28Error(50), e500 = eq28Error(500);
  EXPECT_LT(e50, 1.0 / 50);
  EXPECT_LT(e500, 1.0 / 500);
  // The error shrinks like 1/N (largest near lambda ~ 1/N, where the sum over links resolves
  // the integrand poorly): N * error stays of order 0.1.
  EXPECT_GT(e50 / e500, 5.0);
  EXPECT_LT(e50 / e500, 20.0);
  // Area. The string limit of Eq. 28, sampled densely, has the normalised area pi^2 / 6 (checked
  // to 30 digits by independent quadrature); the chains converge to it.
  const int K = 20000;
  Points2 s(2, 4 * K);
  for (int k = 0; k < K; ++k) {
    const double t = 0.5 * kPi * (1.0 - (k + 0.5) / K), lam = std::tan(t);
    const double x = lam * std::asinh(1.0 / lam), y = 0.5 * lam * (std::cosh(x / lam) - x);
    s.col(k) = Vec2(x, y);
    s.col(2 * K - 1 - k) = Vec2(-x, y);
    s.col(2 * K + k) = Vec2(-x, -y);
    s.col(4 * K - 1 - k) = Vec2(x, -y);
  }
  const double string_area = kPi * kPi / 6.0;
  EXPECT_NEAR(polygonArea(s), string_area, 1e-6);
  double prev_err = 1.0;
  for (int N : {5, 50, 500}) {
    const SymmetricModel m = makeSymmetricModel(homogeneous(2 * N, 1.0));
    const double half = 0.5 * m.total_length;
    const double area = workspaceArea(m) / (half * half);
    EXPECT_NEAR(polygonArea(workspaceBoundary(m, 2000)) / (half * half) / area, 1.0, 1e-6) << N;
    const double err = std::abs(area - string_area);
    EXPECT_LT(err, prev_err / 10.0) << N;
    prev_err = err;
  }
  EXPECT_LT(prev_err, 1e-5);
}

/// Normalised radius deviation from the unit circle (Eq. 29) for mass concentrated in the middle.
double eq29Deviation(int n, double delta) {
  ChainModel c;
  c.links.assign(static_cast<std::size_t>(n), Link{1.0, delta, delta, 0.5, 0.0});
  if (n % 2 == 0) {
    c.links[static_cast<std::size_t>(n / 2 - 1)].mass = 1.0;
    c.links[static_cast<std::size_t>(n / 2)].mass = 1.0;
  } else {
    c.links[static_cast<std::size_t>(n / 2)].mass = 2.0;
  }
  const SymmetricModel m = makeSymmetricModel(c);
  double dev = 0.0;
  for (double lam : lambdaGrid()) {
    const Vec2 p = boundaryPointNormalised(m, lam);
    dev = std::max(dev, std::abs(p.norm() - 1.0));
  }
  return dev;
}

TEST(WorkspaceClosedForm, Eq29MassAtMiddleApproachesCircle) {
  for (int parity : {0, 1}) {
    const double d1 = eq29Deviation(20 + parity, 1e-3), d2 = eq29Deviation(200 + parity, 1e-5),
                 d3 = eq29Deviation(2000 + parity, 1e-7);
    EXPECT_LT(d2, d1 / 5.0);
    EXPECT_LT(d3, d2 / 5.0);
    EXPECT_LT(d3, 2e-3);
  }
}

TEST(WorkspaceClosedForm, Eq30MassAtEndsApproachesSegment) {
  for (int parity : {0, 1}) {
    double prev = 1.0;
    for (auto [N, delta] : {std::pair{10, 1e-3}, std::pair{100, 1e-5}, std::pair{1000, 1e-7}}) {
      const int n = 2 * N + parity;
      ChainModel c;
      c.links.assign(static_cast<std::size_t>(n), Link{1.0, delta, delta, 0.5, 0.0});
      c.links.front().mass = 1.0;
      c.links.back().mass = 1.0;
      const SymmetricModel m = makeSymmetricModel(c);
      const WorkspaceSummary s = summarizeWorkspace(m);
      const double half = 0.5 * m.total_length;
      const double ymax = s.y_max / half;
      EXPECT_LT(ymax, prev / 5.0);
      EXPECT_LT(ymax, 1.0 / N);
      EXPECT_NEAR(s.x_max / half, 1.0, 1e-12);
      EXPECT_NEAR(s.x_min / half, parity ? -1.0 + 4.0 * m.l_star / m.total_length : -1.0, 1e-12);
      EXPECT_LT(s.area / (half * half), 4.0 * ymax);
      prev = ymax;
    }
  }
}

// ---- M_i = 0: the flat top ----

/// Even chain, all mass in the middle pair, its CoM at the pair's outer ends: s_N = 0 -> M_N = 0.
SymmetricModel flatTopModel(int n, double com_a = 0.0) {
  ChainModel c;
  c.links.assign(static_cast<std::size_t>(n), Link{0.25, 1e-3, 1e-5, 0.5, 0.0});
  c.links[static_cast<std::size_t>(n / 2 - 1)] = Link{0.4, 1.0, 0.01, com_a, 0.0};
  c.links[static_cast<std::size_t>(n / 2)] = Link{0.4, 1.0, 0.01, 1.0 - com_a, 0.0};
  return makeSymmetricModel(c);
}

TEST(WorkspaceFlatTop, AreaAndCorners) {
  for (int n : {4, 6, 12}) {
    const SymmetricModel m = flatTopModel(n);
    ASSERT_LE(m.M(m.N - 1), kFlatTopM);
    const Top top = topOf(m);
    ASSERT_DOUBLE_EQ(top.w, 0.4);
    const double area = workspaceArea(m);
    ASSERT_TRUE(std::isfinite(area));
    const Points2 poly = workspaceBoundary(m, 4000);
    EXPECT_NEAR(polygonArea(poly) / area, 1.0, 1e-6);
    // Eq. 32 alone (the same model with the flat-top link removed from the sums) misses 4 w b.
    SymmetricModel no_top = m;  // a copy whose flat-top link has zero length contributes nothing
    no_top.l(m.N - 1) = 0.0;
    no_top.total_length -= 2.0 * 0.4;
    EXPECT_NEAR(area - workspaceArea(no_top), 4.0 * top.w * top.b, 1e-10 * area);
    for (double f : {-1.0, -0.5, 0.0, 0.5, 1.0}) EXPECT_NEAR(boundaryHeight(m, f * top.w), top.b, 1e-15);
    EXPECT_LT(boundaryHeight(m, 1.0001 * top.w), top.b);
    // The corners are vertices.
    int corners = 0;
    for (Eigen::Index k = 0; k < poly.cols(); ++k) {
      if (std::abs(poly(1, k)) == top.b && std::abs(std::abs(poly(0, k)) - top.w) < 1e-15) ++corners;
    }
    EXPECT_EQ(corners, 4);
  }
}

TEST(WorkspaceFlatTop, ContinuousInTinyM) {
  // M_N = s_N rho_N small but positive: the curve rises over lambda ~ M_N; the area converges to
  // the flat-top value (difference of order M_N).
  const SymmetricModel m0 = flatTopModel(6);
  const double a0 = workspaceArea(m0);
  double prev = 1.0;
  for (double com : {1e-2, 1e-4, 1e-6, 1e-8}) {
    const SymmetricModel m = flatTopModel(6, com);
    ASSERT_GT(m.M(m.N - 1), kFlatTopM);
    const double a = workspaceArea(m);
    EXPECT_NEAR(polygonArea(workspaceBoundary(m, 4000)) / a, 1.0, 1e-6) << com;
    const double rel = std::abs(a - a0) / a0;
    EXPECT_LT(rel, 10.0 * com) << com;
    EXPECT_LT(rel, prev);
    prev = rel;
  }
}

TEST(WorkspaceFlatTop, DegenerateSegment) {
  // n = 2 with the CoMs at the outer ends: M_1 = 0, the workspace is the segment Y = 0.
  ChainModel c;
  c.links = {Link{0.3, 1.0, 0.01, 0.0, 0.0}, Link{0.3, 1.0, 0.01, 1.0, 0.0}};
  const SymmetricModel m = makeSymmetricModel(c);
  ASSERT_LE(m.M(0), kFlatTopM);
  EXPECT_EQ(workspaceArea(m), 0.0);
  EXPECT_EQ(boundaryHeight(m, 0.1), 0.0);
  const Points2 poly = workspaceBoundary(m, 50);
  ASSERT_EQ(poly.cols(), 2);
  EXPECT_TRUE(poly.allFinite());
  EXPECT_DOUBLE_EQ(poly(0, 0), 0.3);
  EXPECT_DOUBLE_EQ(poly(0, 1), -0.3);
  EXPECT_NEAR(polygonArea(poly), 0.0, 1e-15);
  const WorkspaceSummary s = summarizeWorkspace(m);
  EXPECT_EQ(s.ellipse_ratio, 0.0);
  EXPECT_DOUBLE_EQ(dockingMeasure(m, Vec2(0.0, 0.0)), 1.0);
  EXPECT_EQ(dockingMeasure(m, Vec2(0.0, 0.1)), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(insideWorkspace(m, Vec2(0.2, 0.0)));
  EXPECT_FALSE(insideWorkspace(m, Vec2(0.2, 1e-6)));
}

// ---- helpers ----

TEST(WorkspaceHelpers, PolygonAreaAndValidation) {
  Points2 sq(2, 4);
  sq << 0, 2, 2, 0, 0, 0, 3, 3;
  EXPECT_DOUBLE_EQ(polygonArea(sq), 6.0);
  EXPECT_DOUBLE_EQ(polygonArea(sq.rowwise().reverse()), -6.0);
  EXPECT_EQ(polygonArea(Points2(2, 2)), 0.0);
  const SymmetricModel m = makeSymmetricModel(homogeneous(4));
  EXPECT_THROW(workspaceBoundary(m, 1), std::invalid_argument);
  EXPECT_THROW(ellipsePolygon(innerEllipse(m), 2), std::invalid_argument);
}

TEST(WorkspaceHelpers, Table1Numbers) {
  ChainModel chain;
  chain.links = {{0.3, 1.235, 0.0272, 0.410, 0.02}, {0.3, 1.011, 0.0232, 0.5, 0.02},
                 {0.3, 1.168, 0.0255, 0.5, 0.02}, {0.3, 1.182, 0.0263, 0.573, 0.02}};
  const SymmetricModel m = makeSymmetricModel(chain);
  const WorkspaceSummary s = summarizeWorkspace(m);
  EXPECT_NEAR(s.ellipse_area, kPi * 0.6 * 0.279374, 1e-6);
  EXPECT_DOUBLE_EQ(s.x_max, 0.6);
  EXPECT_DOUBLE_EQ(s.x_min, -0.6);
  EXPECT_NEAR(s.y_max, 0.279374, 1e-6);
  // The paper's claim: the ellipse is a good, conservative approximation of the workspace.
  EXPECT_GT(s.ellipse_ratio, 0.9);
  EXPECT_LT(s.ellipse_ratio, 1.0);
  EXPECT_NEAR(polygonArea(workspaceBoundary(m, 4000)) / s.area, 1.0, 1e-7);
}

}  // namespace
