// symdock — the sparse symmetric indefinite LDL^T solver of the small collocation KKT systems,
// behind the MA27 calling convention Ipopt 3.11 uses for `linear_solver ma27` (docs/physics.md §10
// "Solver", "The small-system KKT solver").
//
// Method. MA27AD orders the pattern with AMD (SuiteSparse) and stores the order in IKEEP. MA27BD
// equilibrates the matrix symmetrically (three Ruiz sweeps) and eliminates in that order on a dense
// scratch copy of the lower triangle, with threshold pivoting: a 1x1 pivot d is taken when
// |d| >= u max_j |a_jk| (u = CNTL(1)); one that fails (a constraint row with its zero diagonal,
// before any of its variables) is deferred and tried again whenever one of its neighbours has been
// eliminated; one that fails again is paired into a 2x2 pivot under MA27's stability test. Pivots
// that pass neither form the remainder, whose Schur complement is factorized densely by LAPACK's
// Bunch-Kaufman (dsytrf). The inertia is the count of negative pivots (a 2x2 pivot's by its
// determinant and trace) plus the remainder's; an exactly zero remainder pivot makes the matrix
// singular. MA27CD solves with the sparse columns, the 2x2 blocks and the remainder's factor.
//
// Contract (as MA27's, the parts Ipopt reads). Entries are 1-based (IRN, ICN), either triangle,
// duplicates summed; an index out of range: INFO(1) = 1 (Ipopt stops). MA27BD: INFO(1) = 0 and
// INFO(15) the number of negative eigenvalues; 3 when singular; -3 / -4 when LIW / LA is too small,
// with the size needed in INFO(2) (Ipopt grows them and calls again); -5 for a non-finite entry.
// Everything the back-solve needs lives in the caller's IKEEP, IW and A; the scratch of a
// factorization is per thread, so solvers in several threads run at once.
#pragma once

#include <vector>

namespace symdock::kkt {

extern "C" {
void symdock_ma27id(int* icntl, double* cntl);
void symdock_ma27ad(int* n, int* nz, const int* irn, const int* icn, int* iw, int* liw, int* ikeep, int* iw1,
                    int* nsteps, int* iflag, int* icntl, double* cntl, int* info, double* ops);
void symdock_ma27bd(int* n, int* nz, const int* irn, const int* icn, double* a, int* la, int* iw, int* liw,
                    int* ikeep, int* nsteps, int* maxfrt, int* iw1, int* icntl, double* cntl, int* info);
void symdock_ma27cd(int* n, double* a, int* la, int* iw, int* liw, double* w, int* maxfrt, double* rhs,
                    int* iw1, int* nsteps, int* icntl, double* cntl);
}

/// Status of a factorization (SparseLdl::factor).
enum class LdlStatus { Ok, Singular, NonFinite };

/// The same solver through one object that owns its arrays (tests, C++ users): the calls Ipopt makes,
/// growing the arrays as Ipopt does when MA27BD asks for more.
class SparseLdl {
 public:
  /// Pattern of an n x n symmetric matrix, 0-based (row, col) pairs in either triangle. Throws
  /// std::invalid_argument for an index out of range.
  SparseLdl(int n, const std::vector<int>& rows, const std::vector<int>& cols);
  /// Values in the order of the pattern; pivot tolerance u in (0, 1] (0.1: MA27's default).
  LdlStatus factor(const std::vector<double>& values, double pivot_tolerance = 0.1);
  /// Solves A x = b in place (after an Ok factor()).
  void solve(std::vector<double>& rhs);
  int negativeEigenvalues() const { return negative_; }
  int remainderSize() const;  ///< pivots left to the dense Bunch-Kaufman factorization

 private:
  int n_ = 0, nz_ = 0, nsteps_ = 0, maxfrt_ = 0, negative_ = 0;
  std::vector<int> irn_, icn_, ikeep_, iw_;
  std::vector<double> a_;
  int icntl_[30] = {};
  double cntl_[5] = {};
};

}  // namespace symdock::kkt
