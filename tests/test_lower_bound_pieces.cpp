// Tests of the pieces of the certified lower bound (planner/bound/lower_bound.hpp): the outward-rounded
// interval arithmetic (planner/bound/interval.hpp) against dense sampling, the double-integrator
// reachable sets (planner/bound/reachable_set.hpp) against their definitions, and the box-search engine
// (planner/bound/box_search.hpp) on toy evaluators with known answers, and the link-angle position
// evaluator (planner/bound/link_box.hpp) around goal postures. Budgets are asserted in boxes.
#include "planner/bound/box_search.hpp"

#include "chains.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/bound/contact_box.hpp"
#include "planner/bound/link_box.hpp"
#include "planner/bound/interval.hpp"
#include "planner/bound/reachable_set.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

using namespace symdock;
using namespace symdock::lb;

namespace {

double uniform(std::mt19937_64& rng, double a, double b) {
  return a + (b - a) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
}

}  // namespace

// Enclosure (every sampled value inside), tightness (the sampled extremes within the sampling
// error of the bounds) and agreement of the three forms, for widths from 0 to beyond 2 pi.
TEST(LowerBoundInterval, TrigRangesEncloseDenseSamples) {
  std::mt19937_64 rng(11);
  for (int c = 0; c < 2000; ++c) {
    const double a = uniform(rng, -20.0, 20.0);
    const double w = c % 5 == 0 ? 0.0 : std::pow(10.0, uniform(rng, -8.0, 0.9));
    const double b = a + w;
    double clo, chi, slo, shi;
    cosRange(a, b, clo, chi);
    sinRange(a, b, slo, shi);
    double c2lo, c2hi, s2lo, s2hi;
    trigRanges(a, b, std::cos(a), std::sin(a), std::cos(b), std::sin(b), c2lo, c2hi, s2lo, s2hi);
    EXPECT_EQ(clo, c2lo);
    EXPECT_EQ(chi, c2hi);
    EXPECT_EQ(slo, s2lo);
    EXPECT_EQ(shi, s2hi);
    const int M = 2000;
    double cmin = 2.0, cmax = -2.0, smin = 2.0, smax = -2.0;
    for (int m = 0; m <= M; ++m) {
      const double x = m == M ? b : a + w * m / M;
      cmin = std::min(cmin, std::cos(x));
      cmax = std::max(cmax, std::cos(x));
      smin = std::min(smin, std::sin(x));
      smax = std::max(smax, std::sin(x));
    }
    ASSERT_LE(clo, cmin) << a << " " << b;
    ASSERT_GE(chi, cmax) << a << " " << b;
    ASSERT_LE(slo, smin) << a << " " << b;
    ASSERT_GE(shi, smax) << a << " " << b;
    const double step = w / M, tol = 0.5 * step * step + 1e-14;  // sampling error near an extremum
    EXPECT_LE(cmin - clo, tol);
    EXPECT_LE(chi - cmax, tol);
    EXPECT_LE(smin - slo, tol);
    EXPECT_LE(shi - smax, tol);
    EXPECT_GE(clo, -1.0);
    EXPECT_LE(chi, 1.0);
  }
  double lo, hi;
  cosRange(0.0, 7.0, lo, hi);  // wider than 2 pi
  EXPECT_EQ(lo, -1.0);
  EXPECT_EQ(hi, 1.0);
  sinRange(1.0, 1.0 + std::numbers::pi, lo, hi);  // contains pi / 2
  EXPECT_EQ(hi, 1.0);
}

// Rounding direction: a point interval gets a strictly wider enclosure (outward by
// kTrigInflation), except where it is clamped to [-1, 1].
TEST(LowerBoundInterval, OutwardRounding) {
  std::mt19937_64 rng(12);
  for (int c = 0; c < 1000; ++c) {
    const double a = uniform(rng, -10.0, 10.0);
    double lo, hi;
    cosRange(a, a, lo, hi);
    EXPECT_LT(lo, std::cos(a));
    EXPECT_GT(hi, std::cos(a));
    EXPECT_NEAR(hi - lo, 2.0 * kTrigInflation, 1e-16);
    const long double cl = std::cos(static_cast<long double>(a));  // the real value, more precisely
    EXPECT_LE(static_cast<long double>(lo), cl);
    EXPECT_GE(static_cast<long double>(hi), cl);
  }
  double lo, hi;
  cosRange(0.0, 0.0, lo, hi);
  EXPECT_EQ(hi, 1.0);  // clamped
}

// contractTerm keeps every feasible y (sampled), narrows when it can and proves emptiness. The
// margin (the callers pass >= 1e-11 of the magnitudes) covers the rounding of the sums Slo, Shi.
TEST(LowerBoundInterval, ContractTermKeepsEveryFeasibleValue) {
  std::mt19937_64 rng(13);
  int narrowed = 0, empty = 0;
  for (int c = 0; c < 3000; ++c) {
    const double a = uniform(rng, 0.1, 3.0) * (c % 2 ? -1.0 : 1.0);
    double ylo = uniform(rng, -2.0, 0.0), yhi = uniform(rng, 0.0, 2.0);
    const double rlo = uniform(rng, -1.0, 0.0), rhi = uniform(rng, 0.0, 1.0);  // the other terms
    const double Tlo = uniform(rng, -4.0, 4.0), Thi = Tlo + uniform(rng, 0.0, 1.0);
    const double Slo = rlo + std::min(a * ylo, a * yhi), Shi = rhi + std::max(a * ylo, a * yhi);
    const double y0lo = ylo, y0hi = yhi;
    const bool ok = contractTerm(a, Slo, Shi, Tlo, Thi, 1e-12, ylo, yhi);
    if (!ok) ++empty;
    if (ok && (ylo > y0lo || yhi < y0hi)) ++narrowed;
    for (int m = 0; m <= 200; ++m) {  // y feasible: a y + r in [Tlo, Thi] for some r in [rlo, rhi]
      const double y = m == 200 ? y0hi : y0lo + (y0hi - y0lo) * m / 200.0;
      const bool feasible = a * y + rhi >= Tlo && a * y + rlo <= Thi;
      if (feasible) {
        ASSERT_TRUE(ok) << c;
        ASSERT_GE(y, ylo) << c;
        ASSERT_LE(y, yhi) << c;
      }
    }
  }
  EXPECT_GT(narrowed, 500);
  EXPECT_GT(empty, 100);
}

// contractTermFrom's early return (no division when neither end can move) gives bit for bit the
// ends of the divisions it skips, at the edge of moving too: the slack is placed within a few ulps
// of the term's width, over many magnitudes, both signs of a and ranges near zero.
TEST(LowerBoundInterval, ContractTermEarlyReturnMatchesTheDivisions) {
  const auto divided = [](double a, double Slo, double Shi, double Tlo, double Thi, double margin, double& ylo,
                          double& yhi) {
    const double t1 = std::min(a * ylo, a * yhi), t2 = std::max(a * ylo, a * yhi);
    const double zlo = Tlo - (Shi - t2) - margin, zhi = Thi - (Slo - t1) + margin;
    double nlo = (a > 0.0 ? zlo : zhi) / a, nhi = (a > 0.0 ? zhi : zlo) / a;
    nlo -= 4.0 * kEps * std::abs(nlo);
    nhi += 4.0 * kEps * std::abs(nhi);
    if (nlo > ylo) ylo = nlo;
    if (nhi < yhi) yhi = nhi;
    return ylo <= yhi;
  };
  std::mt19937_64 rng(29);
  int early = 0, moved = 0;
  for (int c = 0; c < 200000; ++c) {
    const double scale = std::pow(10.0, uniform(rng, -8.0, 3.0));
    const double a = scale * uniform(rng, 0.01, 3.0) * (c % 2 ? -1.0 : 1.0);
    double ylo = c % 7 == 0 ? 0.0 : uniform(rng, -2.0, 0.0), yhi = c % 11 == 0 ? 0.0 : uniform(rng, 0.0, 2.0);
    const double t1 = std::min(a * ylo, a * yhi), t2 = std::max(a * ylo, a * yhi);
    const double rlo = scale * uniform(rng, -1.0, 0.0), rhi = scale * uniform(rng, 0.0, 1.0);
    const double Slo = rlo + t1, Shi = rhi + t2;
    // Tlo near Shi - (t2 - t1): the lower end at the edge of moving (and the upper one likewise).
    const int ulps = static_cast<int>(uniform(rng, -8.0, 8.0));
    double Tlo = Shi - (t2 - t1), Thi = Slo + (t2 - t1);
    for (int k = 0; k < std::abs(ulps); ++k) Tlo = std::nextafter(Tlo, ulps > 0 ? kInf : -kInf);
    if (c % 3 == 0) Tlo = uniform(rng, Slo - scale, Shi);
    if (c % 5 == 0) Thi = uniform(rng, std::max(Tlo, Slo), Shi + scale);
    if (!(Thi >= Tlo)) Thi = Tlo;
    const double margin = c % 4 == 0 ? 0.0 : 1e-11 * scale;
    double lo1 = ylo, hi1 = yhi, lo2 = ylo, hi2 = yhi;
    const bool ok1 = contractTermFrom(a, t1, t2, Slo, Shi, Tlo, Thi, margin, lo1, hi1);
    const bool ok2 = divided(a, Slo, Shi, Tlo, Thi, margin, lo2, hi2);
    ASSERT_EQ(ok1, ok2) << c;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(lo1), std::bit_cast<std::uint64_t>(lo2)) << c;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(hi1), std::bit_cast<std::uint64_t>(hi2)) << c;
    double lo3 = ylo, hi3 = yhi;
    ASSERT_EQ(contractTerm(a, Slo, Shi, Tlo, Thi, margin, lo3, hi3), ok2) << c;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(lo3), std::bit_cast<std::uint64_t>(lo2)) << c;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(hi3), std::bit_cast<std::uint64_t>(hi2)) << c;
    const bool stays = lo2 == ylo && hi2 == yhi;
    moved += stays ? 0 : 1;
    early += stays ? 1 : 0;
  }
  EXPECT_GT(moved, 10000);  // the edge cases are exercised on both sides
  EXPECT_GT(early, 10000);
}

TEST(LowerBoundInterval, AxisSlabs) {
  double kmin, kmax;
  EXPECT_TRUE(axisSlabs(-0.1, 0.1, 0.0, 0.05, kmin, kmax));
  EXPECT_EQ(kmin, 0.0);
  EXPECT_EQ(kmax, 0.0);
  EXPECT_FALSE(axisSlabs(0.2, 0.3, 0.0, 0.05, kmin, kmax));
  EXPECT_TRUE(axisSlabs(-0.1, 4.0 * kPi + 0.1, 0.0, 0.05, kmin, kmax));
  EXPECT_EQ(kmin, 0.0);
  EXPECT_EQ(kmax, 2.0);
  EXPECT_TRUE(axisSlabs(2.0 * kPi - 0.01, 2.0 * kPi + 0.01, 0.0, 0.0, kmin, kmax));
  EXPECT_EQ(kmin, 1.0);
}

// x_max against the integral of the pointwise largest rate profile min(a s, w + a (t - s), v).
TEST(LowerBoundReachableSet, MaxDisplacementIsTheLargestProfile) {
  std::mt19937_64 rng(21);
  for (int c = 0; c < 500; ++c) {
    const double V = uniform(rng, 0.1, 2.0), A = uniform(rng, 0.05, 1.0), t = uniform(rng, 0.0, 10.0);
    const double m = std::min(V, A * t), w = uniform(rng, -m, m);
    const int M = 20000;
    double x = 0.0;
    for (int k = 0; k < M; ++k) {
      const double s = (k + 0.5) * t / M;
      x += std::min({A * s, w + A * (t - s), V}) * t / M;
    }
    EXPECT_NEAR(doubleIntegratorMaxDisplacement(w, t, V, A), x, 1e-6 * (1.0 + V * t));
  }
}

// w_lo = rateLowerRoot inverts x_max; its slope (rateLowerSlope) matches finite differences; the
// terminal-rate interval contains [w_lo(D_lo), w_hi(D_hi)] and is empty beyond the reach.
TEST(LowerBoundReachableSet, RateRootsSlopesAndIntervals) {
  std::mt19937_64 rng(22);
  int slopes = 0;
  for (int c = 0; c < 2000; ++c) {
    const double V = uniform(rng, 0.1, 2.0), A = uniform(rng, 0.05, 1.0), t = uniform(rng, 0.1, 10.0);
    const double m = std::min(V, A * t);
    const double dmax = doubleIntegratorMaxDisplacement(m, t, V, A);
    const double D = uniform(rng, -dmax, dmax);
    const double w = rateLowerRoot(D, t, V, A);
    ASSERT_TRUE(std::isfinite(w));
    if (w > -m) {
      EXPECT_NEAR(doubleIntegratorMaxDisplacement(w, t, V, A), D, 1e-9 * (1.0 + dmax));
    }
    EXPECT_GE(doubleIntegratorMaxDisplacement(std::min(m, w + 1e-7), t, V, A), D - 1e-12);
    double v, s;
    if (rateLowerSlope(D, t, V, A, v, s)) {
      EXPECT_NEAR(v, w, 1e-9);
      const double h = 1e-7 * (1.0 + dmax);
      if (D + h < dmax * (1.0 - 1e-6) && v > -m + 1e-6) {
        const double fd = (rateLowerRoot(D + h, t, V, A) - rateLowerRoot(D - h, t, V, A)) / (2.0 * h);
        EXPECT_NEAR(s, fd, 1e-4 * (1.0 + std::abs(s)));
        ++slopes;
      }
    }
    double lo, hi;
    const double D2 = std::min(dmax, D + uniform(rng, 0.0, 0.5));
    ASSERT_TRUE(doubleIntegratorTerminalRates(D, D2, t, V, A, lo, hi));
    EXPECT_LE(lo, w);
    EXPECT_GE(hi, -rateLowerRoot(-D2, t, V, A));
    EXPECT_GE(lo, -m * (1.0 + 1e-15));
    EXPECT_LE(hi, m * (1.0 + 1e-15));
    EXPECT_FALSE(doubleIntegratorTerminalRates(dmax * 1.001 + 1e-9, dmax * 1.01 + 1e-9, t, V, A, lo, hi));
  }
  EXPECT_GT(slopes, 1000);
  EXPECT_EQ(rateLowerRoot(1e9, 1.0, 1.0, 1.0), kInf);
}

namespace {

/// Best-first toy: the minimum of f(x) = 1 + sum_k (x_k - z_k)^2 over a box, with the exact
/// interval minimum of f as the key and the value at the centre as the upper side.
struct ToyMin {
  std::vector<double> z;
  double upper = kInf;
  double tol = 1e-6;
  bool evaluate(double* lo, double* hi, BoxNode& node) {
    double f = 1.0, w = 0.0;
    node.split = -1;
    for (std::size_t k = 0; k < z.size(); ++k) {
      const double d = std::max({0.0, lo[k] - z[k], z[k] - hi[k]});
      f += d * d;
      if (hi[k] - lo[k] > w) {
        w = hi[k] - lo[k];
        node.split = static_cast<int>(k);
      }
    }
    node.key = std::max(node.key, f);
    return node.key < upper;
  }
  bool finished(const BoxNode& top, std::size_t) const { return top.key >= upper - tol; }
  BoxVisit visit(const double* lo, const double* hi, const BoxNode& node) {
    double f = 1.0;
    for (std::size_t k = 0; k < z.size(); ++k) f += std::pow(0.5 * (lo[k] + hi[k]) - z[k], 2);
    upper = std::min(upper, f);
    return node.key >= upper ? BoxVisit::Drop : BoxVisit::Expand;
  }
};

/// Depth-first toy: records the boxes in the order they are taken, to depth 2.
struct ToyOrder {
  bool lower_first = true;
  std::vector<double> taken;
  bool evaluate(double*, double*, BoxNode& node) {
    node.split = node.depth < 2 ? 0 : -1;
    node.lower_first = lower_first;
    return true;
  }
  bool finished(const BoxNode&, std::size_t) const { return false; }
  BoxVisit visit(const double* lo, const double*, const BoxNode&) {
    taken.push_back(lo[0]);
    return BoxVisit::Expand;
  }
};

}  // namespace

TEST(LowerBoundBoxSearch, BestFirstFindsTheKnownMinimum) {
  ToyMin ev{{0.3, -0.2, 0.77}};
  const double lo[3] = {-1.0, -1.0, -1.0}, hi[3] = {1.0, 1.0, 1.0};
  BoxSearch search(3, SearchOrder::BestFirst);
  EXPECT_EQ(search.run(lo, hi, 0.0, ev, 100000), SearchEnd::Finished);
  EXPECT_LE(search.openKey(), 1.0);  // a proven lower bound
  EXPECT_GE(std::min(search.openKey(), ev.upper), 1.0 - 1e-6 - 1e-12);
  EXPECT_LE(ev.upper - 1.0, 1e-6);
  const std::size_t boxes = search.boxes();
  ToyMin again{{0.3, -0.2, 0.77}};
  search.run(lo, hi, 0.0, again, 100000);
  EXPECT_EQ(search.boxes(), boxes);  // deterministic
  // A budget: at most max_boxes evaluations (a box is bisected only with room for both children),
  // and the open boxes still give a proven bound.
  ToyMin capped{{0.3, -0.2, 0.77}, kInf, 1e-12};
  EXPECT_EQ(search.run(lo, hi, 0.0, capped, 25), SearchEnd::Budget);
  EXPECT_EQ(search.boxes(), 25u);
  EXPECT_LE(search.openKey(), 1.0);
}

TEST(LowerBoundBoxSearch, DepthFirstOrderAndExhaustion) {
  const double lo[1] = {0.0}, hi[1] = {1.0};
  BoxSearch search(1, SearchOrder::DepthFirst);
  ToyOrder ev;
  EXPECT_EQ(search.run(lo, hi, 0.0, ev, 1000), SearchEnd::Exhausted);
  EXPECT_EQ(search.boxes(), 7u);
  EXPECT_EQ(ev.taken, (std::vector<double>{0.0, 0.0, 0.0, 0.25, 0.5, 0.5, 0.75}));
  ToyOrder rev;
  rev.lower_first = false;
  search.run(lo, hi, 0.0, rev, 1000);
  EXPECT_EQ(rev.taken, (std::vector<double>{0.0, 0.5, 0.75, 0.5, 0.0, 0.25, 0.0}));
  ToyOrder cut;
  EXPECT_EQ(search.run(lo, hi, 0.0, cut, 3), SearchEnd::Budget);
  EXPECT_EQ(search.boxes(), 3u);
}

// The position evaluator (planner/bound/link_box.hpp): a link-angle box around a goal posture is never
// excluded and keeps it through every contraction; boxes of a target beyond the reach are excluded.
TEST(LowerBoundLinkBox, NeverExcludesAGoalPostureAndExcludesFarTargets) {
  std::mt19937_64 rng(31);
  int kept = 0, excluded = 0;
  for (int c = 0; c < 300; ++c) {
    const int N = 1 + static_cast<int>(rng() % 7);
    const int n = 2 * N + static_cast<int>(rng() % 2);
    const SymmetricModel model = makeSymmetricModel(symdock::testing::makeChain(n, static_cast<symdock::testing::Dist>(rng() % 4), rng() % 100));
    VecX q0(N), g(N);
    for (int k = 0; k < N; ++k) {
      q0(k) = uniform(rng, -1.5, 1.5);
      g(k) = q0(k) + uniform(rng, -1.0, 1.0);
    }
    std::optional<double> axis;
    const double phi1 = model.c.dot(g);
    if (c % 3 == 0) axis = phi1 + uniform(rng, -0.05, 0.05);
    const Vec2 target = endA(model, g);
    LinkBox box(model, q0, GoalTarget(target, Vec2::Zero(), c % 2 ? 1e-3 : 0.0, axis, 0.06));
    for (int j = 0; j < N; ++j) box.setJointBounds(j, -4.0, 4.0);
    std::vector<double> phi(static_cast<std::size_t>(N)), lo(phi.size()), hi(phi.size());
    for (int i = N - 1; i >= 0; --i) phi[static_cast<std::size_t>(i)] = model.c(i) * g(i) + (i + 1 < N ? phi[static_cast<std::size_t>(i) + 1] : 0.0);
    const double r = std::pow(10.0, uniform(rng, -6.0, 0.0));
    for (std::size_t i = 0; i < phi.size(); ++i) {
      lo[i] = phi[i] - r * uniform(rng, 0.0, 1.0);
      hi[i] = phi[i] + r * uniform(rng, 0.0, 1.0);
    }
    ASSERT_TRUE(box.loadAndTest(lo.data(), hi.data())) << c;
    for (std::size_t i = 0; i < phi.size(); ++i) {
      ASSERT_LE(box.lower(static_cast<int>(i)), phi[i]) << c;
      ASSERT_GE(box.upper(static_cast<int>(i)), phi[i]) << c;
    }
    ++kept;
    LinkBox far(model, q0, GoalTarget(Vec2(2.0 * model.total_length, 0.0), Vec2::Zero(), 0.0, std::nullopt, 0.0));
    for (int j = 0; j < N; ++j) far.setJointBounds(j, -4.0, 4.0);
    std::vector<double> root_lo(phi.size()), root_hi(phi.size());
    far.rootBox(root_lo.data(), root_hi.data());
    if (!far.loadAndTest(root_lo.data(), root_hi.data())) ++excluded;
  }
  EXPECT_EQ(kept, 300);
  EXPECT_EQ(excluded, 300);
}

// The 2-D zonotope distance of the velocity tests (planner/bound/contact_box.hpp) against a dense scan
// of directions: F(w) = w . y0 - sum |w . g_k| maximised over unit w. Also the degenerate sets the
// sorted-breakpoint walk must get right: parallel and antiparallel generators (repeated
// breakpoints, arcs of pi), zero generators and generators along the axes (breakpoints at
// pseudo-angle 0, where the walk starts).
TEST(LowerBoundContactBox, ZonotopeSeparationIsTheMaximumOverDirections) {
  std::mt19937_64 rng(41);
  std::vector<BreakDir> scratch;
  for (int c = 0; c < 600; ++c) {
    const int G = static_cast<int>(rng() % 11);
    std::vector<Vec2> g(static_cast<std::size_t>(G) + 1);
    for (auto& v : g) v = Vec2(uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0));
    for (std::size_t k = 0; k < g.size() && c >= 300; ++k) {
      const int kind = static_cast<int>(rng() % 5);
      if (kind == 0 && k > 0) g[k] = uniform(rng, -2.0, 2.0) * g[k - 1];  // parallel or antiparallel
      if (kind == 1) g[k] = Vec2::Zero();
      if (kind == 2) g[k] = Vec2(0.0, uniform(rng, -1.0, 1.0));  // breakpoints at (+-1, 0)
      if (kind == 3) g[k] = Vec2(uniform(rng, -1.0, 1.0), 0.0);
    }
    if (c >= 500) {  // every generator parallel: two breakpoints, arcs of pi
      for (std::size_t k = 1; k < g.size(); ++k) g[k] = uniform(rng, -2.0, 2.0) * g[0];
    }
    const Vec2 y0(uniform(rng, -3.0, 3.0), uniform(rng, -3.0, 3.0));
    Vec2 w;
    const double F = zonotopeSeparation(y0, g.data(), G, w, scratch);
    auto f = [&](double a) {
      const Vec2 u(std::cos(a), std::sin(a));
      double v = u.dot(y0);
      for (int k = 0; k < G; ++k) v -= std::abs(u.dot(g[static_cast<std::size_t>(k)]));
      return v;
    };
    double best = -kInf;
    for (int m = 0; m < 20000; ++m) best = std::max(best, f(2.0 * kPi * m / 20000.0));
    EXPECT_GE(F, best - 1e-12) << c;
    double lip = y0.norm();  // F is Lipschitz in the angle with this constant (kinks at the breakpoints)
    for (int k = 0; k < G; ++k) lip += g[static_cast<std::size_t>(k)].norm();
    EXPECT_LE(F, best + lip * kPi / 20000.0) << c;  // the scan's resolution
    EXPECT_NEAR(w.norm(), 1.0, 1e-12);
    EXPECT_NEAR(f(std::atan2(w.y(), w.x())), F, 1e-12);
  }
}
