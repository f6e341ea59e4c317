// Tests of the singular set of J_v and its classification (docs/physics.md §6, paper Eqs. 34-39).
#include "kinematics/singularity.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "chains.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <new>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

using namespace symdock;
using symdock::testing::Dist;
using symdock::testing::distName;
using symdock::testing::makeChain;

// Counting global operator new (not under AddressSanitizer, which owns the allocator): the hot-path
// functions must not allocate. Eigen's own heap storage goes through malloc and is not counted;
// the functions tested use only fixed-size Eigen types.
#ifndef __SANITIZE_ADDRESS__
#define SYMDOCK_COUNT_ALLOCATIONS 1
namespace {
long g_allocations = 0;
}  // namespace
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
// GCC flags free() inside a replaced operator delete as mismatched (a false positive for a
// replacement pair built on malloc/free).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#endif

namespace {

constexpr double kPi = std::numbers::pi;


/// q from half-chain angles phi without wrapping (independent of singularPosture): Eqs. 5-9 inverted.
VecX qFromPhi(const SymmetricModel& model, const VecX& phi) {
  VecX q(model.N);
  q(model.N - 1) = phi(model.N - 1) / model.c(model.N - 1);
  for (int i = 0; i + 1 < model.N; ++i) q(i) = phi(i) - phi(i + 1);
  return q;
}

double smallestSingularValue(const PlanarJacobian& J) {
  const MatX Jd = J;
  Eigen::JacobiSVD<MatX> svd(Jd);
  const auto& s = svd.singularValues();
  return s.size() < 2 ? 0.0 : s(1);
}

using Param = std::tuple<int, Dist>;

class SingularityChain : public ::testing::TestWithParam<Param> {
 protected:
  void SetUp() override {
    n_ = std::get<0>(GetParam());
    model_ = makeSymmetricModel(makeChain(n_, std::get<1>(GetParam()), 2000));
    scale_ = model_.total_length;
    flat_top_ = (model_.M.array() <= kFlatTopM).any();
  }
  int n_ = 0;
  SymmetricModel model_;
  double scale_ = 1.0;
  bool flat_top_ = false;
};

const std::vector<double> kLambdas{-50.0, -3.0, -0.7, -0.1, 0.05, 0.4, 2.0, 20.0};

TEST_P(SingularityChain, BranchPosturesAreSingular) {
  const SymmetricModel& m = model_;
  const std::size_t N = static_cast<std::size_t>(m.N);
  std::vector<std::vector<bool>> patterns{std::vector<bool>(N, false), std::vector<bool>(N, true)};
  for (auto& p : foldPatterns(m, 64)) patterns.push_back(p);
  SymmetricData data(m);
  VecX q(m.N);
  for (std::size_t k = 0; k < patterns.size(); ++k) {
    const auto& f = patterns[k];
    const bool mixed = k >= 2;
    for (double lam : kLambdas) {
      singularPosture(m, lam, f, q);
      ASSERT_TRUE(q.allFinite());
      for (int i = 0; i + 1 < m.N; ++i) {
        EXPECT_GT(q(i), -kPi);
        EXPECT_LE(q(i), kPi);
      }
      EXPECT_LE(std::abs(q(m.N - 1) * m.c(m.N - 1)), kPi);
      computeJacobian(m, data, q);
      // Eq. 39 holds: M_i cos phi_i = lambda sin phi_i for every link.
      for (int i = 0; i < m.N; ++i) {
        const double Mi = m.M(i) <= kFlatTopM ? 0.0 : m.M(i);
        EXPECT_NEAR(Mi * data.cos_phi(i), lam * data.sin_phi(i), 1e-13 * (1.0 + std::abs(lam)));
      }
      // det(J J^T) ~ 0 (Eq. 35 corrected), three ways, and w = (lambda, 1) annihilates J_v.
      const PlanarJacobian& J = data.J_v;
      const double gscale = J.row(0).squaredNorm() * J.row(1).squaredNorm();
      EXPECT_LE(std::abs(Mat2(J * J.transpose()).determinant()), 1e-12 * gscale + 1e-300);
      EXPECT_LE(std::abs(jacobianDeterminant(data)), 1e-12 * gscale + 1e-300);
      EXPECT_LE(smallestSingularValue(J), 1e-12 * scale_);
      const Vec2 w = Vec2(lam, 1.0).normalized();
      EXPECT_LE((w.transpose() * J).norm(), 1e-13 * scale_);

      const SingularityInfo info = classifySingularity(m, q);
      EXPECT_LE(info.sigma_min, 1e-12 * scale_);
      EXPECT_LE(info.det, 1e-24 * std::pow(scale_, 4));
      EXPECT_NEAR(info.lambda, lam, 1e-8 * (1.0 + lam * lam)) << "pattern " << k << " lambda " << lam;
      const SingularityInfo info_d = classifySingularity(m, data);
      EXPECT_EQ(info_d.kind, info.kind);

      const Vec2 p = endA(m, q);
      const double h = boundaryHeight(m, p.x());
      if (!mixed) {
        EXPECT_EQ(info.kind, SingularityKind::BoundaryBranch) << toString(info.kind) << " lambda " << lam;
        EXPECT_TRUE(isOnBoundary(info.kind));
        // On the boundary: all unflipped -> upper branch, all flipped -> lower branch.
        EXPECT_TRUE(insideWorkspace(m, p));
        EXPECT_NEAR(std::abs(p.y()), h, 1e-12 * scale_ * (1.0 + std::abs(lam)));
        EXPECT_EQ(p.y() > 0.0, k == 0);
      } else {
        EXPECT_EQ(info.kind, SingularityKind::InteriorFold) << toString(info.kind) << " pattern " << k << " lambda " << lam;
        EXPECT_FALSE(isOnBoundary(info.kind));
        // Strictly inside, by a margin (h - |Y| >= lambda-independent fraction of the shortest flipped link).
        EXPECT_LT(std::abs(p.y()), h - 1e-6 * scale_) << "pattern " << k << " lambda " << lam << " at " << p.transpose();
      }
      EXPECT_TRUE(isSingular(info.kind));
    }
  }
}

TEST_P(SingularityChain, FoldImageMatchesPostures) {
  const SymmetricModel& m = model_;
  const std::size_t N = static_cast<std::size_t>(m.N);
  std::vector<std::vector<bool>> patterns{std::vector<bool>(N, false)};
  for (auto& p : foldPatterns(m, 8)) patterns.push_back(p);
  const int samples = 41;
  VecX q(m.N);
  for (const auto& f : patterns) {
    const Points2 img = foldImage(m, f, samples);
    ASSERT_EQ(img.cols(), samples);
    for (int k = 0; k < samples; ++k) {
      const double lam = std::tan(-0.5 * kPi + kPi * (k + 0.5) / samples);
      singularPosture(m, lam, f, q);
      const Vec2 p = endA(m, q);
      EXPECT_NEAR(img(0, k), p.x(), 1e-12 * scale_);
      EXPECT_NEAR(img(1, k), p.y(), 1e-12 * scale_);
      EXPECT_TRUE(insideWorkspace(m, img.col(k)));
    }
  }
  // All unflipped: the image is the upper boundary (Eqs. 24-25), both halves.
  const Points2 top = foldImage(m, patterns[0], 101);
  for (int k = 0; k < 101; ++k) {
    const double lam = std::tan(-0.5 * kPi + kPi * (k + 0.5) / 101);
    const Vec2 b = boundaryPoint(m, lam);
    EXPECT_NEAR(top(0, k), b.x(), 1e-12 * scale_);
    EXPECT_NEAR(top(1, k), b.y(), 1e-12 * scale_);
  }
  EXPECT_THROW(foldImage(m, std::vector<bool>(N + 1, false), 10), std::invalid_argument);
  EXPECT_THROW(foldImage(m, patterns[0], 0), std::invalid_argument);
  EXPECT_THROW(singularPosture(m, std::nan(""), patterns[0], q), std::invalid_argument);
}

TEST_P(SingularityChain, RandomPosturesAreRegular) {
  const SymmetricModel& m = model_;
  std::mt19937_64 rng(31 + static_cast<unsigned>(n_));
  std::uniform_real_distribution<double> U(-kPi, kPi);
  SymmetricData data(m);
  VecX q(m.N);
  for (int s = 0; s < 1000; ++s) {
    for (int i = 0; i < m.N; ++i) q(i) = U(rng);
    computeJacobian(m, data, q);
    const PlanarJacobian& J = data.J_v;
    const double det_eigen = Mat2(J * J.transpose()).determinant();
    const double gscale = J.row(0).squaredNorm() * J.row(1).squaredNorm();
    const SingularityInfo info = classifySingularity(m, q);
    // The det formula of Eq. 35 (corrected) against Eigen's determinant, and ours.
    EXPECT_NEAR(jacobianDeterminant(data), det_eigen, 1e-12 * gscale);
    EXPECT_NEAR(info.det, det_eigen, 1e-12 * gscale);
    EXPECT_NEAR(info.sigma_min, smallestSingularValue(J), 1e-12 * scale_);
    if (m.N == 1) {
      // 2 x 1 Jacobian: every posture is singular, and on the elliptic boundary curve.
      EXPECT_TRUE(isOnBoundary(info.kind)) << toString(info.kind);
      EXPECT_LE(info.sigma_min, 1e-14 * scale_);
    } else {
      ASSERT_EQ(info.kind, SingularityKind::Regular) << "sample " << s << " sigma_min " << info.sigma_min;
      EXPECT_GT(info.det, 0.0);
      EXPECT_GT(det_eigen, 0.0);
    }
    EXPECT_EQ(classifySingularity(m, data).kind, info.kind);
  }
  EXPECT_THROW(classifySingularity(m, VecX::Zero(m.N + 1)), std::invalid_argument);
}

TEST_P(SingularityChain, SpecialPostures) {
  const SymmetricModel& m = model_;
  const double a = m.ellipseA(), b = m.ellipseB();
  auto classify = [&](const VecX& phi) {
    const VecX q = qFromPhi(m, phi);
    return std::pair{classifySingularity(m, q), endA(m, q)};
  };
  VecX phi(m.N);
  // J_X = 0 (Eq. 37): all phi_i = 0 -> the tip X = l* + a; all pi -> X = l* - a.
  phi.setZero();
  auto [s0, p0] = classify(phi);
  EXPECT_EQ(s0.kind, SingularityKind::StretchedBoundary) << toString(s0.kind);
  EXPECT_NEAR(p0.x(), m.l_star + a, 1e-13 * scale_);
  EXPECT_NEAR(p0.y(), 0.0, 1e-13 * scale_);
  EXPECT_TRUE(std::isinf(s0.lambda));
  phi.setConstant(kPi);
  auto [s1, p1] = classify(phi);
  EXPECT_EQ(s1.kind, SingularityKind::StretchedBoundary) << toString(s1.kind);
  EXPECT_NEAR(p1.x(), m.l_star - a, 1e-13 * scale_);
  // J_Y = 0 (Eq. 38): all phi_i = pi/2 -> the top (l*, b); all -pi/2 -> the bottom.
  phi.setConstant(0.5 * kPi);
  auto [s2, p2] = classify(phi);
  EXPECT_EQ(s2.kind, SingularityKind::VerticalBoundary) << toString(s2.kind);
  EXPECT_NEAR(p2.x(), m.l_star, 1e-13 * scale_);
  EXPECT_NEAR(p2.y(), b, 1e-13 * scale_);
  EXPECT_NEAR(s2.lambda, 0.0, 1e-12);
  phi.setConstant(-0.5 * kPi);
  EXPECT_EQ(classify(phi).first.kind, SingularityKind::VerticalBoundary);
  if (m.N >= 2) {
    // Mixed 0 / pi: folded, inside (Y = 0, |X - l*| < a).
    for (int i = 0; i < m.N; ++i) phi(i) = (i % 2 == 0) ? 0.0 : kPi;
    auto [s3, p3] = classify(phi);
    EXPECT_EQ(s3.kind, SingularityKind::StretchedInterior) << toString(s3.kind);
    EXPECT_LT(std::abs(p3.x() - m.l_star), a - 1e-3 * scale_);
    EXPECT_LT(std::abs(p3.y()), boundaryHeight(m, p3.x()) - 1e-3 * b);
    phi(0) = kPi;
    phi(m.N - 1) = 0.0;
    EXPECT_EQ(classify(phi).first.kind, SingularityKind::StretchedInterior);
    // Mixed +-pi/2 (on links with M_i > 0): inside, X = l*, |Y| < b.
    for (int i = 0; i < m.N; ++i) phi(i) = (i == 1) ? -0.5 * kPi : 0.5 * kPi;
    auto [s4, p4] = classify(phi);
    if (m.M(1) > kFlatTopM) {
      EXPECT_EQ(s4.kind, SingularityKind::VerticalInterior) << toString(s4.kind);
      EXPECT_LT(std::abs(p4.y()), b - 1e-3 * b);
    } else {
      EXPECT_EQ(s4.kind, SingularityKind::VerticalBoundary) << "link 2 has M = 0: it is free on the flat top";
    }
    // A regular posture nearby.
    phi.setLinSpaced(m.N, 0.3, 1.4);
    EXPECT_EQ(classify(phi).first.kind, SingularityKind::Regular);
  }
  if (flat_top_) {
    // The flat top: links with M_i > 0 vertical, the M_i = 0 link anywhere -> J_Y = 0, on the boundary.
    for (double t : {0.0, 0.7, -2.0, kPi}) {
      for (int i = 0; i < m.N; ++i) phi(i) = m.M(i) <= kFlatTopM ? t : 0.5 * kPi;
      auto [s5, p5] = classify(phi);
      EXPECT_EQ(s5.kind, SingularityKind::VerticalBoundary) << toString(s5.kind) << " t " << t;
      EXPECT_NEAR(p5.y(), boundaryHeight(m, p5.x()), 1e-13 * scale_);
      EXPECT_TRUE(insideWorkspace(m, p5));
    }
  }
}

TEST_P(SingularityChain, FoldPatterns) {
  const SymmetricModel& m = model_;
  const auto pats = foldPatterns(m, 64);
  const int N = m.N;
  if (N == 1) {
    EXPECT_TRUE(pats.empty()) << "N = 1 has no fold";
    return;
  }
  const std::size_t full = (std::size_t{1} << (N - 1)) - 1;
  if (full <= 64) {
    EXPECT_EQ(pats.size(), full);
  } else {
    EXPECT_EQ(pats.size(), 64u);
    // Deterministic: the single-link flips of links 2..N come first.
    for (int k = 1; k < N && k <= 64; ++k) {
      std::vector<bool> single(static_cast<std::size_t>(N), false);
      single[static_cast<std::size_t>(k)] = true;
      EXPECT_EQ(pats[static_cast<std::size_t>(k - 1)], single);
    }
    EXPECT_EQ(pats, foldPatterns(m, 64));
    EXPECT_EQ(foldPatterns(m, 10).size(), 10u);
  }
  std::set<std::vector<bool>> seen;
  for (const auto& p : pats) {
    ASSERT_EQ(p.size(), static_cast<std::size_t>(N));
    EXPECT_FALSE(p[0]) << "canonical modulo the global flip";
    EXPECT_TRUE(std::find(p.begin(), p.end(), true) != p.end()) << "mixed";
    EXPECT_TRUE(seen.insert(p).second) << "distinct";
  }
  EXPECT_TRUE(foldPatterns(m, 0).empty());
}

std::string paramName(const ::testing::TestParamInfo<Param>& info) {
  return std::string(distName(std::get<1>(info.param))) + "_n" + std::to_string(std::get<0>(info.param));
}

INSTANTIATE_TEST_SUITE_P(Chains, SingularityChain,
                         ::testing::Combine(::testing::Values(2, 3, 4, 5, 12, 41),
                                            ::testing::Values(Dist::Homogeneous, Dist::Table1, Dist::Random,
                                                              Dist::Concentrated)),
                         paramName);

TEST(Singularity, HotPathsDoNotAllocate) {
#ifndef SYMDOCK_COUNT_ALLOCATIONS
  GTEST_SKIP() << "allocation counting is disabled under AddressSanitizer";
#else
  for (int n : {4, 5, 12, 41}) {
    const SymmetricModel m = makeSymmetricModel(makeChain(n, Dist::Table1, 2000));
    VecX q = VecX::LinSpaced(m.N, -1.0, 2.0);
    SymmetricData data(m);
    computeJacobian(m, data, q);
    const std::vector<bool> flipped(static_cast<std::size_t>(m.N), false);
    double sink = 0.0;
    const long before = g_allocations;
    for (int k = 0; k < 100; ++k) {
      const double X = m.l_star + (k - 50) * 0.02 * m.ellipseA();
      sink += boundaryHeight(m, X);
      sink += dockingMeasure(m, Vec2(X, 0.1));
      sink += insideWorkspace(m, Vec2(X, 0.1)) ? 1.0 : 0.0;
      sink += insideEllipse(m, Vec2(X, 0.1)) ? 1.0 : 0.0;
      sink += boundaryPoint(m, 0.1 * k).x();
      sink += classifySingularity(m, q).det;
      sink += classifySingularity(m, data).sigma_min;
      singularPosture(m, 0.1 * k - 3.0, flipped, q);
    }
    EXPECT_EQ(g_allocations - before, 0) << "n " << n;
    EXPECT_TRUE(std::isfinite(sink));
    const long before_patterns = g_allocations;
    EXPECT_FALSE(foldPatterns(m, 4).empty());
    EXPECT_GT(g_allocations, before_patterns) << "the counter works";
  }
#endif
}

TEST(Singularity, EvenMiddleJointUnwrapped) {
  // Even chain: q_N = 2 phi_N. The upper-left boundary needs phi_N in (pi/2, pi), i.e. q_N beyond
  // pi; wrapping q_N to (-pi, pi] would move phi_N by pi and leave the branch.
  ChainModel c;
  c.links.assign(4, Link{0.3, 1.0, 0.0075, 0.5, 0.0});
  const SymmetricModel m = makeSymmetricModel(c);
  VecX q(2);
  singularPosture(m, -0.5, {false, false}, q);
  EXPECT_GT(q(1), kPi);
  const Vec2 p = endA(m, q), b = boundaryPoint(m, -0.5);
  EXPECT_NEAR(p.x(), b.x(), 1e-14);
  EXPECT_NEAR(p.y(), b.y(), 1e-14);
  EXPECT_LT(p.x(), 0.0);
}

TEST(Singularity, Table1InitialPostureIsRegular) {
  ChainModel chain;
  chain.links = {{0.3, 1.235, 0.0272, 0.410, 0.02}, {0.3, 1.011, 0.0232, 0.5, 0.02},
                 {0.3, 1.168, 0.0255, 0.5, 0.02}, {0.3, 1.182, 0.0263, 0.573, 0.02}};
  const SymmetricModel m = makeSymmetricModel(chain);
  VecX theta(3);
  theta << -120.0 * kDegToRad, 120.0 * kDegToRad, -120.0 * kDegToRad;
  VecX q(2);
  symmetricJoints(4, theta, q);
  const SingularityInfo info = classifySingularity(m, q);
  EXPECT_EQ(info.kind, SingularityKind::Regular);
  SymmetricData data(m);
  computeJacobian(m, data, q);
  EXPECT_NEAR(info.det, jacobianDeterminant(data), 1e-14);
  EXPECT_GT(info.sigma_min, 1e-3);
}

TEST(Singularity, NearSingularPostureClassifiedByTolerance) {
  // Moving off the fold by delta in q: sigma_min grows linearly; below tol * l it counts as singular.
  ChainModel c;
  c.links.assign(6, Link{0.3, 1.0, 0.0075, 0.5, 0.0});
  const SymmetricModel m = makeSymmetricModel(c);
  VecX q(3);
  singularPosture(m, 0.8, {false, true, false}, q);
  EXPECT_EQ(classifySingularity(m, q).kind, SingularityKind::InteriorFold);
  VecX dq = VecX::Ones(3) * 1e-3;
  const SingularityInfo off = classifySingularity(m, q + dq);
  EXPECT_EQ(off.kind, SingularityKind::Regular);
  EXPECT_GT(off.sigma_min, 1e-6 * m.total_length);
  const SingularityInfo off2 = classifySingularity(m, q + 1e-3 * dq);
  EXPECT_NEAR(off2.sigma_min / off.sigma_min, 1e-3, 2e-4) << "linear in the distance";
  // A tolerance above its sigma_min (but far below |J_X|, |J_Y|) puts it on the fold.
  const double coarse = 10.0 * off.sigma_min / m.total_length;
  EXPECT_EQ(classifySingularity(m, q + dq, coarse).kind, SingularityKind::InteriorFold) << "coarse tolerance";
}

}  // namespace
