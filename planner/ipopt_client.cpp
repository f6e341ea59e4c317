// symdock — the core's IpoptSolver (planner/ipopt_solver.hpp) over the Ipopt module
// (planner/ipopt_module_detail.hpp): the transcription behind IpoptNlp, the deadline, the status
// mapping and the result. Knows no Ipopt.
#include "planner/ipopt_solver.hpp"

#include "planner/ipopt_module_detail.hpp"
#include "planner/module_loader_detail.hpp"

#include <string>
#include <utility>

namespace symdock {

namespace {

/// The module's view of a CollocationProblem and the solve's deadline.
class CollocationNlp final : public ipopt_module::IpoptNlp {
 public:
  CollocationNlp(CollocationProblem& p, const Deadline& deadline) : p_(p), deadline_(deadline) {}

  int variables() override { return p_.numVariables(); }
  int constraints() override { return p_.numConstraints(); }
  int jacobianNonzeros() override { return p_.numJacobianNonzeros(); }
  int hessianNonzeros() override { return p_.numHessianNonzeros(); }
  void bounds(double* x_lower, double* x_upper, double* g_lower, double* g_upper) override {
    const int n = p_.numVariables(), m = p_.numConstraints();
    p_.variableBounds(Eigen::Map<VecX>(x_lower, n), Eigen::Map<VecX>(x_upper, n));
    p_.constraintBounds(Eigen::Map<VecX>(g_lower, m), Eigen::Map<VecX>(g_upper, m));
  }
  void startingPoint(double* x) override {
    const VecX& x0 = p_.initialGuess();
    for (Eigen::Index i = 0; i < x0.size(); ++i) x[i] = x0(i);
  }
  double objective(const double* x) override { return p_.objective(x); }
  void objectiveGradient(const double* x, double* grad) override { p_.objectiveGradient(x, grad); }
  void constraintValues(const double* x, double* g) override { p_.constraints(x, g); }
  void jacobianPattern(int* rows, int* cols) override { copyPattern(p_.jacobianRows(), p_.jacobianCols(), rows, cols); }
  void jacobianValues(const double* x, double* values) override { p_.jacobianValues(x, values); }
  void hessianPattern(int* rows, int* cols) override { copyPattern(p_.hessianRows(), p_.hessianCols(), rows, cols); }
  void hessianValues(const double* x, double obj_factor, const double* lambda, double* values) override {
    p_.hessianValues(x, obj_factor, lambda, values);
  }
  bool stopRequested() const override { return deadline_.expired(); }

 private:
  /// A sparsity pattern (row and column of every nonzero) into the module's index arrays.
  static void copyPattern(const std::vector<int>& r, const std::vector<int>& c, int* rows, int* cols) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      rows[i] = r[i];
      cols[i] = c[i];
    }
  }

  CollocationProblem& p_;
  const Deadline& deadline_;
};

}  // namespace

struct IpoptSolver::Impl {
  std::unique_ptr<ipopt_module::IpoptModuleSolver> solver;
};

IpoptSolver::IpoptSolver(const IpoptOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  impl_->solver = ipopt_module::ipoptModule().makeSolver(options_);
}

IpoptSolver::~IpoptSolver() = default;

OptimizationResult IpoptSolver::solve(CollocationProblem& problem, const Deadline& deadline) {
  ++solves_;
  OptimizationResult result;
  CollocationNlp nlp(problem, deadline);
  ipopt_module::IpoptSolve s = impl_->solver->solve(nlp);
  result.time = s.time;
  result.ipopt_status = s.status;
  result.iterations = s.iterations;
  result.message = std::move(s.message);
  last_kkt_solver_ = s.kkt_solver;
  if (deadline.expired()) {
    // Stopped by the deadline: the caller throws (plan.cpp); the result's measurements (fine
    // resolution clearance, peaks) are not worth their time.
    result.status = OptimizationStatus::Failed;
    result.message = "stopped: the deadline expired";
    return result;
  }

  const VecX x = s.x.empty() ? problem.initialGuess() : VecX(Eigen::Map<const VecX>(s.x.data(), static_cast<Eigen::Index>(s.x.size())));
  const double violation = problem.maxViolation(x.data());
  using ipopt_module::IpoptOutcome;
  switch (s.outcome) {
    case IpoptOutcome::Succeeded:
    case IpoptOutcome::Acceptable:
      if (violation <= options_.max_violation) {
        result.status = OptimizationStatus::Converged;
        if (s.outcome == IpoptOutcome::Acceptable) result.message = "solved to the acceptable level";
      } else {
        result.status = OptimizationStatus::Failed;
        result.message = "Ipopt reported success but the constraint violation " + std::to_string(violation) +
                         " exceeds " + std::to_string(options_.max_violation);
      }
      break;
    case IpoptOutcome::Infeasible:
      result.status = OptimizationStatus::Infeasible;
      result.message = "Ipopt converged to a point of local infeasibility";
      break;
    case IpoptOutcome::RestorationFailed:
    case IpoptOutcome::SearchDirectionTooSmall:
      result.status = violation > options_.max_violation ? OptimizationStatus::Infeasible : OptimizationStatus::Failed;
      result.message = result.ipopt_status + " at constraint violation " + std::to_string(violation);
      break;
    case IpoptOutcome::IterationLimit:
      result.status = OptimizationStatus::IterationLimit;
      result.message = result.ipopt_status;
      break;
    case IpoptOutcome::Other:
      result.status = OptimizationStatus::Failed;
      if (result.message.empty()) result.message = result.ipopt_status;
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

namespace ipopt_module {

const IpoptModule& ipoptModule() {
  static const module_detail::CxxModule<IpoptModule> m =
      module_detail::loadCxxModule<IpoptModule>(kFile, kSymbol, "Ipopt", kAbi, {kBlasSoname});
  if (m.api == nullptr) throw module_detail::ModuleError(m.error);
  return *m.api;
}

}  // namespace ipopt_module

}  // namespace symdock
