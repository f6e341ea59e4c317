// Tests of planner/collision: chain geometry and joint-point Jacobians, the pair layout, signed
// clearances against brute force (support-function sweep and point sampling on the capsule cores),
// gradients against central finite differences, the motion (Lipschitz) bound and the shipped problems.
#include "planner/collision.hpp"

#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace symdock;

namespace {

constexpr double kPi = std::numbers::pi;
const std::string kDir = SYMDOCK_PROBLEMS_DIR;

double uniform(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
}

ChainModel makeChain(int n, std::uint64_t seed, double asymmetry) {
  std::mt19937_64 rng(seed);
  ChainModel chain;
  chain.links.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < (n + 1) / 2; ++i) {
    const int j = n - 1 - i;
    const double l = uniform(rng, 0.15, 0.35), m = uniform(rng, 0.5, 2.0), a = uniform(rng, 0.3, 0.7);
    const double r = uniform(rng, 0.005, 0.03);
    auto jit = [&] { return 1.0 + asymmetry * uniform(rng, -1.0, 1.0); };
    if (i == j) {
      chain.links[static_cast<std::size_t>(i)] = Link{l, m, 0.1 * m * l * l, 0.5, r};
    } else {
      chain.links[static_cast<std::size_t>(i)] = Link{l, m, 0.1 * m * l * l, a, r};
      chain.links[static_cast<std::size_t>(j)] = Link{l * jit(), m * jit(), 0.1 * m * l * l, 1.0 - a, r * jit()};
    }
  }
  return chain;
}

Obstacle circle(double x, double y, double r) {
  Obstacle o;
  o.kind = Obstacle::Kind::Circle;
  o.circle = {Vec2(x, y), r};
  return o;
}

/// A random convex CCW polygon: k points on an ellipse, rotated.
Obstacle polygon(std::mt19937_64& rng, const Vec2& centre, double size) {
  Obstacle o;
  o.kind = Obstacle::Kind::Polygon;
  const int k = 3 + static_cast<int>(uniform(rng, 0.0, 4.0));
  std::vector<double> ang;
  for (int i = 0; i < k; ++i) ang.push_back(uniform(rng, 0.0, 2.0 * kPi));
  std::sort(ang.begin(), ang.end());
  const double ax = size * uniform(rng, 0.5, 1.0), by = size * uniform(rng, 0.5, 1.0), rot = uniform(rng, 0.0, kPi);
  for (double t : ang) o.polygon.vertices.push_back(centre + rotation(rot) * Vec2(ax * std::cos(t), by * std::sin(t)));
  return o;
}

/// Obstacles scattered around the reach of a chain of total length L.
std::vector<Obstacle> scatter(std::mt19937_64& rng, double L, int count) {
  std::vector<Obstacle> obs;
  for (int i = 0; i < count; ++i) {
    const Vec2 c(uniform(rng, -0.5 * L, 0.5 * L), uniform(rng, -0.35 * L, 0.35 * L));
    if (i % 2 == 0) obs.push_back(circle(c.x(), c.y(), uniform(rng, 0.02, 0.1) * L));
    else obs.push_back(polygon(rng, c, uniform(rng, 0.05, 0.15) * L));
  }
  return obs;
}

VecX randomQ(std::mt19937_64& rng, int N, double range = 2.6) {
  VecX q(N);
  for (int i = 0; i < N; ++i) q(i) = uniform(rng, -range, range);
  return q;
}

// ---- brute force -------------------------------------------------------------------------------

/// Signed distance of two convex sets given by their vertices: max over directions u of the gap
/// min_B u.b - max_A u.a (the distance when disjoint, minus the penetration depth when overlapping).
double supportSweep(const std::vector<Vec2>& A, const std::vector<Vec2>& B, int samples = 40000) {
  double best = -std::numeric_limits<double>::infinity();
  for (int s = 0; s < samples; ++s) {
    const double t = 2.0 * kPi * s / samples;
    const Vec2 u(std::cos(t), std::sin(t));
    double maxA = -1e300, minB = 1e300;
    for (const Vec2& a : A) maxA = std::max(maxA, u.dot(a));
    for (const Vec2& b : B) minB = std::min(minB, u.dot(b));
    best = std::max(best, minB - maxA);
  }
  return best;
}

double pointSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 e = b - a;
  const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
  return (a + t * e - p).norm();
}

double pointPolygon(const Vec2& p, const std::vector<Vec2>& V) {
  bool inside = true;
  double d = 1e300;
  for (std::size_t i = 0; i < V.size(); ++i) {
    const Vec2& a = V[i];
    const Vec2& b = V[(i + 1) % V.size()];
    const Vec2 e = b - a;
    if (e.x() * (p - a).y() - e.y() * (p - a).x() < 0.0) inside = false;
    d = std::min(d, pointSegment(p, a, b));
  }
  return inside ? 0.0 : d;
}

/// Core vertex lists of a pair (segment(s), disc centre, polygon).
void pairSets(const CollisionModel& cm, const Points2& P, int pair, std::vector<Vec2>& A, std::vector<Vec2>& B) {
  const CollisionPair& p = cm.pairs[static_cast<std::size_t>(pair)];
  A = {P.col(p.link), P.col(p.link + 1)};
  if (p.kind == CollisionPair::Kind::SelfLinks) {
    B = {P.col(p.other), P.col(p.other + 1)};
  } else {
    const Obstacle& o = cm.obstacles[static_cast<std::size_t>(p.other)];
    B = o.kind == Obstacle::Kind::Circle ? std::vector<Vec2>{o.circle.center} : o.polygon.vertices;
  }
}

/// Point sampling of the first core (a segment) against the exact distance to the second core.
double sampledDistance(const CollisionModel& cm, const std::vector<Vec2>& A, const std::vector<Vec2>& B, int pair,
                       int samples) {
  const CollisionPair& p = cm.pairs[static_cast<std::size_t>(pair)];
  double d = 1e300;
  for (int s = 0; s <= samples; ++s) {
    const Vec2 x = A[0] + (A[1] - A[0]) * (static_cast<double>(s) / samples);
    if (p.kind == CollisionPair::Kind::SelfLinks) d = std::min(d, pointSegment(x, B[0], B[1]));
    else if (B.size() == 1) d = std::min(d, (x - B[0]).norm());
    else d = std::min(d, pointPolygon(x, B));
  }
  return d;
}

struct Case {
  int n;
  double asymmetry;
};

class CollisionChains : public ::testing::TestWithParam<Case> {};

/// The case's chain (makeChain with seed chain_seed + n) among 6 obstacles scattered by `rng` over
/// its length.
CollisionModel scatteredModel(const Case& c, std::uint64_t chain_seed, std::mt19937_64& rng) {
  const ChainModel chain = makeChain(c.n, chain_seed + static_cast<std::uint64_t>(c.n), c.asymmetry);
  const double L = CollisionModel(chain, {}, 0.0).model.total_length;
  return CollisionModel(chain, scatter(rng, L, 6), 0.0);
}

}  // namespace

TEST_P(CollisionChains, GeometryMatchesFullChainPointsAndJacobiansMatchFiniteDifferences) {
  const Case c = GetParam();
  const ChainModel chain = makeChain(c.n, 11 + static_cast<std::uint64_t>(c.n), c.asymmetry);
  const CollisionModel cm(chain, {}, 0.0);
  CollisionData data(cm), dp(cm), dm(cm);
  std::mt19937_64 rng(5);
  const int N = cm.model.N;
  for (int trial = 0; trial < 20; ++trial) {
    const VecX q = randomQ(rng, N);
    computeChainGeometry(cm, data, q, true);
    Points2 ref;
    fullChainPoints(cm.model, q, ref);
    ASSERT_EQ(ref.cols(), data.points.cols());
    EXPECT_LT((ref - data.points).cwiseAbs().maxCoeff(), 1e-13);
    const double h = 1e-7;
    for (int j = 0; j < N; ++j) {
      VecX qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      computeChainGeometry(cm, dp, qp, false);
      computeChainGeometry(cm, dm, qm, false);
      for (int k = 0; k <= c.n; ++k) {
        const Vec2 fd = (dp.points.col(k) - dm.points.col(k)) / (2.0 * h);
        EXPECT_NEAR(fd.x(), data.point_jacobian(2 * k, j), 1e-7) << "point " << k << " joint " << j;
        EXPECT_NEAR(fd.y(), data.point_jacobian(2 * k + 1, j), 1e-7) << "point " << k << " joint " << j;
      }
    }
    SymmetricData sd(cm.model);
    computeJacobian(cm.model, sd, q);
    EXPECT_LT((sd.J_v - data.point_jacobian.topRows(2)).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST_P(CollisionChains, PairLayoutIsFixedAndMirrorPairsAreDuplicates) {
  const Case c = GetParam();
  const ChainModel chain = makeChain(c.n, 3, 0.0);
  std::mt19937_64 rng(9);
  const CollisionModel cm(chain, scatter(rng, 2.0, 3), 0.01);
  const int n = c.n;
  EXPECT_EQ(cm.numObstaclePairs(), 3 * n);
  int self = 0;
  for (int k = 0; k < n; ++k)
    for (int k2 = k + 2; k2 < n; ++k2)
      if (std::make_pair(n - 1 - k2, n - 1 - k) >= std::make_pair(k, k2)) ++self;
  EXPECT_EQ(cm.numSelfPairs(), self);
  EXPECT_EQ(cm.numPairs(), 3 * n + self);
  for (int p = 0; p < cm.numObstaclePairs(); ++p) {
    EXPECT_EQ(cm.pairs[static_cast<std::size_t>(p)].link, p / 3);
    EXPECT_EQ(cm.pairs[static_cast<std::size_t>(p)].other, p % 3);
  }
  // Every dropped self pair has the same segment distance as its kept mirror.
  CollisionData data(cm);
  for (int trial = 0; trial < 10; ++trial) {
    const VecX q = randomQ(rng, cm.model.N);
    computeChainGeometry(cm, data, q, false);
    for (int k = 0; k < n; ++k) {
      for (int k2 = k + 2; k2 < n; ++k2) {
        const std::vector<Vec2> A = {data.points.col(k), data.points.col(k + 1)};
        const std::vector<Vec2> B = {data.points.col(k2), data.points.col(k2 + 1)};
        const std::vector<Vec2> mA = {data.points.col(n - 1 - k2), data.points.col(n - k2)};
        const std::vector<Vec2> mB = {data.points.col(n - 1 - k), data.points.col(n - k)};
        EXPECT_NEAR(supportSweep(A, B, 2000), supportSweep(mA, mB, 2000), 1e-12);
      }
    }
  }
  EXPECT_NE(describePair(cm, 0).find("link 1 vs obstacle 1"), std::string::npos);
  if (cm.numSelfPairs() > 0) {
    EXPECT_NE(describePair(cm, cm.numObstaclePairs()).find("link 1 vs link 3"), std::string::npos);
  }
  EXPECT_THROW(describePair(cm, cm.numPairs()), std::out_of_range);
  EXPECT_THROW(describePair(cm, -1), std::out_of_range);
}

TEST_P(CollisionChains, ClearancesMatchBruteForce) {
  const Case c = GetParam();
  std::mt19937_64 rng(1234 + static_cast<std::uint64_t>(c.n));
  const CollisionModel cm = scatteredModel(c, 21, rng);
  const double L = cm.model.total_length;
  CollisionData data(cm);
  VecX values(cm.numPairs());
  int negative = 0, positive = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const VecX q = randomQ(rng, cm.model.N);
    pairClearances(cm, data, q, values);
    for (int p = 0; p < cm.numPairs(); ++p) {
      std::vector<Vec2> A, B;
      pairSets(cm, data.points, p, A, B);
      const double r = cm.pairs[static_cast<std::size_t>(p)].radius;
      const double sweep = supportSweep(A, B) - r;
      // 40000 directions: the sweep's error is first order at polygon kinks, |edge| * pi / 40000.
      EXPECT_NEAR(values(p), sweep, 1e-4 * L) << describePair(cm, p) << " trial " << trial;
      const double sampled = sampledDistance(cm, A, B, p, 4000) - r;
      if (values(p) > 0.0) {
        ++positive;
        EXPECT_GE(sampled, values(p) - 1e-12) << describePair(cm, p);
        EXPECT_NEAR(sampled, values(p), 2e-4 * L) << describePair(cm, p);
      } else {
        ++negative;
        EXPECT_LE(sampled, std::max(values(p), -r) + 2e-4 * L) << describePair(cm, p);
      }
    }
    int which = -1;
    const double mn = postureClearance(cm, data, q, &which);
    EXPECT_EQ(mn, values.minCoeff());
    EXPECT_EQ(values(which), mn);
    const ClearanceSummary s = clearanceSummary(cm, data, q);
    EXPECT_EQ(std::min(s.obstacle, s.self), mn);
  }
  EXPECT_GT(positive, 0);
  EXPECT_GT(negative, 0);
}

TEST_P(CollisionChains, GradientsMatchCentralFiniteDifferences) {
  const Case c = GetParam();
  std::mt19937_64 rng(77 + static_cast<std::uint64_t>(c.n));
  const CollisionModel cm = scatteredModel(c, 31, rng);
  CollisionData data(cm);
  const int P = cm.numPairs(), N = cm.model.N;
  VecX v(P), vp(P), vm(P), v0(P);
  MatX G(P, N);
  const double h = 1e-7;
  int checked = 0, skipped = 0, penetrating = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const VecX q = randomQ(rng, N);
    pairClearances(cm, data, q, v, &G);
    pairClearances(cm, data, q, v0);
    EXPECT_EQ(v, v0);
    for (int j = 0; j < N; ++j) {
      VecX qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      pairClearances(cm, data, qp, vp);
      pairClearances(cm, data, qm, vm);
      for (int p = 0; p < P; ++p) {
        const double fwd = (vp(p) - v(p)) / h, bwd = (v(p) - vm(p)) / h;
        if (std::abs(fwd - bwd) > 1e-4) {  // a kink within h (switch of witness features): degenerate
          ++skipped;
          continue;
        }
        ++checked;
        if (v(p) < 0.0) ++penetrating;
        EXPECT_NEAR(G(p, j), 0.5 * (fwd + bwd), 1e-6 * (1.0 + std::abs(G(p, j))))
            << describePair(cm, p) << " joint " << j << " value " << v(p);
      }
    }
  }
  EXPECT_GT(checked, 20 * skipped + 10);
  EXPECT_GT(penetrating, 0);
}

// pointClearances, the true chain's clearances from its own joint points: on the symmetric geometry
// it is clearanceSummary (equal for mirrored radii; never smaller, each pair with its own radii,
// otherwise); on joint points moved by up to delta it respects the bound c_obs - delta,
// c_self - 2 delta; and it is the brute-force minimum over every link-obstacle pair and every
// non-adjacent pair of links (the mirror images included) of the moved points.
TEST_P(CollisionChains, PointClearancesOfAChainThatIsNotSymmetric) {
  const Case c = GetParam();
  std::mt19937_64 rng(4321 + static_cast<std::uint64_t>(c.n));
  const CollisionModel cm = scatteredModel(c, 31, rng);
  const double L = cm.model.total_length;
  CollisionData data(cm);
  const int n = cm.model.n_links;
  for (int trial = 0; trial < 6; ++trial) {
    const VecX q = randomQ(rng, cm.model.N);
    const ClearanceSummary sym = clearanceSummary(cm, data, q);
    const Points2 Psym = data.points;
    const ClearanceSummary at_sym = pointClearances(cm, data, Psym);
    EXPECT_EQ(at_sym.obstacle, sym.obstacle);
    if (n < 3) {  // no self pairs
      EXPECT_EQ(at_sym.self, std::numeric_limits<double>::infinity());
    } else if (c.asymmetry == 0.0) {
      EXPECT_NEAR(at_sym.self, sym.self, 1e-14);
    } else {
      EXPECT_GE(at_sym.self, sym.self - 1e-14);
    }
    Points2 P = Psym;
    for (int k = 0; k <= n; ++k) P.col(k) += Vec2(uniform(rng, -0.02, 0.02), uniform(rng, -0.02, 0.02)) * L;
    const double delta = (P - Psym).colwise().norm().maxCoeff();
    const ClearanceSummary t = pointClearances(cm, data, P);
    EXPECT_GE(t.obstacle, sym.obstacle - delta - 1e-12);
    EXPECT_GE(t.self, sym.self - 2.0 * delta - 1e-12);
    double obstacle = std::numeric_limits<double>::infinity();
    for (int p = 0; p < cm.numObstaclePairs(); ++p) {
      std::vector<Vec2> A, B;
      pairSets(cm, P, p, A, B);
      obstacle = std::min(obstacle, supportSweep(A, B) - cm.pairs[static_cast<std::size_t>(p)].radius);
    }
    if (cm.numObstaclePairs() > 0) EXPECT_NEAR(t.obstacle, obstacle, 1e-4 * L);
    double self = std::numeric_limits<double>::infinity();
    for (int k = 0; k < n; ++k) {
      for (int k2 = k + 2; k2 < n; ++k2) {
        const std::vector<Vec2> A{P.col(k), P.col(k + 1)}, B{P.col(k2), P.col(k2 + 1)};
        self = std::min(self, supportSweep(A, B) - cm.radius(k) - cm.radius(k2));
      }
    }
    if (n >= 3) EXPECT_NEAR(t.self, self, 1e-4 * L);
  }
  EXPECT_THROW(pointClearances(cm, data, Points2::Zero(2, n)), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Links, CollisionChains,
                         ::testing::Values(Case{2, 0.0}, Case{3, 0.0}, Case{4, 0.0}, Case{5, 0.05}, Case{8, 0.05},
                                           Case{12, 0.0}, Case{13, 0.05}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return "n" + std::to_string(info.param.n) + (info.param.asymmetry > 0 ? "_asym" : "");
                         });

TEST(Collision, HandMadeCasesAndPenetrationDepth) {
  // A 4-link homogeneous chain stretched along X: end A at (1, 0) (lengths 0.5, c = (1, 1/2)).
  ChainModel chain;
  chain.links.assign(4, Link{0.5, 1.0, 0.02, 0.5, 0.01});
  std::vector<Obstacle> obs = {circle(0.75, 0.2, 0.05)};
  Obstacle sq;
  sq.kind = Obstacle::Kind::Polygon;
  sq.polygon.vertices = {Vec2(0.2, -0.1), Vec2(0.4, -0.1), Vec2(0.4, 0.03), Vec2(0.2, 0.03)};
  obs.push_back(sq);
  const CollisionModel cm(chain, obs, 0.0);
  CollisionData data(cm);
  const VecX q = VecX::Zero(2);
  VecX v(cm.numPairs());
  pairClearances(cm, data, q, v);
  EXPECT_NEAR(data.points(0, 0), 1.0, 1e-15);
  // Link 1 (0.5..1 on the X axis) vs the circle: 0.2 - 0.05 - 0.01.
  EXPECT_NEAR(v(0 * 2 + 0), 0.14, 1e-14);
  // Link 2 (0..0.5) crosses the square whose top is 0.03 above the axis: depth min(0.03, 0.1) = 0.03.
  EXPECT_NEAR(v(1 * 2 + 1), -0.03 - 0.01, 1e-14);
  // Link 1 vs square: gap 0.1 along X.
  EXPECT_NEAR(v(0 * 2 + 1), 0.1 - 0.01, 1e-14);
  // Self pair link 1 vs link 3 (stretched chain): link 3 is (-0.5..0), link 1 is (0.5..1).
  EXPECT_NEAR(v(cm.numObstaclePairs()), 0.5 - 0.02, 1e-14);
  EXPECT_THROW(pairClearances(cm, data, VecX::Zero(3), v), std::invalid_argument);
  VecX wrong(cm.numPairs() + 1);
  EXPECT_THROW(pairClearances(cm, data, q, wrong), std::invalid_argument);
  EXPECT_THROW(CollisionModel(chain, obs, -1.0), std::invalid_argument);
}

TEST(Collision, DisplacementBoundHoldsForEveryPoint) {
  for (int n : {2, 3, 4, 5, 12, 13}) {
    const ChainModel chain = makeChain(n, 41 + static_cast<std::uint64_t>(n), n % 2 ? 0.05 : 0.0);
    const CollisionModel cm(chain, {}, 0.0);
    CollisionData a(cm), b(cm);
    std::mt19937_64 rng(3);
    double tightest = 0.0;
    for (int trial = 0; trial < 400; ++trial) {
      const VecX q = randomQ(rng, cm.model.N);
      const VecX dq = randomQ(rng, cm.model.N, trial % 2 ? 0.05 : 1.0);
      const double bound = displacementBound(cm, dq);
      computeChainGeometry(cm, a, q, false);
      // Every point along the straight motion, at every fraction of every link.
      for (int s = 1; s <= 10; ++s) {
        computeChainGeometry(cm, b, q + dq * (s / 10.0), false);
        for (int k = 0; k < n; ++k) {
          for (double t : {0.0, 0.3, 0.7, 1.0}) {
            const Vec2 pa = (1 - t) * a.points.col(k) + t * a.points.col(k + 1);
            const Vec2 pb = (1 - t) * b.points.col(k) + t * b.points.col(k + 1);
            const double d = (pb - pa).norm();
            EXPECT_LE(d, bound * (s / 10.0) + 1e-12) << "n " << n << " link " << k;
            tightest = std::max(tightest, d / (bound * (s / 10.0)));
          }
        }
      }
    }
    EXPECT_GT(tightest, 0.3) << "the bound should not be vacuous, n " << n;
  }
}

TEST(Collision, ShippedProblems) {
  const DockingProblem obs = loadProblem(kDir + "/obstacles_12_link.yaml");
  const CollisionModel cm(obs);
  EXPECT_EQ(cm.numObstaclePairs(), 24);
  EXPECT_EQ(cm.clearance, obs.planning.clearance);
  CollisionData data(cm);
  VecX q(cm.model.N);
  symmetricJoints(obs.chain.numLinks(), obs.initial.joints, q);
  int which = -1;
  const double c = postureClearance(cm, data, q, &which);
  EXPECT_GT(c, cm.clearance) << describePair(cm, which);

  const DockingProblem mat = loadProblem(kDir + "/matunaga_four_link.yaml");
  const CollisionModel cm4(mat);
  EXPECT_EQ(cm4.numObstaclePairs(), 0);
  EXPECT_EQ(cm4.numSelfPairs(), 2);  // (1,3), (1,4); (2,4) is the mirror of (1,3)
  CollisionData d4(cm4);
  VecX q4(2);
  symmetricJoints(4, mat.initial.joints, q4);
  EXPECT_GT(postureClearance(cm4, d4, q4), cm4.clearance);
  // q_1 = pi folds link 1 back onto link 2, so end A touches link 3: a collision.
  VecX qf(2);
  qf << kPi, 0.4;
  EXPECT_LT(postureClearance(cm4, d4, qf), 0.0);
}

// ---- broad phase ----------------------------------------------------------------------------------

namespace {

/// The same model without its broad phase: the all-pairs loops over the same pairs.
CollisionModel allPairsModel(const CollisionModel& cm) {
  std::vector<int> every(static_cast<std::size_t>(cm.numPairs()));
  for (int p = 0; p < cm.numPairs(); ++p) every[static_cast<std::size_t>(p)] = p;
  return cm.restrictedTo(every);
}

void expectSameSummary(const ClearanceSummary& a, const ClearanceSummary& b, const std::string& where) {
  EXPECT_EQ(a.obstacle, b.obstacle) << where;
  EXPECT_EQ(a.obstacle_pair, b.obstacle_pair) << where;
  EXPECT_EQ(a.self, b.self) << where;
  EXPECT_EQ(a.self_pair, b.self_pair) << where;
}

}  // namespace

// The broad phase returns exactly the all-pairs answer (value and pair) on long chains, folded
// through themselves, in arches, along motions (its hints), symmetric and not, with obstacles.
TEST(CollisionBroadPhase, SameAnswersAsAllPairs) {
  for (const int n : {3, 5, 12, 13, 41, 101, 202}) {
    std::mt19937_64 rng(77 + static_cast<std::uint64_t>(n));
    const ChainModel chain = makeChain(n, 5 + static_cast<std::uint64_t>(n), n % 2 ? 0.05 : 0.0);
    const double L = CollisionModel(chain, {}, 0.0).model.total_length;
    const CollisionModel cm(chain, scatter(rng, L, 6), 0.0);
    const CollisionModel ref = allPairsModel(cm);
    ASSERT_TRUE(cm.hasBroadPhase());
    ASSERT_FALSE(ref.hasBroadPhase());
    CollisionData data(cm), rdata(ref);
    const int N = cm.model.N;
    for (int trial = 0; trial < 40; ++trial) {
      const double range = trial % 4 == 0 ? 2.6 : (trial % 4 == 1 ? 0.8 : (trial % 4 == 2 ? 0.2 : 0.05));
      const VecX q0 = randomQ(rng, N, range), dq = randomQ(rng, N, 0.02);
      for (int s = 0; s < 5; ++s) {  // a motion: the hints carry over
        const VecX q = q0 + s * dq;
        const std::string where = "n " + std::to_string(n) + " trial " + std::to_string(trial) + " step " + std::to_string(s);
        expectSameSummary(clearanceSummary(cm, data, q), clearanceSummary(ref, rdata, q), where);
        int pair = -2, rpair = -3;
        EXPECT_EQ(postureClearance(cm, data, q, &pair), postureClearance(ref, rdata, q, &rpair)) << where;
        EXPECT_EQ(pair, rpair) << where;
        // The true chain: the points moved apart from the mirror symmetry.
        Points2 P = data.points;
        for (int k = 0; k <= n; ++k) P.col(k) += Vec2(uniform(rng, -0.01, 0.01), uniform(rng, -0.01, 0.01)) * L;
        expectSameSummary(pointClearances(cm, data, P), pointClearances(ref, rdata, P), where + " (points)");
      }
    }
  }
}

// Ties between pairs go to the lower pair index, as in the all-pairs loop: a straight chain above
// a wide polygon has every link at the same clearance from it.
TEST(CollisionBroadPhase, TiesGoToTheFirstPair) {
  const int n = 41;
  ChainModel chain;
  chain.links.assign(static_cast<std::size_t>(n), Link{0.05, 0.2, 1e-4, 0.5, 0.005});
  Obstacle floor;
  floor.kind = Obstacle::Kind::Polygon;
  floor.polygon.vertices = {Vec2(-5.0, -1.0), Vec2(5.0, -1.0), Vec2(5.0, -0.5), Vec2(-5.0, -0.5)};
  const CollisionModel cm(chain, {floor}, 0.0);
  const CollisionModel ref = allPairsModel(cm);
  CollisionData data(cm), rdata(ref);
  const VecX q = VecX::Zero(cm.model.N);  // straight along y = 0
  const ClearanceSummary s = clearanceSummary(cm, data, q);
  expectSameSummary(s, clearanceSummary(ref, rdata, q), "straight");
  EXPECT_EQ(s.obstacle_pair, 0);
  EXPECT_NEAR(s.obstacle, 0.5 - 0.005, 1e-15);
  // Again with the hint on a later pair of the same value.
  data.hint_obstacle_pair = 17;
  EXPECT_EQ(clearanceSummary(cm, data, q).obstacle_pair, 0);
}

// The broad phase evaluates far fewer pairs than all of them on a long chain in its shipped arch
// and along a straight motion from it (a count, not a time).
TEST(CollisionBroadPhase, LongChainsEvaluateFewPairs) {
  const DockingProblem problem = loadProblem(kDir + "/chain_101_link.yaml");
  const CollisionModel cm(problem);
  CollisionData data(cm);
  VecX q(cm.model.N);
  symmetricJoints(problem.chain.numLinks(), problem.initial.joints, q);
  std::mt19937_64 rng(3);
  const VecX dq = randomQ(rng, cm.model.N, 0.01);
  const int steps = 20;
  for (int s = 0; s < steps; ++s) clearanceSummary(cm, data, q + s * dq);
  const long long all = static_cast<long long>(cm.numPairs()) * steps;
  EXPECT_LT(data.exact_pair_evaluations * 10, all) << data.exact_pair_evaluations << " of " << all;
}

// A restricted model gives the full model's rows of its pairs, values and gradients alike.
TEST(CollisionBroadPhase, RestrictedModelGivesTheSameRows) {
  std::mt19937_64 rng(12);
  const ChainModel chain = makeChain(13, 8, 0.05);
  const CollisionModel cm(chain, scatter(rng, 3.0, 4), 0.0);
  std::vector<int> some;
  for (int p = 0; p < cm.numPairs(); p += 3) some.push_back(p);
  const CollisionModel sub = cm.restrictedTo(some);
  EXPECT_EQ(sub.numPairs(), static_cast<int>(some.size()));
  int obstacle = 0;
  for (int p : some) obstacle += p < cm.numObstaclePairs() ? 1 : 0;
  EXPECT_EQ(sub.numObstaclePairs(), obstacle);
  CollisionData data(cm), sdata(sub);
  VecX values(cm.numPairs()), svalues(sub.numPairs());
  MatX grad, sgrad;
  for (int trial = 0; trial < 10; ++trial) {
    const VecX q = randomQ(rng, cm.model.N);
    pairClearances(cm, data, q, values, &grad);
    pairClearances(sub, sdata, q, svalues, &sgrad);
    for (std::size_t i = 0; i < some.size(); ++i) {
      EXPECT_EQ(svalues(static_cast<Eigen::Index>(i)), values(some[i]));
      EXPECT_TRUE(sgrad.row(static_cast<Eigen::Index>(i)) == grad.row(some[i]));
    }
  }
  EXPECT_THROW(cm.restrictedTo({3, 2}), std::invalid_argument);
  EXPECT_THROW(cm.restrictedTo({cm.numPairs()}), std::invalid_argument);
  EXPECT_THROW(cm.restrictedTo({-1}), std::invalid_argument);
}
