// symdock — INTERNAL: the preallocated workspaces of CollocationProblem (planner/collocation.hpp),
// shared by collocation.cpp (values, Jacobian) and collocation_hessian.cpp (Lagrangian Hessian).
// Not part of the public API: include only from those two files.
#pragma once

#include "planner/collocation.hpp"

#include <array>
#include <memory>
#include <vector>

namespace symdock {

struct CollocationProblem::Work {
  Work(const SymmetricModel& model, const CollisionModel& cm)
      : term(model), dvdq(PlanarJacobian::Zero(2, model.N)), phidot(VecX::Zero(model.N)),
        grad_I(VecX::Zero(model.N)), dvn_dq(VecX::Zero(model.N)), dvn_dqd(VecX::Zero(model.N)),
        dvt_dq(VecX::Zero(model.N)), dvt_dqd(VecX::Zero(model.N)), dd2_dq(VecX::Zero(model.N)),
        dd2_dqd(VecX::Zero(model.N)), dp_dq(VecX::Zero(model.N)), dp_dqd(VecX::Zero(model.N)),
        dP2_dq(VecX::Zero(model.N)), dP2_dqd(VecX::Zero(model.N)), dz_dq(VecX::Zero(model.N)),
        dz_dqd(VecX::Zero(model.N)), drho_dq(VecX::Zero(model.N)), fd_term(model), gIp(VecX::Zero(model.N)),
        gIm(VecX::Zero(model.N)), HI(MatX::Zero(model.N, model.N)), cdata(cm), qc(VecX::Zero(model.N)) {}
  /// The clearance rows' restricted model and its workspace (after the pair selection).
  void setActivePairs(const CollisionModel& cm, const std::vector<int>& pairs) {
    active = std::make_unique<CollisionModel>(cm.restrictedTo(pairs));
    acdata = std::make_unique<CollisionData>(*active);
    avalues = VecX::Zero(active->numPairs());
    agrad = MatX::Zero(active->numPairs(), cm.model.N);
  }
  SymmetricData term;
  PlanarJacobian dvdq;
  VecX phidot, grad_I;
  Vec2 v = Vec2::Zero(), vrel = Vec2::Zero(), n = Vec2::Zero();
  double vn = 0, vt = 0, cross = 0, d2 = 0, Ic = 0, w = 0, p = 0;
  VecX dvn_dq, dvn_dqd, dvt_dq, dvt_dqd, dd2_dq, dd2_dqd, dp_dq, dp_dqd;
  // Plastic capture impulse without a docking axis (collocation.hpp, impact objective):
  // P2 = |K^-1 v_rel|^2 = (|v_rel|^2 - g z^2) / a^2, z = p_A x v_rel, rho = |p_A|^2,
  // D = a I_c + rho, g = (2 a I_c + rho) / D^2 and its partial derivatives g_I, g_rho.
  double P2 = 0, imp_a = 0, imp_z = 0, imp_rho = 0, imp_D = 0, imp_g = 0, imp_gI = 0, imp_grho = 0;
  VecX dP2_dq, dP2_dqd, dz_dq, dz_dqd, drho_dq;
  // Second derivatives of I_c (differences of its analytic gradient) for the impact Hessian.
  SymmetricData fd_term;
  VecX gIp, gIm;
  MatX HI;
  CollisionData cdata;  ///< of the full collision model (pair selection)
  // The clearance rows: the model restricted to the active pairs, in the rows' order (the same
  // values and gradients as the full model's rows of those pairs, without evaluating the others).
  std::unique_ptr<CollisionModel> active;
  std::unique_ptr<CollisionData> acdata;
  VecX avalues;
  MatX agrad;
  VecX qc;
  // Torque rows (allocated only with a torque limit).
  std::unique_ptr<SymmetricDynamicsData> tdata;
  VecX tau, qdc, uc;
  MatX dtau_dq, dtau_dqd, dtau_du;
};

/// Workspace of the Lagrangian Hessian (collocation_hessian.cpp). A "block" is one function of a
/// few local variables z (the terminal node's (q, qdot), one clearance sample's q, one torque
/// sample's (q, qdot, u)); z is linear in the decision variables with coefficients affine in T:
/// z_i = sum over its terms of a(T) x_g, da = da/dT constant.
struct CollocationProblem::HessianWork {
  struct Term {
    int g = 0;        ///< decision-variable index
    double a = 0.0;   ///< dz_i / dx_g at the current T
    double da = 0.0;  ///< d^2 z_i / (dx_g dT)
  };
  static constexpr int kMaxTerms = 4;

  HessianWork(int N, int max_local, const CollisionModel* active_model);

  std::vector<int> rows, cols;  ///< the structure: unique lower-triangle entries (row >= col)
  std::vector<int> slot;        ///< structure slot of every emission of hessianPass(), in order

  // One block: local Hessian H (m x m), local gradient G, T-derivative t of z, its terms.
  int m = 0;
  MatX H;
  VecX G, Gp, Gm, t, Ht, z, zp;
  std::vector<std::array<Term, kMaxTerms>> terms;
  std::vector<int> nterms;

  // Terminal block: prefix sums of the forward kinematics' second and third derivatives.
  VecX SXc, SYs, TXs, TYc;

  // Clearance samples: the active pairs only, in the constraint rows' order.
  std::unique_ptr<CollisionModel> active;
  std::unique_ptr<CollisionData> adata;
  VecX avalues, lam;
  MatX agrad;
};

}  // namespace symdock
