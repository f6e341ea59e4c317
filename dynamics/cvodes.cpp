#include "dynamics/cvodes.hpp"

#include "dynamics/cvodes_vector.hpp"
#include "dynamics/sundials_callbacks.hpp"

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace symdock {

namespace {

std::string flagMessage(const char* call, int flag, char* name, const std::string& detail) {
  std::string what = std::string(call) + " failed: " + (name ? name : "UNKNOWN") + " (" + std::to_string(flag) + ")";
  std::free(name);  // CVodeGet*ReturnFlagName returns a malloc'ed string
  if (!detail.empty()) what += ": " + detail;
  return what;
}

void checkNotNull(const void* p, const char* call) {
  if (p == nullptr) throw CvodesError(call, 0, std::string(call) + " failed: returned NULL");
}

N_Vector nv(void* p) { return static_cast<N_Vector>(p); }

}  // namespace

void checkFlag(int flag, const char* call, const std::string& detail) {
  if (flag < 0) throw CvodesError(call, flag, flagMessage(call, flag, CVodeGetReturnFlagName(flag), detail));
}

void checkLinFlag(int flag, const char* call, const std::string& detail) {
  if (flag < 0) throw CvodesError(call, flag, flagMessage(call, flag, CVodeGetLinReturnFlagName(flag), detail));
}

struct CvodesIntegrator::Callbacks {
  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<CvodesIntegrator*>(user_data);
    return sundials_detail::rhs(self->rhs_, self->pending_, t, y, ydot);
  }
  static int root(sunrealtype t, N_Vector y, sunrealtype* gout, void* user_data) {
    auto* self = static_cast<CvodesIntegrator*>(user_data);
    return sundials_detail::roots(self->roots_, self->n_roots_, self->pending_, t, y, gout);
  }
  static int jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user_data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<CvodesIntegrator*>(user_data);
    try {
      const sunindextype n = N_VGetLength_Serial(y);
      const Eigen::Map<const VecX> y_map(N_VGetArrayPointer(y), n);
      const Eigen::Map<const VecX> f_map(N_VGetArrayPointer(fy), n);
      Eigen::Map<MatX> J_map(SUNDenseMatrix_Data(J), n, n);  // column-major, like Eigen
      self->jac_(t, y_map, f_map, J_map);
    } catch (...) {
      self->pending_ = std::current_exception();
      return -1;
    }
    return 0;
  }
  static void error(int, const char* module, const char* function, char* msg, void* user_data) {
    auto* self = static_cast<CvodesIntegrator*>(user_data);
    self->last_message_ = sundials_detail::message(module, function, msg);
  }
};

CvodesIntegrator::CvodesIntegrator(int size, RhsFunction rhs, const Options& options)
    : options_(options), rhs_(std::move(rhs)), y_(VecX::Zero(size)), dky_buffer_(VecX::Zero(size)) {
  if (size <= 0) throw std::invalid_argument("CvodesIntegrator: size must be > 0, got " + std::to_string(size));
  if (!rhs_) throw std::invalid_argument("CvodesIntegrator: empty right-hand side");
  try {
    SUNContext ctx = nullptr;
    if (SUNContext_Create(nullptr, &ctx) != 0) throw CvodesError("SUNContext_Create", -1, "SUNContext_Create failed");
    ctx_ = ctx;
    nv_y_ = N_VMake_Serial(size, y_.data(), ctx);
    checkNotNull(nv_y_, "N_VMake_Serial");
    installSerialVectorOps(nv(nv_y_));  // before CVodeInit: CVODES' work vectors are clones of y
    nv_dky_ = N_VMake_Serial(size, dky_buffer_.data(), ctx);
    checkNotNull(nv_dky_, "N_VMake_Serial");
    installSerialVectorOps(nv(nv_dky_));
    mem_ = CVodeCreate(options_.method == Method::Bdf ? CV_BDF : CV_ADAMS, ctx);
    checkNotNull(mem_, "CVodeCreate");
    checkFlag(CVodeSetErrHandlerFn(mem_, &Callbacks::error, this), "CVodeSetErrHandlerFn");
    checkFlag(CVodeInit(mem_, &Callbacks::rhs, 0.0, nv(nv_y_)), "CVodeInit", last_message_);
    checkFlag(CVodeSetUserData(mem_, this), "CVodeSetUserData");
    setTolerances(options_.rtol, options_.atol);
    setMaxSteps(options_.max_steps);
    setMaxStepSize(options_.max_step);
    if (options_.method == Method::Bdf || options_.newton_for_adams) {
      A_ = SUNDenseMatrix(size, size, ctx);
      checkNotNull(A_, "SUNDenseMatrix");
      LS_ = SUNLinSol_Dense(nv(nv_y_), static_cast<SUNMatrix>(A_), ctx);
      checkNotNull(LS_, "SUNLinSol_Dense");
      checkLinFlag(CVodeSetLinearSolver(mem_, static_cast<SUNLinearSolver>(LS_), static_cast<SUNMatrix>(A_)),
                   "CVodeSetLinearSolver", last_message_);
    } else {
      NLS_ = makeFixedPointSolver(nv(nv_y_), ctx);  // SUNNonlinSol_FixedPoint(y, 0), cvodes_vector.hpp
      checkNotNull(NLS_, "SUNNonlinSol_FixedPoint");
      checkFlag(CVodeSetNonlinearSolver(mem_, static_cast<SUNNonlinearSolver>(NLS_)), "CVodeSetNonlinearSolver",
                last_message_);
    }
  } catch (...) {
    release();
    throw;
  }
}

CvodesIntegrator::~CvodesIntegrator() { release(); }

bool CvodesIntegrator::canRebind(int size, const Options& options) const {
  const bool linear = [](const Options& o) { return o.method == Method::Bdf || o.newton_for_adams; }(options);
  return size == this->size() && options.method == options_.method && linear == (LS_ != nullptr);
}

void CvodesIntegrator::rebind(RhsFunction rhs, const Options& options) {
  if (!canRebind(size(), options)) throw std::logic_error("CvodesIntegrator::rebind: another size, method or iteration");
  if (!rhs) throw std::invalid_argument("CvodesIntegrator: empty right-hand side");
  rhs_ = std::move(rhs);
  pending_ = nullptr;
  last_message_.clear();
  if (LS_) setJacobian({});  // CVODES' difference-quotient Jacobian, as a new integrator's
  setRootFunctions(0, {});
  setTolerances(options.rtol, options.atol);
  setMaxSteps(options.max_steps);
  setMaxStepSize(options.max_step);
  options_ = options;
}

void CvodesIntegrator::unbind() {
  rhs_ = [](double, const Eigen::Ref<const VecX>&, Eigen::Ref<VecX>) {
    throw std::logic_error("CvodesIntegrator: integrate() after unbind()");
  };
  if (LS_) setJacobian({});
  setRootFunctions(0, {});
  pending_ = nullptr;
}

void CvodesIntegrator::release() noexcept {
  if (mem_) CVodeFree(&mem_);
  if (NLS_) SUNNonlinSolFree(static_cast<SUNNonlinearSolver>(NLS_));
  if (LS_) SUNLinSolFree(static_cast<SUNLinearSolver>(LS_));
  if (A_) SUNMatDestroy(static_cast<SUNMatrix>(A_));
  if (nv_dky_) N_VDestroy(nv(nv_dky_));
  if (nv_y_) N_VDestroy(nv(nv_y_));
  if (ctx_) {
    SUNContext ctx = static_cast<SUNContext>(ctx_);
    SUNContext_Free(&ctx);
  }
  mem_ = NLS_ = LS_ = A_ = nv_dky_ = nv_y_ = ctx_ = nullptr;
}

void CvodesIntegrator::setTolerances(double rtol, double atol) {
  checkFlag(CVodeSStolerances(mem_, rtol, atol), "CVodeSStolerances", last_message_);
  options_.rtol = rtol;
  options_.atol = atol;
}

void CvodesIntegrator::setMaxSteps(long max_steps) {
  checkFlag(CVodeSetMaxNumSteps(mem_, max_steps), "CVodeSetMaxNumSteps", last_message_);
  options_.max_steps = max_steps;
}

void CvodesIntegrator::setMaxStepSize(double max_step) {
  checkFlag(CVodeSetMaxStep(mem_, max_step), "CVodeSetMaxStep", last_message_);
  options_.max_step = max_step;
}

void CvodesIntegrator::setJacobian(JacobianFunction jac) {
  if (!LS_) throw std::logic_error("CvodesIntegrator::setJacobian: no linear solver (Adams with fixed-point iteration)");
  jac_ = std::move(jac);
  checkLinFlag(CVodeSetJacFn(mem_, jac_ ? &Callbacks::jac : nullptr), "CVodeSetJacFn", last_message_);
}

void CvodesIntegrator::setRootFunctions(int count, RootFunction g) {
  sundials_detail::checkRootFunctions(count, g);
  roots_ = std::move(g);
  n_roots_ = count;
  roots_found_.assign(static_cast<std::size_t>(count), 0);
  checkFlag(CVodeRootInit(mem_, count, count > 0 ? &Callbacks::root : nullptr), "CVodeRootInit", last_message_);
  if (count > 0) checkFlag(CVodeSetNoInactiveRootWarn(mem_), "CVodeSetNoInactiveRootWarn");
}

void CvodesIntegrator::reset(double t0, const RefVecConst& y0) {
  checkSize("CvodesIntegrator::reset: y0", y0.size(), y_.size());
  y_ = y0;  // y_ keeps its storage: the N_Vector still points at it
  t_ = t0;
  checkFlag(CVodeReInit(mem_, t0, nv(nv_y_)), "CVodeReInit", last_message_);
}

CvodesIntegrator::Return CvodesIntegrator::integrate(double tout, double tstop) {
  last_message_.clear();
  checkFlag(CVodeSetStopTime(mem_, tstop), "CVodeSetStopTime", last_message_);
  return integrate(tout);
}

CvodesIntegrator::Return CvodesIntegrator::integrate(double tout) {
  sunrealtype t_reached = t_;
  const int flag = CVode(mem_, tout, nv(nv_y_), &t_reached, CV_NORMAL);
  t_ = t_reached;
  sundials_detail::rethrowPending(pending_);
  checkFlag(flag, "CVode", last_message_);
  if (flag == CV_ROOT_RETURN) {
    if (n_roots_ > 0) checkFlag(CVodeGetRootInfo(mem_, roots_found_.data()), "CVodeGetRootInfo");
    return Return::Root;
  }
  std::fill(roots_found_.begin(), roots_found_.end(), 0);
  return flag == CV_TSTOP_RETURN ? Return::StopTime : Return::Reached;
}

void CvodesIntegrator::dky(double t, int k, RefVec out) const {
  checkSize("CvodesIntegrator::dky: out", out.size(), y_.size());
  checkFlag(CVodeGetDky(mem_, t, k, nv(nv_dky_)), "CVodeGetDky");
  out = dky_buffer_;
}

CvodesIntegrator::Stats CvodesIntegrator::stats() const {
  Stats s;
  checkFlag(CVodeGetNumSteps(mem_, &s.steps), "CVodeGetNumSteps");
  checkFlag(CVodeGetNumRhsEvals(mem_, &s.rhs_evals), "CVodeGetNumRhsEvals");
  checkFlag(CVodeGetNumErrTestFails(mem_, &s.error_test_fails), "CVodeGetNumErrTestFails");
  checkFlag(CVodeGetNumNonlinSolvIters(mem_, &s.nonlin_iters), "CVodeGetNumNonlinSolvIters");
  checkFlag(CVodeGetNumNonlinSolvConvFails(mem_, &s.nonlin_conv_fails), "CVodeGetNumNonlinSolvConvFails");
  checkFlag(CVodeGetNumGEvals(mem_, &s.root_evals), "CVodeGetNumGEvals");
  checkFlag(CVodeGetLastStep(mem_, &s.last_step), "CVodeGetLastStep");
  if (LS_) {
    checkLinFlag(CVodeGetNumJacEvals(mem_, &s.jac_evals), "CVodeGetNumJacEvals");
    checkLinFlag(CVodeGetNumLinRhsEvals(mem_, &s.rhs_evals_jac), "CVodeGetNumLinRhsEvals");
    checkFlag(CVodeGetNumLinSolvSetups(mem_, &s.lin_setups), "CVodeGetNumLinSolvSetups");
  }
  return s;
}

}  // namespace symdock
