// The small-system KKT solver (planner/kkt_solver.hpp): solutions against the residual, inertia
// against a dense eigen-decomposition, and the MA27 contract Ipopt relies on.
#include "planner/kkt_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <vector>

using namespace symdock::kkt;

namespace {

struct Triplets {
  int n = 0;
  std::vector<int> rows, cols;
  std::vector<double> values;
  void add(int i, int j, double v) {
    rows.push_back(i);
    cols.push_back(j);
    values.push_back(v);
  }
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t t = 0; t < rows.size(); ++t) {
      a(rows[t], cols[t]) += values[t];
      if (rows[t] != cols[t]) a(cols[t], rows[t]) += values[t];
    }
    return a;
  }
};

/// [H J^T; J 0] as Ipopt assembles it: H sparse and symmetric (banded plus random couplings, shifted
/// by `shift`, so that it may be indefinite), J with a structurally full row rank; the lower
/// triangle, some entries split in two halves given in the other triangle (they are summed).
Triplets randomKkt(int nx, int m, double shift, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal;
  std::uniform_int_distribution<int> col(0, nx - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Triplets k;
  k.n = nx + m;
  for (int i = 0; i < nx; ++i) {
    k.add(i, i, 2.0 + shift + std::abs(normal(gen)));
    if (i + 1 < nx) k.add(i + 1, i, 0.5 * normal(gen));
    if (unit(gen) < 0.2) {
      const int j = col(gen);
      if (j < i) k.add(i, j, 0.3 * normal(gen));
    }
  }
  for (int r = 0; r < m; ++r) {
    const int row = nx + r;
    const int lead = (r * nx) / m;  // distinct leading columns: full row rank
    k.add(row, lead, 1.0 + std::abs(normal(gen)));
    for (int e = 0; e < 3; ++e) {
      const int j = col(gen);
      if (j == lead) continue;
      const double v = normal(gen);
      if (unit(gen) < 0.3) {  // split between the two triangles
        k.add(row, j, 0.5 * v);
        k.add(j, row, 0.5 * v);
      } else {
        k.add(row, j, v);
      }
    }
  }
  return k;
}

int denseNegative(const Eigen::MatrixXd& a) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(a);
  int negative = 0;
  for (int i = 0; i < a.rows(); ++i) negative += eig.eigenvalues()(i) < 0.0 ? 1 : 0;
  return negative;
}

double relativeResidual(const Eigen::MatrixXd& a, const std::vector<double>& x, const Eigen::VectorXd& b) {
  const Eigen::VectorXd xv = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  return (a * xv - b).lpNorm<Eigen::Infinity>() /
         (a.lpNorm<Eigen::Infinity>() * xv.lpNorm<Eigen::Infinity>() + b.lpNorm<Eigen::Infinity>());
}

}  // namespace

TEST(KktSolver, SolvesRandomKktSystemsWithTheirInertia) {
  int cases = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    for (const double shift : {0.0, -2.5, -4.0}) {  // H positive definite, then indefinite
      const int nx = 20 + static_cast<int>(seed) * 9, m = 5 + static_cast<int>(seed) * 4;
      const Triplets k = randomKkt(nx, m, shift, seed);
      const Eigen::MatrixXd a = k.dense();
      SparseLdl ldl(k.n, k.rows, k.cols);
      ASSERT_EQ(ldl.factor(k.values), LdlStatus::Ok) << "seed " << seed << " shift " << shift;
      EXPECT_EQ(ldl.negativeEigenvalues(), denseNegative(a)) << "seed " << seed << " shift " << shift;
      std::mt19937 gen(seed + 100);
      std::normal_distribution<double> normal;
      Eigen::VectorXd b(k.n);
      for (int i = 0; i < k.n; ++i) b(i) = normal(gen);
      std::vector<double> x(b.data(), b.data() + k.n);
      ldl.solve(x);
      EXPECT_LT(relativeResidual(a, x, b), 1e-12) << "seed " << seed << " shift " << shift;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 36);
}

// With H positive definite, every constraint row is deferred only until one of its variables has
// been eliminated: no pivot is left to the dense remainder, and the inertia is (nx, m, 0).
TEST(KktSolver, ConstraintRowsWaitForTheirVariables) {
  const Triplets k = randomKkt(60, 25, 0.0, 7);
  SparseLdl ldl(k.n, k.rows, k.cols);
  ASSERT_EQ(ldl.factor(k.values), LdlStatus::Ok);
  EXPECT_EQ(ldl.remainderSize(), 0);
  EXPECT_EQ(ldl.negativeEigenvalues(), 25);
}

// [[0, 1], [1, 0]] beside a 1x1: no 1x1 pivot passes for the block, which is taken as a 2x2 pivot;
// eigenvalues +1, -1 and -3.
TEST(KktSolver, ZeroDiagonalBlockIsATwoByTwoPivot) {
  Triplets k;
  k.n = 3;
  k.add(1, 0, 1.0);
  k.add(0, 0, 0.0);
  k.add(1, 1, 0.0);
  k.add(2, 2, -3.0);
  SparseLdl ldl(k.n, k.rows, k.cols);
  ASSERT_EQ(ldl.factor(k.values), LdlStatus::Ok);
  EXPECT_EQ(ldl.remainderSize(), 0);
  EXPECT_EQ(ldl.negativeEigenvalues(), 2);
  std::vector<double> x = {2.0, 5.0, 6.0};  // x = (5, 2, -2)
  ldl.solve(x);
  EXPECT_DOUBLE_EQ(x[0], 5.0);
  EXPECT_DOUBLE_EQ(x[1], 2.0);
  EXPECT_DOUBLE_EQ(x[2], -2.0);
}

// At the strictest threshold (u = 1) pivots that pass neither test are left to the dense
// Bunch-Kaufman remainder: still the exact inertia and an accurate solution.
TEST(KktSolver, StrictThresholdLeavesAnAccurateRemainder) {
  int with_remainder = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const Triplets k = randomKkt(50, 20, -2.5, seed);
    const Eigen::MatrixXd a = k.dense();
    SparseLdl ldl(k.n, k.rows, k.cols);
    ASSERT_EQ(ldl.factor(k.values, 1.0), LdlStatus::Ok);
    with_remainder += ldl.remainderSize() > 0 ? 1 : 0;
    EXPECT_EQ(ldl.negativeEigenvalues(), denseNegative(a)) << "seed " << seed;
    Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(k.n, -1.0, 2.0);
    std::vector<double> x(b.data(), b.data() + k.n);
    ldl.solve(x);
    EXPECT_LT(relativeResidual(a, x, b), 1e-13) << "seed " << seed;
  }
  EXPECT_GT(with_remainder, 0);
}

TEST(KktSolver, ExactlySingularIsReported) {
  Triplets k;  // variable 1 has no entry but its zero diagonal
  k.n = 3;
  k.add(0, 0, 2.0);
  k.add(1, 1, 0.0);
  k.add(2, 0, 1.0);
  SparseLdl ldl(k.n, k.rows, k.cols);
  EXPECT_EQ(ldl.factor(k.values), LdlStatus::Singular);
  Triplets two;  // rank one: [[1, 1], [1, 1]]
  two.n = 2;
  two.add(0, 0, 1.0);
  two.add(1, 0, 1.0);
  two.add(1, 1, 1.0);
  SparseLdl rank_one(two.n, two.rows, two.cols);
  EXPECT_EQ(rank_one.factor(two.values), LdlStatus::Singular);
}

TEST(KktSolver, NonFiniteAndOutOfRangeEntries) {
  Triplets k;
  k.n = 2;
  k.add(0, 0, 1.0);
  k.add(1, 1, std::nan(""));
  SparseLdl ldl(k.n, k.rows, k.cols);
  EXPECT_EQ(ldl.factor(k.values), LdlStatus::NonFinite);
  EXPECT_THROW(SparseLdl(2, {0, 2}, {0, 0}), std::invalid_argument);
  int n = 2, nz = 2, liw = 20, iflag = 0, nsteps = 0, info[20];
  int icntl[30], irn[2] = {1, 3}, icn[2] = {1, 1}, iw[20], ikeep[6], iw1[4];
  double cntl[5], ops = 0.0;
  symdock_ma27id(icntl, cntl);
  symdock_ma27ad(&n, &nz, irn, icn, iw, &liw, ikeep, iw1, &nsteps, &iflag, icntl, cntl, info, &ops);
  EXPECT_EQ(info[0], 1);  // as MA27: an index out of range
  EXPECT_EQ(info[1], 2);
}

// The storage protocol Ipopt follows: too small an LA (or LIW) is answered with -4 (-3) and the size
// needed, which then factors; the factor lives in the caller's arrays.
TEST(KktSolver, AsksForTheStorageItNeeds) {
  const Triplets k = randomKkt(40, 15, -2.5, 3);
  int n = k.n, nz = static_cast<int>(k.rows.size()), liw = 2 * (2 * nz + 3 * n + 1), iflag = 0, nsteps = 0;
  int info[20], icntl[30];
  double cntl[5], ops = 0.0;
  std::vector<int> irn(k.rows.size()), icn(k.cols.size());
  for (std::size_t t = 0; t < k.rows.size(); ++t) {
    irn[t] = k.rows[t] + 1;
    icn[t] = k.cols[t] + 1;
  }
  std::vector<int> iw(static_cast<std::size_t>(liw)), ikeep(3 * static_cast<std::size_t>(n)),
      iw1(2 * static_cast<std::size_t>(n));
  symdock_ma27id(icntl, cntl);
  cntl[0] = 0.1;
  symdock_ma27ad(&n, &nz, irn.data(), icn.data(), iw.data(), &liw, ikeep.data(), iw1.data(), &nsteps, &iflag, icntl,
                 cntl, info, &ops);
  ASSERT_EQ(info[0], 0);
  std::vector<double> a(static_cast<std::size_t>(nz) + 1);
  std::copy(k.values.begin(), k.values.end(), a.begin());
  int la = static_cast<int>(a.size()), maxfrt = 0;
  liw = info[5];
  iw.assign(static_cast<std::size_t>(liw), 0);
  symdock_ma27bd(&n, &nz, irn.data(), icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(), &nsteps, &maxfrt,
                 iw1.data(), icntl, cntl, info);
  ASSERT_EQ(info[0], -4);
  ASSERT_GT(info[1], la);
  a.resize(static_cast<std::size_t>(info[1]));
  la = info[1];
  int small_liw = 20;
  symdock_ma27bd(&n, &nz, irn.data(), icn.data(), a.data(), &la, iw.data(), &small_liw, ikeep.data(), &nsteps,
                 &maxfrt, iw1.data(), icntl, cntl, info);
  ASSERT_EQ(info[0], -3);
  ASSERT_GT(info[1], small_liw);
  symdock_ma27bd(&n, &nz, irn.data(), icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(), &nsteps, &maxfrt,
                 iw1.data(), icntl, cntl, info);
  ASSERT_EQ(info[0], 0);
  const Eigen::MatrixXd dense = k.dense();
  EXPECT_EQ(info[14], denseNegative(dense));
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  std::vector<double> x(b.data(), b.data() + n), w(static_cast<std::size_t>(maxfrt));
  std::vector<int> iw1c(static_cast<std::size_t>(nsteps));
  symdock_ma27cd(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, x.data(), iw1c.data(), &nsteps, icntl, cntl);
  EXPECT_LT(relativeResidual(dense, x, b), 1e-12);
}

// The scratch of a thread is reused from one system to the next, and is remapped when a larger one
// needs more than it has (the triangle of 700 rows is 2.2 MB, of 1,008 rows 4.6 MB): a small system
// factorized before, between and after them gives the same bits, and each large one solves with
// H positive definite's inertia, m negative eigenvalues.
TEST(KktSolver, TheScratchIsTheSameAcrossSizesAndRemaps) {
  const Triplets small = randomKkt(30, 10, -2.5, 3);
  const auto solveSmall = [&]() {
    SparseLdl ldl(small.n, small.rows, small.cols);
    EXPECT_EQ(ldl.factor(small.values), LdlStatus::Ok);
    std::vector<double> x(static_cast<std::size_t>(small.n), 1.0);
    ldl.solve(x);
    return x;
  };
  const std::vector<double> first = solveSmall();
  for (const int nx : {500, 720}) {
    const int m = nx * 2 / 5;
    const Triplets k = randomKkt(nx, m, 0.0, static_cast<unsigned>(nx));
    SparseLdl ldl(k.n, k.rows, k.cols);
    ASSERT_EQ(ldl.factor(k.values), LdlStatus::Ok) << nx;
    EXPECT_EQ(ldl.negativeEigenvalues(), m) << nx;
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(k.n, -1.0, 1.0);
    std::vector<double> x(b.data(), b.data() + k.n);
    ldl.solve(x);
    EXPECT_LT(relativeResidual(k.dense(), x, b), 1e-12) << nx;
    const std::vector<double> again = solveSmall();
    ASSERT_EQ(again.size(), first.size());
    for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(again[i], first[i]) << nx << " entry " << i;
  }
}
