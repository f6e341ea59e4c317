#include "planner/collocation.hpp"

#include "planner/collocation_work.hpp"

#include "kinematics/chain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace symdock {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSpeedEps = 1e-6;  // [m/s] smoothing of |v_rel| (no docking axis)
using MapVecConst = Eigen::Map<const VecX>;
}  // namespace

const char* toString(CollocationScheme s) {
  return s == CollocationScheme::HermiteSimpson ? "hermite-simpson" : "trapezoidal";
}

const char* toString(OptimizationStatus s) {
  switch (s) {
    case OptimizationStatus::Converged: return "converged";
    case OptimizationStatus::Infeasible: return "infeasible";
    case OptimizationStatus::IterationLimit: return "iteration-limit";
    case OptimizationStatus::Failed: return "failed";
  }
  return "unknown";
}

double structureInertia(const SymmetricModel& model, const SymmetricData& data, double* grad_q) {
  const int N = model.N;
  // Pass 1 (outer -> inner): r_i = P_{i-1} - s_i l_i e_i, P_i = P_{i-1} - l_i e_i, P_0 = p_A.
  Vec2 P = data.p_A, R = Vec2::Zero();
  double I = 0.0;
  for (int i = 0; i < N; ++i) {
    const Vec2 e(data.cos_phi(i), data.sin_phi(i));
    const Vec2 r = P - model.s(i) * model.l(i) * e;
    I += 2.0 * (model.I(i) + model.m(i) * r.squaredNorm());
    R += model.m(i) * r;
    P -= model.l(i) * e;
  }
  const bool odd = model.parity == Parity::Odd;
  const double yN = P.y();  // middle link (odd): from P_N to its mirror, CoM (0, Y_N)
  if (odd) I += model.I_mid + model.m_mid * yN * yN;
  if (grad_q == nullptr) return I;
  // Pass 2 (inner -> outer): dI/dphi_j = 4 [R . a_j - S_j . l_j e'_j - m_j s_j l_j r_j . e'_j]
  //   + odd: 2 m_mid Y_N (M_j - 1) l_j cos phi_j,  a_j = dp_A/dphi_j = (-l_j sin, M_j l_j cos),
  //   e'_j = (-sin, cos), S_j = sum_{i>j} m_i r_i.
  Vec2 S = Vec2::Zero();
  for (int j = N - 1; j >= 0; --j) {
    const Vec2 e(data.cos_phi(j), data.sin_phi(j));
    const Vec2 ep(-e.y(), e.x());
    P += model.l(j) * e;  // P_{j-1}
    const Vec2 r = P - model.s(j) * model.l(j) * e;
    const Vec2 a(-model.l(j) * e.y(), model.Ml(j) * e.x());
    double g = 4.0 * (R.dot(a) - model.l(j) * S.dot(ep) - model.m(j) * model.s(j) * model.l(j) * r.dot(ep));
    if (odd) g += 2.0 * model.m_mid * yN * (model.Ml(j) - model.l(j)) * e.x();
    grad_q[j] = g;
    S += model.m(j) * r;
  }
  double acc = 0.0;  // dI/dq_k = c_k sum_{j<=k} dI/dphi_j
  for (int k = 0; k < N; ++k) {
    acc += grad_q[k];
    grad_q[k] = model.c(k) * acc;
  }
  return I;
}

void velocityJacobianDerivative(const SymmetricModel& model, const SymmetricData& data, const RefVecConst& qdot,
                                RefVec phidot, PlanarJacobian& dv_dq) {
  const int N = model.N;
  checkSize("velocityJacobianDerivative: qdot", qdot.size(), N);
  checkSize("velocityJacobianDerivative: phidot", phidot.size(), N);
  checkSize("velocityJacobianDerivative: dv_dq", dv_dq.cols(), N);
  double acc = 0.0;
  for (int j = N - 1; j >= 0; --j) {
    acc += model.c(j) * qdot(j);
    phidot(j) = acc;
  }
  double sx = 0.0, sy = 0.0;
  for (int k = 0; k < N; ++k) {
    sx += model.l(k) * data.cos_phi(k) * phidot(k);
    sy += model.Ml(k) * data.sin_phi(k) * phidot(k);
    dv_dq(0, k) = -model.c(k) * sx;
    dv_dq(1, k) = -model.c(k) * sy;
  }
}

// ---------------------------------------------------------------------------------------------
CollocationProblem::~CollocationProblem() = default;

CollocationProblem::CollocationProblem(const DockingProblem& problem, const CollocationOptions& options,
                                       const Trajectory& warm_start)
    : problem_(problem), options_(options), model_(makeSymmetricModel(problem.chain)) {
  N_ = model_.N;
  K_ = options_.nodes;
  if (K_ < 3) throw std::invalid_argument("CollocationProblem: nodes must be >= 3, got " + std::to_string(K_));
  if (warm_start.empty()) throw std::invalid_argument("CollocationProblem: empty warm start");
  checkSize("CollocationProblem: warm start dimension", warm_start.dimension(), N_);
  if (options_.terminal_posture) checkSize("CollocationProblem: terminal_posture", options_.terminal_posture->size(), N_);
  if (!(options_.min_duration > 0.0) || !(options_.min_duration < problem_.planning.time_limit)) {
    throw std::invalid_argument("CollocationProblem: need 0 < min_duration < planning.time_limit");
  }
  if (!(options_.impact_objective_scale > 0.0) || !std::isfinite(options_.impact_objective_scale)) {
    throw std::invalid_argument("CollocationProblem: impact_objective_scale must be positive and finite");
  }
  if (options_.clearance_check_samples < 1) throw std::invalid_argument("CollocationProblem: clearance_check_samples must be >= 1");
  if (options_.capture_window) {
    const Vec2 w = *options_.capture_window;
    if (!(w.x() >= 0.0 && w.x() < w.y() && std::isfinite(w.y()))) {
      throw std::invalid_argument("CollocationProblem: capture_window must satisfy 0 <= v_min < v_max < inf");
    }
  }
  q_start_.resize(N_);
  checkSize("CollocationProblem: initial.joints", problem_.initial.joints.size(), model_.n_links - 1);
  symmetricJoints(model_.n_links, problem_.initial.joints, q_start_);
  has_axis_ = problem_.target.docking_axis.has_value();
  axis_ = has_axis_ ? *problem_.target.docking_axis : 0.0;

  collision_ = std::make_unique<CollisionModel>(problem_);
  work_ = std::make_unique<Work>(model_, *collision_);
  selectPairs(warm_start);
  work_->setActivePairs(*collision_, active_pairs_);

  n_var_ = 1 + 3 * N_ * K_;
  int row = 2 * N_ * (K_ - 1);
  if (!options_.terminal_posture) {
    row_pos_ = row;
    row += 2;
    if (has_axis_) row_align_ = row++;
  }
  if (!options_.terminal_rest) {
    if (has_axis_) {
      row_vn_ = row++;
      row_vt_ = row++;
    } else {
      row_speed_ = row++;
    }
  }
  row_clear_ = row;
  n_clear_samples_ = active_pairs_.empty() ? 0 : (K_ - 1) + (options_.midpoint_clearance ? K_ - 1 : 0);
  row += n_clear_samples_ * numActivePairs();
  if (options_.rate_rows && options_.scheme == CollocationScheme::HermiteSimpson) {
    row_rate_ = row;
    row += numRateRows();
  }
  dynamics_ = std::make_unique<SymmetricDynamics>(model_);
  if (!(options_.torque_activation_fraction >= 0.0)) {
    throw std::invalid_argument("CollocationProblem: torque_activation_fraction must be >= 0");
  }
  if (!(options_.torque_tolerance >= 0.0)) throw std::invalid_argument("CollocationProblem: torque_tolerance must be >= 0");
  if (!(options_.torque_headroom >= 0.0 && options_.torque_headroom < 1.0)) {
    throw std::invalid_argument("CollocationProblem: torque_headroom must be in [0, 1)");
  }
  torque_deferred_ = problem_.joints.max_torque && options_.torque_constraints &&
                     options_.torque_activation_fraction > 0.0 &&
                     peakTorque(warm_start, options_.clearance_check_samples) <
                         options_.torque_activation_fraction * torqueBound();
  if (problem_.joints.max_torque && options_.torque_constraints && !torque_deferred_) {
    row_torque_ = row;
    n_torque_samples_ = K_ + (options_.torque_midpoints ? K_ - 1 : 0);
    row += n_torque_samples_ * N_;
    Work& W = *work_;
    W.tdata = std::make_unique<SymmetricDynamicsData>(*dynamics_);
    W.tau = W.qdc = W.uc = VecX::Zero(N_);
    W.dtau_dq = W.dtau_dqd = W.dtau_du = MatX::Zero(N_, N_);
  }
  n_con_ = row;

  buildInitialGuess(warm_start);
  jacobianPass(x0_.data(), [this](int r, int c, double) {
    jac_rows_.push_back(r);
    jac_cols_.push_back(c);
  });
}

void CollocationProblem::selectPairs(const Trajectory& warm) {
  active_pairs_.clear();
  if (!options_.clearance_constraints || collision_->numPairs() == 0) return;
  const int P = collision_->numPairs();
  if (!std::isfinite(options_.pair_activation_distance) && !std::isfinite(options_.pair_activation_self_fraction)) {
    for (int p = 0; p < P; ++p) active_pairs_.push_back(p);
    return;
  }
  VecX lowest = VecX::Constant(P, kInf), values(P);
  const double T = warm.duration();
  for (int s = 0; s <= 2 * (K_ - 1); ++s) {
    const VecX q = warm.position(T * s / (2.0 * (K_ - 1)));
    pairClearances(*collision_, work_->cdata, q, values);
    lowest = lowest.cwiseMin(values);
  }
  for (int p = 0; p < P; ++p) {
    const CollisionPair& pair = collision_->pairs[static_cast<std::size_t>(p)];
    double limit = options_.pair_activation_distance;
    if (pair.kind == CollisionPair::Kind::SelfLinks && std::isfinite(options_.pair_activation_self_fraction)) {
      const auto& links = problem_.chain.links;
      const double shorter = std::min(links[static_cast<std::size_t>(pair.link)].length,
                                      links[static_cast<std::size_t>(pair.other)].length);
      limit = std::min(limit, options_.pair_activation_self_fraction * shorter);
    }
    if (lowest(p) < limit) active_pairs_.push_back(p);
  }
}

void CollocationProblem::buildInitialGuess(const Trajectory& warm) {
  x0_ = VecX::Zero(n_var_);
  const double Tw = warm.duration();
  x0_(0) = std::clamp(Tw, options_.min_duration, problem_.planning.time_limit);
  VecX q(N_), qd(N_), qdd(N_);
  for (int k = 0; k < K_; ++k) {
    warm.evaluate(Tw * k / (K_ - 1.0), q, qd, qdd);
    for (int j = 0; j < N_; ++j) {
      x0_(qIndex(k, j)) = q(j);
      x0_(qdIndex(k, j)) = qd(j);
      x0_(uIndex(k, j)) = qdd(j);
    }
  }
  VecX lo(n_var_), hi(n_var_);
  variableBounds(lo, hi);
  x0_ = x0_.cwiseMax(lo).cwiseMin(hi);
}

void CollocationProblem::variableBounds(RefVec lower, RefVec upper) const {
  checkSize("variableBounds: lower", lower.size(), n_var_);
  checkSize("variableBounds: upper", upper.size(), n_var_);
  const JointSpec& js = problem_.joints;
  lower(0) = options_.min_duration;
  upper(0) = problem_.planning.time_limit;
  for (int k = 0; k < K_; ++k) {
    for (int j = 0; j < N_; ++j) {
      lower(qIndex(k, j)) = js.limit_min;
      upper(qIndex(k, j)) = js.limit_max;
      lower(qdIndex(k, j)) = -js.max_rate;
      upper(qdIndex(k, j)) = js.max_rate;
      lower(uIndex(k, j)) = -js.max_accel;
      upper(uIndex(k, j)) = js.max_accel;
    }
  }
  for (int j = 0; j < N_; ++j) {
    lower(qIndex(0, j)) = upper(qIndex(0, j)) = q_start_(j);
    lower(qdIndex(0, j)) = upper(qdIndex(0, j)) = 0.0;
    if (options_.terminal_posture) lower(qIndex(K_ - 1, j)) = upper(qIndex(K_ - 1, j)) = (*options_.terminal_posture)(j);
    if (options_.terminal_rest) lower(qdIndex(K_ - 1, j)) = upper(qdIndex(K_ - 1, j)) = 0.0;
  }
}

void CollocationProblem::constraintBounds(RefVec lower, RefVec upper) const {
  checkSize("constraintBounds: lower", lower.size(), n_con_);
  checkSize("constraintBounds: upper", upper.size(), n_con_);
  lower.setZero();
  upper.setZero();
  const TargetSpec& t = problem_.target;
  if (row_align_ >= 0) {
    lower(row_align_) = std::cos(t.axis_tolerance);
    upper(row_align_) = kInf;
  }
  const double v_min = options_.capture_window ? options_.capture_window->x() : t.capture_speed_min;
  const double v_max = options_.capture_window ? options_.capture_window->y() : t.capture_speed_max;
  if (row_vn_ >= 0) {
    lower(row_vn_) = v_min;
    upper(row_vn_) = v_max;
  }
  if (row_vt_ >= 0) {
    lower(row_vt_) = -t.max_tangential_speed;
    upper(row_vt_) = t.max_tangential_speed;
  }
  if (row_speed_ >= 0) {
    // v_min = 0: no lower bound at all (|v|^2 >= 0 would be active at v = 0 with a zero gradient).
    // Scaled by the user's v_max^2 (speedRowScale()): the solver's absolute tolerance on this row
    // is then relative to the window (unscaled, 1e-8 m^2/s^2 is 1 % of a 1 mm/s window's v^2).
    const double s2 = speedRowScale();
    lower(row_speed_) = v_min > 0.0 ? v_min * v_min / s2 : -kInf;
    upper(row_speed_) = v_max * v_max / s2;
  }
  const int clear_end = row_clear_ + n_clear_samples_ * numActivePairs();
  for (int r = row_clear_; r < clear_end; ++r) {
    lower(r) = collision_->clearance;
    upper(r) = kInf;
  }
  for (int r = 0; r < numTorqueRows(); ++r) {
    lower(row_torque_ + r) = -1.0;
    upper(row_torque_ + r) = 1.0;
  }
  for (int r = 0; r < numRateRows(); ++r) {
    lower(row_rate_ + r) = -problem_.joints.max_rate;
    upper(row_rate_ + r) = problem_.joints.max_rate;
  }
}

void CollocationProblem::terminalKinematics(const double* x) {
  terminalKinematicsAt(MapVecConst(x + qIndex(K_ - 1, 0), N_), MapVecConst(x + qdIndex(K_ - 1, 0), N_));
}

void CollocationProblem::terminalKinematicsAt(const RefVecConst& q, const RefVecConst& qd) {
  Work& W = *work_;
  computeJacobian(model_, W.term, q);
  W.v = W.term.J_v * qd;
  W.vrel = W.v - problem_.target.velocity;
  velocityJacobianDerivative(model_, W.term, qd, W.phidot, W.dvdq);
  W.Ic = structureInertia(model_, W.term, W.grad_I.data());
  const double inv_mT = std::isfinite(problem_.target.mass) ? 1.0 / problem_.target.mass : 0.0;
  const Vec2& pA = W.term.p_A;
  const Vec2& v = W.vrel;
  if (has_axis_) {
    // n = (cos alpha, sin alpha) constant: v_n = v.n, v_t = v.perp(n), d = p_A x n.
    W.n = Vec2(std::cos(axis_), std::sin(axis_));
    const Vec2 np = perp(W.n);
    W.vn = v.dot(W.n);
    W.vt = v.dot(np);
    W.cross = pA.x() * W.n.y() - pA.y() * W.n.x();
    W.d2 = W.cross * W.cross;
    for (int k = 0; k < N_; ++k) {
      W.dvn_dq(k) = W.n.dot(W.dvdq.col(k));
      W.dvn_dqd(k) = W.n.dot(W.term.J_v.col(k));
      W.dvt_dq(k) = np.dot(W.dvdq.col(k));
      W.dvt_dqd(k) = np.dot(W.term.J_v.col(k));
      const double dcross = W.n.y() * W.term.J_v(0, k) - W.n.x() * W.term.J_v(1, k);
      W.dd2_dq(k) = 2.0 * W.cross * dcross;
      W.dd2_dqd(k) = 0.0;
    }
  } else {
    // The whole relative velocity is normal: v_n = |v|_eps = sqrt(|v|^2 + eps^2), v_t = 0, and
    // d^2 = (p_A x v)^2 / |v|_eps^2 (lever arm of the line through end A along v).
    const double eps2 = kSpeedEps * kSpeedEps;
    const double s2 = v.squaredNorm() + eps2;
    W.vn = std::sqrt(s2);
    W.vt = 0.0;
    W.n = v / W.vn;
    const double z = pA.x() * v.y() - pA.y() * v.x();
    W.cross = z / W.vn;
    W.d2 = z * z / s2;
    for (int k = 0; k < N_; ++k) {
      const double ds2_dq = 2.0 * v.dot(W.dvdq.col(k)), ds2_dqd = 2.0 * v.dot(W.term.J_v.col(k));
      const double dz_dq = W.term.J_v(0, k) * v.y() - W.term.J_v(1, k) * v.x() + pA.x() * W.dvdq(1, k) -
                           pA.y() * W.dvdq(0, k);
      const double dz_dqd = pA.x() * W.term.J_v(1, k) - pA.y() * W.term.J_v(0, k);
      W.dvn_dq(k) = ds2_dq / (2.0 * W.vn);
      W.dvn_dqd(k) = ds2_dqd / (2.0 * W.vn);
      W.dvt_dq(k) = W.dvt_dqd(k) = 0.0;
      W.dd2_dq(k) = 2.0 * z * dz_dq / s2 - z * z / (s2 * s2) * ds2_dq;
      W.dd2_dqd(k) = 2.0 * z * dz_dqd / s2 - z * z / (s2 * s2) * ds2_dqd;
    }
  }
  W.w = 1.0 / model_.total_mass + W.d2 / W.Ic + inv_mT;
  W.p = W.vn / W.w;
  for (int k = 0; k < N_; ++k) {
    const double dw_dq = W.dd2_dq(k) / W.Ic - W.d2 / (W.Ic * W.Ic) * W.grad_I(k);
    const double dw_dqd = W.dd2_dqd(k) / W.Ic;
    W.dp_dq(k) = W.dvn_dq(k) / W.w - W.vn / (W.w * W.w) * dw_dq;
    W.dp_dqd(k) = W.dvn_dqd(k) / W.w - W.vn / (W.w * W.w) * dw_dqd;
  }
  if (!has_axis_) plasticImpulse(inv_mT);
}

void CollocationProblem::plasticImpulse(double inv_mT) {
  // |P|^2 = |K^-1 v|^2, K = a I + r_perp r_perp^T / I_c (r = p_A, r_perp = (-Y, X)); by
  // Sherman-Morrison K^-1 = (I - r_perp r_perp^T / D) / a, D = a I_c + rho, hence
  // |P|^2 = (|v|^2 - g z^2) / a^2 with z = r_perp . v = p_A x v and g = (2 a I_c + rho) / D^2
  // (docs/physics.md §10). Polynomial in v: smooth at v_rel = 0.
  Work& W = *work_;
  const Vec2& pA = W.term.p_A;
  const Vec2& v = W.vrel;
  const double a = 1.0 / model_.total_mass + inv_mT;
  const double rho = pA.squaredNorm(), D = a * W.Ic + rho, D3 = D * D * D;
  const double g = (2.0 * a * W.Ic + rho) / (D * D);
  const double z = pA.x() * v.y() - pA.y() * v.x();
  W.imp_a = a;
  W.imp_rho = rho;
  W.imp_D = D;
  W.imp_g = g;
  W.imp_gI = -2.0 * a * a * W.Ic / D3;
  W.imp_grho = -(3.0 * a * W.Ic + rho) / D3;
  W.imp_z = z;
  const double inv_a2 = 1.0 / (a * a);
  W.P2 = (v.squaredNorm() - g * z * z) * inv_a2;
  const auto& J = W.term.J_v;
  for (int k = 0; k < N_; ++k) {
    W.drho_dq(k) = 2.0 * pA.dot(J.col(k));
    W.dz_dq(k) = J(0, k) * v.y() - J(1, k) * v.x() + pA.x() * W.dvdq(1, k) - pA.y() * W.dvdq(0, k);
    W.dz_dqd(k) = pA.x() * J(1, k) - pA.y() * J(0, k);
    const double dg = W.imp_gI * W.grad_I(k) + W.imp_grho * W.drho_dq(k);
    W.dP2_dq(k) = (2.0 * v.dot(W.dvdq.col(k)) - 2.0 * z * g * W.dz_dq(k) - z * z * dg) * inv_a2;
    W.dP2_dqd(k) = (2.0 * v.dot(J.col(k)) - 2.0 * z * g * W.dz_dqd(k)) * inv_a2;
  }
}

double CollocationProblem::physicalObjective(const double* x) {
  if (problem_.planning.objective == PlanningSpec::Objective::Time) return x[0];
  return contact(x).impulse;  // the reported impulse (contact(): without the smoothing of |v_rel|)
}

double CollocationProblem::objective(const double* x) {
  if (problem_.planning.objective == PlanningSpec::Objective::Time) return x[0];
  terminalKinematics(x);
  const double p_ref = problem_.target.capture_speed_max * model_.total_mass;
  const double p2 = has_axis_ ? work_->p * work_->p : work_->P2;
  return options_.impact_objective_scale * (p2 / (p_ref * p_ref) + options_.impact_time_weight * x[0] / problem_.planning.time_limit);
}

void CollocationProblem::objectiveGradient(const double* x, double* grad) {
  std::fill(grad, grad + n_var_, 0.0);
  if (problem_.planning.objective == PlanningSpec::Objective::Time) {
    grad[0] = 1.0;
    return;
  }
  terminalKinematics(x);
  const double p_ref = problem_.target.capture_speed_max * model_.total_mass;
  grad[0] = options_.impact_objective_scale * options_.impact_time_weight / problem_.planning.time_limit;
  const Work& W = *work_;
  if (has_axis_) {
    const double scale = options_.impact_objective_scale * 2.0 * W.p / (p_ref * p_ref);  // d (p/p_ref)^2 = 2 p dp / p_ref^2
    for (int j = 0; j < N_; ++j) {
      grad[qIndex(K_ - 1, j)] = scale * W.dp_dq(j);
      grad[qdIndex(K_ - 1, j)] = scale * W.dp_dqd(j);
    }
  } else {
    const double scale = options_.impact_objective_scale / (p_ref * p_ref);
    for (int j = 0; j < N_; ++j) {
      grad[qIndex(K_ - 1, j)] = scale * W.dP2_dq(j);
      grad[qdIndex(K_ - 1, j)] = scale * W.dP2_dqd(j);
    }
  }
}

void CollocationProblem::midpoint(const double* x, int k, RefVec qc) const {
  const double h = x[0] / (K_ - 1);
  for (int j = 0; j < N_; ++j) {
    const double q0 = x[qIndex(k, j)], q1 = x[qIndex(k + 1, j)], v0 = x[qdIndex(k, j)], v1 = x[qdIndex(k + 1, j)];
    qc(j) = options_.scheme == CollocationScheme::HermiteSimpson ? 0.5 * (q0 + q1) + h / 8.0 * (v0 - v1)
                                                                 : q0 + h / 8.0 * (3.0 * v0 + v1);
  }
}

void CollocationProblem::midpointRates(const double* x, int k, RefVec qdc, RefVec uc) const {
  const double h = x[0] / (K_ - 1);
  const bool hs = options_.scheme == CollocationScheme::HermiteSimpson;
  for (int j = 0; j < N_; ++j) {
    const double v0 = x[qdIndex(k, j)], v1 = x[qdIndex(k + 1, j)], u0 = x[uIndex(k, j)], u1 = x[uIndex(k + 1, j)];
    qdc(j) = 0.5 * (v0 + v1) + (hs ? h / 8.0 * (u0 - u1) : 0.0);
    uc(j) = 0.5 * (u0 + u1);
  }
}

void CollocationProblem::constraints(const double* x, double* g) {
  const double T = x[0], h = T / (K_ - 1);
  const bool hs = options_.scheme == CollocationScheme::HermiteSimpson;
  for (int k = 0; k < K_ - 1; ++k) {
    double* gq = g + 2 * N_ * k;
    double* gv = gq + N_;
    for (int j = 0; j < N_; ++j) {
      const double q0 = x[qIndex(k, j)], q1 = x[qIndex(k + 1, j)];
      const double v0 = x[qdIndex(k, j)], v1 = x[qdIndex(k + 1, j)];
      const double u0 = x[uIndex(k, j)], u1 = x[uIndex(k + 1, j)];
      gq[j] = q1 - q0 - 0.5 * h * (v0 + v1) - (hs ? h * h / 12.0 * (u0 - u1) : 0.0);
      gv[j] = v1 - v0 - 0.5 * h * (u0 + u1);
    }
  }
  if (row_pos_ >= 0 || row_align_ >= 0 || row_vn_ >= 0 || row_speed_ >= 0) {
    terminalKinematics(x);
    const Work& W = *work_;
    if (row_pos_ >= 0) {
      const Vec2 e = W.term.p_A - problem_.target.position - problem_.target.velocity * T;
      g[row_pos_] = e.x();
      g[row_pos_ + 1] = e.y();
    }
    if (row_align_ >= 0) g[row_align_] = std::cos(W.term.phi(0) - axis_);
    if (row_vn_ >= 0) g[row_vn_] = W.vn;
    if (row_vt_ >= 0) g[row_vt_] = W.vt;
    if (row_speed_ >= 0) g[row_speed_] = W.vrel.squaredNorm() / speedRowScale();
  }
  Work& W = *work_;
  const int P = numActivePairs();
  int r = row_clear_;
  for (int s = 0; s < n_clear_samples_; ++s) {
    if (s < K_ - 1) {
      pairClearances(*W.active, *W.acdata, MapVecConst(x + qIndex(s + 1, 0), N_), W.avalues);
    } else {
      midpoint(x, s - (K_ - 1), W.qc);
      pairClearances(*W.active, *W.acdata, W.qc, W.avalues);
    }
    for (int p = 0; p < P; ++p) g[r++] = W.avalues(p);
  }
  if (row_rate_ >= 0) {  // the middle Bezier control point of the rate (file comment in collocation.hpp)
    r = row_rate_;
    for (int k = 0; k < K_ - 1; ++k) {
      for (int j = 0; j < N_; ++j) g[r++] = x[qdIndex(k, j)] + 0.5 * h * x[uIndex(k, j)];
    }
  }
  if (row_torque_ < 0) return;
  const double inv_tau = 1.0 / torqueBound();
  r = row_torque_;
  for (int s = 0; s < n_torque_samples_; ++s) {
    if (s < K_) {
      symmetricTorques(*dynamics_, *W.tdata, MapVecConst(x + qIndex(s, 0), N_), MapVecConst(x + qdIndex(s, 0), N_),
                       MapVecConst(x + uIndex(s, 0), N_), W.tau);
    } else {
      midpoint(x, s - K_, W.qc);
      midpointRates(x, s - K_, W.qdc, W.uc);
      symmetricTorques(*dynamics_, *W.tdata, W.qc, W.qdc, W.uc, W.tau);
    }
    for (int j = 0; j < N_; ++j) g[r++] = W.tau(j) * inv_tau;
  }
}

template <class Sink>
void CollocationProblem::jacobianPass(const double* x, Sink&& sink) {
  const double T = x[0], h = T / (K_ - 1), dh = 1.0 / (K_ - 1);
  const bool hs = options_.scheme == CollocationScheme::HermiteSimpson;
  for (int k = 0; k < K_ - 1; ++k) {
    const int rq = 2 * N_ * k, rv = rq + N_;
    for (int j = 0; j < N_; ++j) {
      const double v0 = x[qdIndex(k, j)], v1 = x[qdIndex(k + 1, j)];
      const double u0 = x[uIndex(k, j)], u1 = x[uIndex(k + 1, j)];
      sink(rq + j, qIndex(k, j), -1.0);
      sink(rq + j, qIndex(k + 1, j), 1.0);
      sink(rq + j, qdIndex(k, j), -0.5 * h);
      sink(rq + j, qdIndex(k + 1, j), -0.5 * h);
      sink(rq + j, uIndex(k, j), hs ? -h * h / 12.0 : 0.0);
      sink(rq + j, uIndex(k + 1, j), hs ? h * h / 12.0 : 0.0);
      sink(rq + j, kTimeIndex, -0.5 * dh * (v0 + v1) - (hs ? h * dh / 6.0 * (u0 - u1) : 0.0));
    }
    for (int j = 0; j < N_; ++j) {
      const double u0 = x[uIndex(k, j)], u1 = x[uIndex(k + 1, j)];
      sink(rv + j, qdIndex(k, j), -1.0);
      sink(rv + j, qdIndex(k + 1, j), 1.0);
      sink(rv + j, uIndex(k, j), -0.5 * h);
      sink(rv + j, uIndex(k + 1, j), -0.5 * h);
      sink(rv + j, kTimeIndex, -0.5 * dh * (u0 + u1));
    }
  }
  const int kq = qIndex(K_ - 1, 0), kv = qdIndex(K_ - 1, 0);
  if (row_pos_ >= 0 || row_align_ >= 0 || row_vn_ >= 0 || row_speed_ >= 0) {
    terminalKinematics(x);
    const Work& W = *work_;
    if (row_pos_ >= 0) {
      for (int a = 0; a < 2; ++a) {
        for (int j = 0; j < N_; ++j) sink(row_pos_ + a, kq + j, W.term.J_v(a, j));
        sink(row_pos_ + a, kTimeIndex, -problem_.target.velocity(a));
      }
    }
    if (row_align_ >= 0) {
      const double s = -std::sin(W.term.phi(0) - axis_);
      for (int j = 0; j < N_; ++j) sink(row_align_, kq + j, s * model_.c(j));
    }
    auto speedRow = [&](int row, const VecX& dq, const VecX& dqd) {
      for (int j = 0; j < N_; ++j) sink(row, kq + j, dq(j));
      for (int j = 0; j < N_; ++j) sink(row, kv + j, dqd(j));
    };
    if (row_vn_ >= 0) speedRow(row_vn_, W.dvn_dq, W.dvn_dqd);
    if (row_vt_ >= 0) speedRow(row_vt_, W.dvt_dq, W.dvt_dqd);
    if (row_speed_ >= 0) {
      const double s2 = speedRowScale();
      for (int j = 0; j < N_; ++j) sink(row_speed_, kq + j, 2.0 * W.vrel.dot(W.dvdq.col(j)) / s2);
      for (int j = 0; j < N_; ++j) sink(row_speed_, kv + j, 2.0 * W.vrel.dot(W.term.J_v.col(j)) / s2);
    }
  }
  Work& W = *work_;
  const int P = numActivePairs();
  int r = row_clear_;
  for (int s = 0; s < n_clear_samples_; ++s) {
    if (s < K_ - 1) {
      const int k = s + 1;
      pairClearances(*W.active, *W.acdata, MapVecConst(x + qIndex(k, 0), N_), W.avalues, &W.agrad);
      for (int p = 0; p < P; ++p, ++r) {
        for (int j = 0; j < N_; ++j) sink(r, qIndex(k, j), W.agrad(p, j));
      }
    } else {
      const int k = s - (K_ - 1);
      midpoint(x, k, W.qc);
      pairClearances(*W.active, *W.acdata, W.qc, W.avalues, &W.agrad);
      // dq_c / d(q_k, q_k+1, qd_k, qd_k+1) = (a, b, c, d) I; dq_c/dT per joint.
      const double a = hs ? 0.5 : 1.0, b = hs ? 0.5 : 0.0, c = hs ? h / 8.0 : 3.0 * h / 8.0, d = hs ? -h / 8.0 : h / 8.0;
      for (int p = 0; p < P; ++p, ++r) {
        double dT = 0.0;
        for (int j = 0; j < N_; ++j) sink(r, qIndex(k, j), a * W.agrad(p, j));
        for (int j = 0; j < N_; ++j) sink(r, qIndex(k + 1, j), b * W.agrad(p, j));
        for (int j = 0; j < N_; ++j) sink(r, qdIndex(k, j), c * W.agrad(p, j));
        for (int j = 0; j < N_; ++j) sink(r, qdIndex(k + 1, j), d * W.agrad(p, j));
        for (int j = 0; j < N_; ++j) {
          const double v0 = x[qdIndex(k, j)], v1 = x[qdIndex(k + 1, j)];
          dT += W.agrad(p, j) * (hs ? dh / 8.0 * (v0 - v1) : dh / 8.0 * (3.0 * v0 + v1));
        }
        sink(r, kTimeIndex, dT);
      }
    }
  }
  if (row_rate_ >= 0) {
    r = row_rate_;
    for (int k = 0; k < K_ - 1; ++k) {
      for (int j = 0; j < N_; ++j, ++r) {
        sink(r, kTimeIndex, 0.5 * dh * x[uIndex(k, j)]);
        sink(r, qdIndex(k, j), 1.0);
        sink(r, uIndex(k, j), 0.5 * h);
      }
    }
  }
  if (row_torque_ < 0) return;
  const double inv_tau = 1.0 / torqueBound();
  r = row_torque_;
  for (int s = 0; s < n_torque_samples_; ++s) {
    if (s < K_) {
      const int k = s;
      symmetricTorqueDerivatives(*dynamics_, *W.tdata, MapVecConst(x + qIndex(k, 0), N_),
                                 MapVecConst(x + qdIndex(k, 0), N_), MapVecConst(x + uIndex(k, 0), N_), W.tau,
                                 W.dtau_dq, W.dtau_dqd, W.dtau_du);
      for (int i = 0; i < N_; ++i, ++r) {
        for (int j = 0; j < N_; ++j) sink(r, qIndex(k, j), inv_tau * W.dtau_dq(i, j));
        for (int j = 0; j < N_; ++j) sink(r, qdIndex(k, j), inv_tau * W.dtau_dqd(i, j));
        for (int j = 0; j < N_; ++j) sink(r, uIndex(k, j), inv_tau * W.dtau_du(i, j));
      }
    } else {
      const int k = s - K_;
      midpoint(x, k, W.qc);
      midpointRates(x, k, W.qdc, W.uc);
      symmetricTorqueDerivatives(*dynamics_, *W.tdata, W.qc, W.qdc, W.uc, W.tau, W.dtau_dq, W.dtau_dqd, W.dtau_du);
      // Midpoint state as linear maps of the node variables (file comment), scalar per joint:
      //   q_c: (a, b) on q_k, q_k+1, (c, d) on qd_k, qd_k+1;  qd_c: 1/2 on qd_k, qd_k+1, (e, -e) on u_k, u_k+1;
      //   u_c: 1/2 on u_k, u_k+1;  d q_c/dT = dqc_dT_j, d qd_c/dT = dqdc_dT_j.
      const double a = hs ? 0.5 : 1.0, b = hs ? 0.5 : 0.0, c = hs ? h / 8.0 : 3.0 * h / 8.0, d = hs ? -h / 8.0 : h / 8.0;
      const double e = hs ? h / 8.0 : 0.0;
      for (int i = 0; i < N_; ++i, ++r) {
        const auto Aq = W.dtau_dq.row(i), Av = W.dtau_dqd.row(i), Au = W.dtau_du.row(i);
        double dT = 0.0;
        for (int j = 0; j < N_; ++j) sink(r, qIndex(k, j), inv_tau * a * Aq(j));
        for (int j = 0; j < N_; ++j) sink(r, qIndex(k + 1, j), inv_tau * b * Aq(j));
        for (int j = 0; j < N_; ++j) sink(r, qdIndex(k, j), inv_tau * (c * Aq(j) + 0.5 * Av(j)));
        for (int j = 0; j < N_; ++j) sink(r, qdIndex(k + 1, j), inv_tau * (d * Aq(j) + 0.5 * Av(j)));
        for (int j = 0; j < N_; ++j) sink(r, uIndex(k, j), inv_tau * (e * Av(j) + 0.5 * Au(j)));
        for (int j = 0; j < N_; ++j) sink(r, uIndex(k + 1, j), inv_tau * (-e * Av(j) + 0.5 * Au(j)));
        for (int j = 0; j < N_; ++j) {
          const double v0 = x[qdIndex(k, j)], v1 = x[qdIndex(k + 1, j)];
          const double u0 = x[uIndex(k, j)], u1 = x[uIndex(k + 1, j)];
          const double dqc_dT = hs ? dh / 8.0 * (v0 - v1) : dh / 8.0 * (3.0 * v0 + v1);
          const double dqdc_dT = hs ? dh / 8.0 * (u0 - u1) : 0.0;
          dT += Aq(j) * dqc_dT + Av(j) * dqdc_dT;
        }
        sink(r, kTimeIndex, inv_tau * dT);
      }
    }
  }
}

void CollocationProblem::jacobianValues(const double* x, double* values) {
  std::size_t i = 0;
  jacobianPass(x, [&](int, int, double v) { values[i++] = v; });
}

TerminalState CollocationProblem::contact(const double* x) {
  terminalKinematics(x);
  const Work& W = *work_;
  TerminalState c;
  c.normal_speed = W.vn;
  c.tangential_speed = std::abs(W.vt);
  c.relative_speed = W.vrel.norm();
  c.impulse = W.p;
  if (!has_axis_) {
    // Reported without the smoothing of |v_rel| (kSpeedEps): an arrival at rest has v_n = p = 0.
    c.normal_speed = c.relative_speed;
    c.impulse = c.normal_speed / W.w;
  }
  c.effective_inverse_mass = W.w;
  c.inertia = W.Ic;
  c.lever_arm = std::abs(W.cross);
  c.axis_error = has_axis_ ? wrapAngle(W.term.phi(0) - axis_) : 0.0;
  c.position_error = W.term.p_A - problem_.target.position - problem_.target.velocity * x[0];
  return c;
}

double CollocationProblem::maxViolation(const double* x) {
  VecX lo(n_var_), hi(n_var_), glo(n_con_), ghi(n_con_), g(n_con_);
  variableBounds(lo, hi);
  constraintBounds(glo, ghi);
  constraints(x, g.data());
  const MapVecConst z(x, n_var_);
  double v = 0.0;
  for (int i = 0; i < n_var_; ++i) v = std::max({v, lo(i) - z(i), z(i) - hi(i)});
  for (int i = 0; i < n_con_; ++i) v = std::max({v, glo(i) - g(i), g(i) - ghi(i)});
  return v;
}

Trajectory CollocationProblem::trajectory(const double* x) const {
  VecX times(K_);
  MatX q(N_, K_), qd(N_, K_), u(N_, K_);
  for (int k = 0; k < K_; ++k) {
    times(k) = (k == K_ - 1) ? x[0] : x[0] * k / (K_ - 1.0);
    for (int j = 0; j < N_; ++j) {
      q(j, k) = x[qIndex(k, j)];
      qd(j, k) = x[qdIndex(k, j)];
      u(j, k) = x[uIndex(k, j)];
    }
  }
  const Interpolation interp =
      options_.scheme == CollocationScheme::HermiteSimpson ? Interpolation::CubicHermite : Interpolation::Quadratic;
  return Trajectory(std::move(times), std::move(q), std::move(qd), std::move(u), interp);
}

double CollocationProblem::minClearance(const Trajectory& traj, int samples_per_interval) const {
  if (collision_->numPairs() == 0 || traj.empty()) return kInf;
  CollisionData data(*collision_);
  VecX q(N_), qd(N_), qdd(N_);
  double lowest = kInf;
  const VecX& t = traj.times();
  for (Eigen::Index k = 0; k + 1 < t.size(); ++k) {
    for (int s = 0; s <= samples_per_interval; ++s) {
      traj.evaluate(t(k) + (t(k + 1) - t(k)) * s / samples_per_interval, q, qd, qdd);
      lowest = std::min(lowest, postureClearance(*collision_, data, q));
    }
  }
  return lowest;
}

double CollocationProblem::peakTorque(const Trajectory& traj, int samples_per_interval) const {
  return symdock::peakTorque(*dynamics_, traj, samples_per_interval);
}

void CollocationProblem::fillResult(const double* x, OptimizationResult& result) {
  result.duration = x[0];
  result.variables = n_var_;
  result.constraints = n_con_;
  result.jacobian_nonzeros = numJacobianNonzeros();
  result.hessian_nonzeros = hess_ ? static_cast<int>(hess_->rows.size()) : 0;
  result.objective = physicalObjective(x);
  result.contact = contact(x);
  result.max_constraint_violation = maxViolation(x);
  const auto append = [&](const std::string& text) { result.message += (result.message.empty() ? "" : "; ") + text; };
  if (problem_.joints.max_torque && !options_.torque_constraints) append("joints.max_torque is not enforced (torque rows disabled)");
  if (result.status == OptimizationStatus::Converged) {
    result.trajectory = trajectory(x);
    result.min_clearance = minClearance(result.trajectory, options_.clearance_check_samples);
    result.peak_torque = peakTorque(result.trajectory, options_.clearance_check_samples);
    if (result.min_clearance < 0.0) {  // penetration between samples or by an unselected pair
      result.status = OptimizationStatus::Failed;
      result.collision_between_samples = true;
      append("collision at fine resolution (clearance " + std::to_string(result.min_clearance) + " m)");
    } else if (row_torque_ >= 0 && result.peak_torque > torqueBound() * (1.0 + options_.torque_tolerance)) {
      result.status = OptimizationStatus::Failed;
      append("torque limit exceeded between samples (peak " + std::to_string(result.peak_torque) + " N m > " +
             std::to_string(torqueBound()) + " N m)");
    } else if (torque_deferred_ && result.peak_torque > torqueBound()) {
      result.status = OptimizationStatus::Failed;
      result.torque_rows_needed = true;
      append("torque limit exceeded without the torque rows (peak " + std::to_string(result.peak_torque) +
             " N m > " + std::to_string(torqueBound()) + " N m)");
    }
    if (result.status != OptimizationStatus::Converged) result.trajectory = Trajectory();
  } else {
    result.trajectory = Trajectory();
  }
}

}  // namespace symdock
