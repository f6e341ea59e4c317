// symdock — the interface between the core and the Ipopt module libsymdock_ipopt.so
// (docs/architecture.md "The run-time modules"). The module (planner/ipopt_solver.cpp) is the only
// code that links Ipopt (and its MUMPS, SCOTCH, OpenBLAS, LAPACK and gfortran libraries): the
// IpoptApplication and its options, the TNLP, the solve under the process-wide MUMPS lock and
// Ipopt's statistics. The core's IpoptSolver (planner/ipopt_client.cpp) keeps the rest: the
// transcription behind IpoptNlp, the deadline, the status mapping and the result.
//
// C++ across the boundary (the core and the module are built by the same compiler and standard
// library): the core finds one C-linkage function, symdock_ipopt_module_api(), which returns the
// module's IpoptModule. The module calls back into the core only through IpoptNlp: it needs no
// symbol of the core. IpoptOptions (planner/ipopt_solver.hpp) crosses as it is.
#pragma once

#include "planner/ipopt_solver.hpp"

#include <memory>
#include <string>
#include <vector>

namespace symdock::ipopt_module {

/// The interface's version: the core refuses a module with another one.
inline constexpr int kAbi = 1;
inline constexpr const char* kFile = "libsymdock_ipopt.so";
inline constexpr const char* kSymbol = "symdock_ipopt_module_api";
/// The BLAS that Ipopt and MUMPS link, by its soname (the library Debian's alternatives select):
/// preloaded before the module (module_loader_detail.hpp loadModule's `preload`).
inline constexpr const char* kBlasSoname = "libblas.so.3";

/// The NLP as Ipopt's TNLP asks for it (the core's adapter over CollocationProblem). Arrays are
/// Ipopt's (0-based indices); bounds may be +-infinity (the module maps them to Ipopt's).
class IpoptNlp {
 public:
  virtual int variables() = 0;
  virtual int constraints() = 0;
  virtual int jacobianNonzeros() = 0;
  virtual int hessianNonzeros() = 0;  ///< lower triangle; asked for with the exact Hessian only
  virtual void bounds(double* x_lower, double* x_upper, double* g_lower, double* g_upper) = 0;
  virtual void startingPoint(double* x) = 0;
  virtual double objective(const double* x) = 0;
  virtual void objectiveGradient(const double* x, double* grad) = 0;
  virtual void constraintValues(const double* x, double* g) = 0;
  virtual void jacobianPattern(int* rows, int* cols) = 0;
  virtual void jacobianValues(const double* x, double* values) = 0;
  virtual void hessianPattern(int* rows, int* cols) = 0;
  virtual void hessianValues(const double* x, double obj_factor, const double* lambda, double* values) = 0;
  /// The solve's deadline has expired: the derivatives and the intermediate callback stop the solve
  /// (ipopt_solver.hpp IpoptSolver::solve).
  virtual bool stopRequested() const = 0;

 protected:
  ~IpoptNlp() = default;
};

/// Ipopt's ApplicationReturnStatus as the core maps it (ipopt_solver.hpp, "Status mapping").
enum class IpoptOutcome {
  Succeeded,                ///< Solve_Succeeded
  Acceptable,               ///< Solved_To_Acceptable_Level
  Infeasible,               ///< Infeasible_Problem_Detected
  RestorationFailed,        ///< Restoration_Failed
  SearchDirectionTooSmall,  ///< Search_Direction_Becomes_Too_Small
  IterationLimit,           ///< Maximum_Iterations_Exceeded, Maximum_CpuTime_Exceeded
  Other,                    ///< everything else, and exceptions
};

struct IpoptSolve {
  IpoptOutcome outcome = IpoptOutcome::Other;
  std::string status;       ///< Ipopt's status name (Solve_Succeeded, ...)
  std::string message;      ///< an exception's message ("" when none was thrown)
  int iterations = 0;       ///< Ipopt's iteration count
  double time = 0.0;        ///< wall clock of the solve [s]
  std::vector<double> x;    ///< the final point (finalize_solution); empty when Ipopt gave none
  std::string kkt_solver;   ///< the KKT solver it used: "small" or "mumps" (IpoptOptions::kkt_solver)
};

/// One IpoptApplication, created and initialised once (ipopt_solver.hpp). Used by one thread at a
/// time; its destructor runs under the MUMPS lock.
class IpoptModuleSolver {
 public:
  virtual ~IpoptModuleSolver() = default;
  virtual IpoptSolve solve(IpoptNlp& nlp) = 0;
};

class IpoptModule {
 public:
  virtual int abi() const = 0;  ///< kAbi of the module's build
  /// A new application with these options. Throws std::runtime_error when Ipopt rejects an option
  /// or fails to initialise.
  virtual std::unique_ptr<IpoptModuleSolver> makeSolver(const IpoptOptions& options) const = 0;

 protected:
  ~IpoptModule() = default;
};

/// The module, loaded on the first call (module_loader_detail.hpp; thread-safe, a failure kept).
/// Throws module_detail::ModuleError (exit 20) when it cannot be loaded.
const IpoptModule& ipoptModule();

}  // namespace symdock::ipopt_module

extern "C" {
/// The module's one exported function (static storage, never null).
__attribute__((visibility("default"))) const symdock::ipopt_module::IpoptModule* symdock_ipopt_module_api();
}
