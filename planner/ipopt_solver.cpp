// symdock — the Ipopt module libsymdock_ipopt.so (planner/ipopt_module_detail.hpp, docs/architecture.md
// "The run-time modules"): the only file that includes Ipopt (ipopt_solver.hpp: the transcription
// does not know its solver). The IpoptApplication and its options, the TNLP over the core's
// IpoptNlp, the solve under the MUMPS lock, and the module's exported function. Uses no symbol of
// the core (the core's IpoptSolver is planner/ipopt_client.cpp).
#include "planner/ipopt_module_detail.hpp"

#include "planner/kkt_solver.hpp"

#include <HSLLoader.h>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

extern "C" void SCOTCH_randomReset(void);  // libscotch (scotch.h): the ordering's random state

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

namespace symdock {

namespace {

constexpr double kIpoptInf = 2e19;  // beyond nlp_lower/upper_bound_inf (1e19)

double toIpopt(double b) {
  if (b == std::numeric_limits<double>::infinity()) return kIpoptInf;
  if (b == -std::numeric_limits<double>::infinity()) return -kIpoptInf;
  return b;
}

const char* statusName(Ipopt::ApplicationReturnStatus s) {
  using namespace Ipopt;
  switch (s) {
    case Solve_Succeeded: return "Solve_Succeeded";
    case Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Diverging_Iterates: return "Diverging_Iterates";
    case User_Requested_Stop: return "User_Requested_Stop";
    case Feasible_Point_Found: return "Feasible_Point_Found";
    case Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Restoration_Failed: return "Restoration_Failed";
    case Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Invalid_Option: return "Invalid_Option";
    case Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Unrecoverable_Exception: return "Unrecoverable_Exception";
    case NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Insufficient_Memory: return "Insufficient_Memory";
    case Internal_Error: return "Internal_Error";
  }
  return "Unknown";
}

/// Ipopt's status as the core maps it (ipopt_module_detail.hpp).
ipopt_module::IpoptOutcome outcomeOf(Ipopt::ApplicationReturnStatus s) {
  using ipopt_module::IpoptOutcome;
  using namespace Ipopt;
  switch (s) {
    case Solve_Succeeded: return IpoptOutcome::Succeeded;
    case Solved_To_Acceptable_Level: return IpoptOutcome::Acceptable;
    case Infeasible_Problem_Detected: return IpoptOutcome::Infeasible;
    case Restoration_Failed: return IpoptOutcome::RestorationFailed;
    case Search_Direction_Becomes_Too_Small: return IpoptOutcome::SearchDirectionTooSmall;
    case Maximum_Iterations_Exceeded:
    case Maximum_CpuTime_Exceeded: return IpoptOutcome::IterationLimit;
    default: return IpoptOutcome::Other;
  }
}

/// The one lock of every call into MUMPS in this process (ipopt_solver.hpp, "Threads"). It also
/// covers the other process-wide state Ipopt 3.11 touches, all of it inside OptimizeTNLP: drand48()
/// (derivative checker, dependent-constraint detection), the handle of the HSL library loader
/// (LSL_loadHSL, when the algorithm builder looks for MC19 scaling) and IpoptAlgorithm's static
/// copyright-banner flag.
std::mutex& mumpsMutex() {
  static std::mutex mutex;
  return mutex;
}

/// Debian's SCOTCH 7 orders with a pool of threads (pinned with sched_setaffinity) unless
/// SCOTCH_PTHREAD_NUMBER says otherwise. A KKT ordering is far too small to gain from them, and on a
/// loaded machine the hand-offs between them cost more wall time than the ordering itself; the
/// campaign threads (docs/architecture.md "Threads and determinism") must not be pinned either. So
/// the first IpoptSolver sets it to 1, unless the user's environment already sets it.
void useOneScotchThread() {
  static const bool once = [] {
    ::setenv("SCOTCH_PTHREAD_NUMBER", "1", /*overwrite=*/0);
    return true;
  }();
  (void)once;
}

/// Ipopt's `linear_solver ma27` calls the MA27 routines through the pointers of its HSL loader; they
/// are set to the small-system KKT solver's (planner/kkt_solver.hpp) once, so no libhsl is looked for.
void registerSmallKktSolver() {
  static const bool once = [] {
    LSL_setMA27(&kkt::symdock_ma27ad, &kkt::symdock_ma27bd, &kkt::symdock_ma27cd, &kkt::symdock_ma27id);
    return true;
  }();
  (void)once;
}

/// TNLP over the core's IpoptNlp (a CollocationProblem). Callbacks forward; the final point is
/// kept for the result.
class CollocationTNLP : public Ipopt::TNLP {
 public:
  CollocationTNLP(ipopt_module::IpoptNlp& p, bool exact_hessian) : p_(p), exact_hessian_(exact_hessian) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = p_.variables();
    m = p_.constraints();
    nnz_jac_g = p_.jacobianNonzeros();
    nnz_h_lag = exact_hessian_ ? p_.hessianNonzeros() : 0;  // 0: limited-memory
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    p_.bounds(x_l, x_u, g_l, g_u);
    for (Ipopt::Index i = 0; i < n; ++i) {
      x_l[i] = toIpopt(x_l[i]);
      x_u[i] = toIpopt(x_u[i]);
    }
    for (Ipopt::Index i = 0; i < m; ++i) {
      g_l[i] = toIpopt(g_l[i]);
      g_u[i] = toIpopt(g_u[i]);
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool init_lambda, Ipopt::Number*) override {
    if (init_z || init_lambda) return false;  // no multiplier warm start (warm_start_init_point = no)
    if (init_x) p_.startingPoint(x);
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    obj_value = p_.objective(x);
    return std::isfinite(obj_value);
  }
  // The derivatives are evaluated at the current iterate, once per iteration before its
  // factorizations: once the deadline has expired they report an evaluation error, which ends the
  // solve at once (Invalid_Number_Detected; the caller checks the deadline), without waiting for
  // the iteration's factorizations and line search to reach intermediate_callback. The values at
  // trial points (eval_f, eval_g) are left alone: the line search would cut its step on an error.
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) override {
    if (p_.stopRequested()) return false;
    p_.objectiveGradient(x, grad_f);
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    p_.constraintValues(x, g);
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (values == nullptr) {
      p_.jacobianPattern(iRow, jCol);
    } else {
      if (p_.stopRequested()) return false;
      p_.jacobianValues(x, values);
    }
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol,
              Ipopt::Number* values) override {
    if (values == nullptr) {
      p_.hessianPattern(iRow, jCol);
    } else {
      if (p_.stopRequested()) return false;
      p_.hessianValues(x, obj_factor, lambda, values);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_final_.assign(x, x + n);
  }

  /// Once per iteration: false stops the solve (User_Requested_Stop) when the deadline has expired.
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return !p_.stopRequested();
  }

  /// The final point (empty when Ipopt reached no finalize_solution).
  std::vector<double>& finalPoint() { return x_final_; }

 private:
  ipopt_module::IpoptNlp& p_;
  bool exact_hessian_;
  std::vector<double> x_final_;
};

/// One IpoptApplication (ipopt_module_detail.hpp IpoptModuleSolver).
class ModuleSolver final : public ipopt_module::IpoptModuleSolver {
 public:
  explicit ModuleSolver(const IpoptOptions& options);
  ~ModuleSolver() override;
  ModuleSolver(const ModuleSolver&) = delete;
  ModuleSolver& operator=(const ModuleSolver&) = delete;
  ipopt_module::IpoptSolve solve(ipopt_module::IpoptNlp& nlp) override;

 private:
  IpoptOptions options_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

ModuleSolver::ModuleSolver(const IpoptOptions& options) : options_(options) {
  // Ipopt 3.11 creates no MUMPS instance here (OptimizeTNLP does); the lock keeps the set-up
  // serialised with every MUMPS call anyway, whatever a linear-solver or option registration does.
  const std::lock_guard<std::mutex> lock(mumpsMutex());
  useOneScotchThread();
  registerSmallKktSolver();
  if (options_.kkt_solver != "auto" && options_.kkt_solver != "mumps" && options_.kkt_solver != "small") {
    throw std::runtime_error("IpoptSolver: kkt_solver must be auto, mumps or small, not " + options_.kkt_solver);
  }
  app_ = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *app_->Options();
  bool ok = true;
  ok &= o.SetStringValue("sb", "yes");
  ok &= o.SetIntegerValue("print_level", options_.print_level);
  ok &= o.SetNumericValue("tol", options_.tol);
  ok &= o.SetNumericValue("acceptable_tol", options_.acceptable_tol);
  ok &= o.SetIntegerValue("max_iter", options_.max_iter);
  ok &= o.SetNumericValue("max_cpu_time", options_.max_cpu_time);
  ok &= o.SetNumericValue("constr_viol_tol", options_.constr_viol_tol);
  ok &= o.SetStringValue("hessian_approximation", options_.exact_hessian ? "exact" : "limited-memory");
  ok &= o.SetIntegerValue("limited_memory_max_history", options_.lbfgs_history);
  ok &= o.SetStringValue("mu_strategy", options_.mu_strategy);
  ok &= o.SetNumericValue("mu_init", options_.mu_init);
  ok &= o.SetIntegerValue("mumps_pivot_order", options_.mumps_pivot_order);
  ok &= o.SetStringValue("linear_solver", "mumps");
  ok &= o.SetIntegerValue("mumps_mem_percent", options_.mumps_mem_percent);
  ok &= o.SetIntegerValue("min_refinement_steps", options_.min_refinement_steps);
  // MC19 (HSL) is not there to scale the small solver's systems; MUMPS scales its own.
  ok &= o.SetStringValue("linear_system_scaling", "none");
  ok &= o.SetNumericValue("ma27_pivtol", options_.small_kkt_pivtol);
  ok &= o.SetNumericValue("ma27_pivtolmax", options_.small_kkt_pivtolmax);
  // MA27AD's storage estimate has its own margin (kkt_solver.cpp); a factorization that needs more
  // asks for exactly that.
  ok &= o.SetNumericValue("ma27_la_init_factor", 1.0);
  ok &= o.SetNumericValue("ma27_liw_init_factor", 1.0);
  ok &= o.SetNumericValue("ma27_meminc_factor", 1.5);
  if (options_.derivative_test) {
    ok &= o.SetStringValue("derivative_test", "first-order");
    ok &= o.SetNumericValue("derivative_test_tol", options_.derivative_test_tol);
  }
  if (!ok) throw std::runtime_error("IpoptSolver: Ipopt rejected an option");
  // An empty options-file name: no stray "ipopt.opt" in the working directory changes a plan.
  const Ipopt::ApplicationReturnStatus st = app_->Initialize(options_.options_file);
  if (st != Ipopt::Solve_Succeeded) {
    throw std::runtime_error(std::string("IpoptSolver: Initialize failed: ") + statusName(st));
  }
}

ModuleSolver::~ModuleSolver() {
  // The application still owns the algorithm of the last solve, whose MUMPS instance is terminated
  // (JOB = -2) when it is released: under the lock, like every other MUMPS call.
  const std::lock_guard<std::mutex> lock(mumpsMutex());
  app_ = nullptr;
}

ipopt_module::IpoptSolve ModuleSolver::solve(ipopt_module::IpoptNlp& nlp) {
  ipopt_module::IpoptSolve result;
  Ipopt::SmartPtr<CollocationTNLP> tnlp = new CollocationTNLP(nlp, options_.exact_hessian);
  const auto t0 = std::chrono::steady_clock::now();
  Ipopt::ApplicationReturnStatus st = Ipopt::Internal_Error;
  const bool small = options_.kkt_solver == "small" ||
                     (options_.kkt_solver == "auto" && nlp.variables() + nlp.constraints() <= options_.small_kkt_max);
  result.kkt_solver = small ? "small" : "mumps";
  if (!app_->Options()->SetStringValue("linear_solver", small ? "ma27" : "mumps")) {
    throw std::runtime_error("IpoptSolver: Ipopt rejected the linear solver");
  }
  try {
    // OptimizeTNLP builds a new algorithm (a new MUMPS instance: JOB = -1), releases the previous
    // one (JOB = -2) and factorizes and solves with MUMPS: one at a time per process.
    const std::lock_guard<std::mutex> lock(mumpsMutex());
    // SCOTCH's orderings draw from one process-wide random stream: reset, every solve orders the
    // KKT as the first solve of a process does, so plans do not depend on what was solved before.
    SCOTCH_randomReset();
    st = app_->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(tnlp)));
  } catch (const std::exception& e) {
    result.message = std::string("exception in Ipopt: ") + e.what();
    st = Ipopt::NonIpopt_Exception_Thrown;
  } catch (...) {
    result.message = "unknown exception in Ipopt";
    st = Ipopt::Unrecoverable_Exception;
  }
  result.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.status = statusName(st);
  result.outcome = outcomeOf(st);
  const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app_->Statistics();
  result.iterations = IsValid(stats) ? stats->IterationCount() : 0;
  result.x = std::move(tnlp->finalPoint());
  return result;
}

class Module final : public ipopt_module::IpoptModule {
 public:
  int abi() const override { return ipopt_module::kAbi; }
  std::unique_ptr<ipopt_module::IpoptModuleSolver> makeSolver(const IpoptOptions& options) const override {
    return std::make_unique<ModuleSolver>(options);
  }
};

}  // namespace

}  // namespace symdock

extern "C" const symdock::ipopt_module::IpoptModule* symdock_ipopt_module_api() {
  static const symdock::Module module;
  return &module;
}
