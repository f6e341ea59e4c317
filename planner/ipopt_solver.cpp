// The only file that includes Ipopt (ipopt_solver.hpp: the transcription does not know its solver).
#include "planner/ipopt_solver.hpp"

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

/// A sparsity pattern (row and column of every nonzero) into Ipopt's index arrays.
void copyPattern(const std::vector<int>& rows, const std::vector<int>& cols, Ipopt::Index n, Ipopt::Index* iRow,
                 Ipopt::Index* jCol) {
  for (Ipopt::Index i = 0; i < n; ++i) {
    iRow[i] = rows[static_cast<std::size_t>(i)];
    jCol[i] = cols[static_cast<std::size_t>(i)];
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

/// TNLP over a CollocationProblem. Callbacks forward; the final point is kept for the result.
class CollocationTNLP : public Ipopt::TNLP {
 public:
  CollocationTNLP(CollocationProblem& p, bool exact_hessian, const Deadline& deadline)
      : p_(p), exact_hessian_(exact_hessian), deadline_(deadline), x_final_(p.initialGuess()) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = p_.numVariables();
    m = p_.numConstraints();
    nnz_jac_g = p_.numJacobianNonzeros();
    nnz_h_lag = exact_hessian_ ? p_.numHessianNonzeros() : 0;  // 0: limited-memory
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    VecX lo(n), hi(n), glo(m), ghi(m);
    p_.variableBounds(lo, hi);
    p_.constraintBounds(glo, ghi);
    for (Ipopt::Index i = 0; i < n; ++i) {
      x_l[i] = toIpopt(lo(i));
      x_u[i] = toIpopt(hi(i));
    }
    for (Ipopt::Index i = 0; i < m; ++i) {
      g_l[i] = toIpopt(glo(i));
      g_u[i] = toIpopt(ghi(i));
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool init_lambda, Ipopt::Number*) override {
    if (init_z || init_lambda) return false;  // no multiplier warm start (warm_start_init_point = no)
    if (init_x) {
      const VecX& x0 = p_.initialGuess();
      for (Ipopt::Index i = 0; i < n; ++i) x[i] = x0(i);
    }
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
    if (deadline_.expired()) return false;
    p_.objectiveGradient(x, grad_f);
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    p_.constraints(x, g);
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index nele_jac, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (values == nullptr) {
      copyPattern(p_.jacobianRows(), p_.jacobianCols(), nele_jac, iRow, jCol);
    } else {
      if (deadline_.expired()) return false;
      p_.jacobianValues(x, values);
    }
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index nele_hess, Ipopt::Index* iRow, Ipopt::Index* jCol,
              Ipopt::Number* values) override {
    if (values == nullptr) {
      copyPattern(p_.hessianRows(), p_.hessianCols(), nele_hess, iRow, jCol);
    } else {
      if (deadline_.expired()) return false;
      p_.hessianValues(x, obj_factor, lambda, values);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_final_ = Eigen::Map<const VecX>(x, n);
  }

  /// Once per iteration: false stops the solve (User_Requested_Stop) when the deadline has expired.
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return !deadline_.expired();
  }

  const VecX& finalPoint() const { return x_final_; }

 private:
  CollocationProblem& p_;
  bool exact_hessian_;
  const Deadline& deadline_;
  VecX x_final_;
};

}  // namespace

struct IpoptSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

IpoptSolver::IpoptSolver(const IpoptOptions& options) : options_(options), impl_(std::make_unique<Impl>()) {
  // Ipopt 3.11 creates no MUMPS instance here (OptimizeTNLP does); the lock keeps the set-up
  // serialised with every MUMPS call anyway, whatever a linear-solver or option registration does.
  const std::lock_guard<std::mutex> lock(mumpsMutex());
  useOneScotchThread();
  registerSmallKktSolver();
  if (options_.kkt_solver != "auto" && options_.kkt_solver != "mumps" && options_.kkt_solver != "small") {
    throw std::runtime_error("IpoptSolver: kkt_solver must be auto, mumps or small, not " + options_.kkt_solver);
  }
  impl_->app = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *impl_->app->Options();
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
  const Ipopt::ApplicationReturnStatus st = impl_->app->Initialize(options_.options_file);
  if (st != Ipopt::Solve_Succeeded) {
    throw std::runtime_error(std::string("IpoptSolver: Initialize failed: ") + statusName(st));
  }
}

IpoptSolver::~IpoptSolver() {
  // The application still owns the algorithm of the last solve, whose MUMPS instance is terminated
  // (JOB = -2) when it is released: under the lock, like every other MUMPS call.
  const std::lock_guard<std::mutex> lock(mumpsMutex());
  impl_.reset();
}

OptimizationResult IpoptSolver::solve(CollocationProblem& problem, const Deadline& deadline) {
  ++solves_;
  OptimizationResult result;
  Ipopt::SmartPtr<CollocationTNLP> tnlp = new CollocationTNLP(problem, options_.exact_hessian, deadline);
  const auto t0 = std::chrono::steady_clock::now();
  Ipopt::ApplicationReturnStatus st = Ipopt::Internal_Error;
  const bool small = options_.kkt_solver == "small" ||
                     (options_.kkt_solver == "auto" &&
                      problem.numVariables() + problem.numConstraints() <= options_.small_kkt_max);
  last_kkt_solver_ = small ? "small" : "mumps";
  if (!impl_->app->Options()->SetStringValue("linear_solver", small ? "ma27" : "mumps")) {
    throw std::runtime_error("IpoptSolver: Ipopt rejected the linear solver");
  }
  try {
    // OptimizeTNLP builds a new algorithm (a new MUMPS instance: JOB = -1), releases the previous
    // one (JOB = -2) and factorizes and solves with MUMPS: one at a time per process.
    const std::lock_guard<std::mutex> lock(mumpsMutex());
    // SCOTCH's orderings draw from one process-wide random stream: reset, every solve orders the
    // KKT as the first solve of a process does, so plans do not depend on what was solved before.
    SCOTCH_randomReset();
    st = impl_->app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(tnlp)));
  } catch (const std::exception& e) {
    result.message = std::string("exception in Ipopt: ") + e.what();
    st = Ipopt::NonIpopt_Exception_Thrown;
  } catch (...) {
    result.message = "unknown exception in Ipopt";
    st = Ipopt::Unrecoverable_Exception;
  }
  result.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.ipopt_status = statusName(st);
  const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = impl_->app->Statistics();
  result.iterations = IsValid(stats) ? stats->IterationCount() : 0;
  if (deadline.expired()) {
    // Stopped by the deadline: the caller throws (plan.cpp); the result's measurements (fine
    // resolution clearance, peaks) are not worth their time.
    result.status = OptimizationStatus::Failed;
    result.message = "stopped: the deadline expired";
    return result;
  }

  const VecX x = tnlp->finalPoint();
  const double violation = problem.maxViolation(x.data());
  using namespace Ipopt;
  switch (st) {
    case Solve_Succeeded:
    case Solved_To_Acceptable_Level:
      if (violation <= options_.max_violation) {
        result.status = OptimizationStatus::Converged;
        if (st == Solved_To_Acceptable_Level) result.message = "solved to the acceptable level";
      } else {
        result.status = OptimizationStatus::Failed;
        result.message = "Ipopt reported success but the constraint violation " + std::to_string(violation) +
                         " exceeds " + std::to_string(options_.max_violation);
      }
      break;
    case Infeasible_Problem_Detected:
      result.status = OptimizationStatus::Infeasible;
      result.message = "Ipopt converged to a point of local infeasibility";
      break;
    case Restoration_Failed:
    case Search_Direction_Becomes_Too_Small:
      result.status = violation > options_.max_violation ? OptimizationStatus::Infeasible : OptimizationStatus::Failed;
      result.message = std::string(statusName(st)) + " at constraint violation " + std::to_string(violation);
      break;
    case Maximum_Iterations_Exceeded:
    case Maximum_CpuTime_Exceeded:
      result.status = OptimizationStatus::IterationLimit;
      result.message = statusName(st);
      break;
    default:
      result.status = OptimizationStatus::Failed;
      if (result.message.empty()) result.message = statusName(st);
      break;
  }
  problem.fillResult(x.data(), result);
  return result;
}

OptimizationResult optimizeTrajectory(const DockingProblem& problem, const std::vector<VecX>& waypoints,
                                      const CollocationOptions& options, IpoptSolver& solver) {
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const PathProfile profile(waypoints, VecX::Constant(model.N, problem.joints.max_rate),
                            VecX::Constant(model.N, problem.joints.max_accel));
  CollocationProblem nlp(problem, options, profile.sample(options.nodes, options.min_duration));
  return solver.solve(nlp);
}

}  // namespace symdock
