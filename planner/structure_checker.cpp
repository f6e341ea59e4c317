#include "planner/structure_checker.hpp"

#include "kinematics/symmetric_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace symdock {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

StructureChecker::StructureChecker(const DockingProblem& problem)
    : StructureChecker(std::make_shared<const CollisionModel>(problem),
                       VecX::Constant(halfCount(problem.chain.numLinks()), problem.joints.limit_min),
                       VecX::Constant(halfCount(problem.chain.numLinks()), problem.joints.limit_max)) {}

StructureChecker::StructureChecker(std::shared_ptr<const CollisionModel> collision, VecX lower, VecX upper)
    : collision_(std::move(collision)),
      lower_(std::move(lower)),
      upper_(std::move(upper)),
      data_(*collision_),
      scratch_(VecX::Zero(collision_->model.N)) {
  const int N = collision_->model.N;
  checkSize("StructureChecker: lower", lower_.size(), N);
  checkSize("StructureChecker: upper", upper_.size(), N);
  if ((lower_.array() > upper_.array()).any()) throw std::invalid_argument("StructureChecker: lower > upper");
}

bool StructureChecker::withinLimits(const RefVecConst& q) const {
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (!(q(i) >= lower_(i) && q(i) <= upper_(i))) return false;  // NaN fails
  }
  return true;
}

namespace {
/// sigma_min(J_v) from phi (Eq. 11): eigenvalues of the 2 x 2 Gram matrix J_v J_v^T.
double sigmaFromPhi(const SymmetricModel& m, const VecX& phi) {
  double sx = 0.0, sy = 0.0, g11 = 0.0, g22 = 0.0, g12 = 0.0;
  for (int j = 0; j < m.N; ++j) {
    sx += m.l(j) * std::sin(phi(j));
    sy += m.Ml(j) * std::cos(phi(j));
    const double jx = -m.c(j) * sx, jy = m.c(j) * sy;
    g11 += jx * jx;
    g22 += jy * jy;
    g12 += jx * jy;
  }
  if (m.N == 1) return std::sqrt(g11 + g22);
  const double mean = 0.5 * (g11 + g22), rad = std::hypot(0.5 * (g11 - g22), g12);
  return std::sqrt(std::max(0.0, mean - rad));
}
}  // namespace

double StructureChecker::sigmaMin(const RefVecConst& q) const {
  computeChainGeometry(*collision_, data_, q, false);
  return sigmaFromPhi(collision_->model, data_.phi);
}

double StructureChecker::certifiedRadius(const RefVecConst& q) const {
  checkSize("StructureChecker: q", q.size(), dimension());
  if (!withinLimits(q)) return -kInf;
  const ClearanceSummary s = clearanceSummary(*collision_, data_, q);
  const double c = collision_->clearance;
  return std::min(s.obstacle - c, 0.5 * (s.self - c));
}

bool StructureChecker::checkMotion(const RefVecConst& q1, const RefVecConst& q2, double* last_valid) const {
  checkSize("StructureChecker::checkMotion: q2", q2.size(), dimension());
  if (deadline_ && deadline_->expired()) {
    if (last_valid) *last_valid = 0.0;
    return false;
  }
  const double r1 = certifiedRadius(q1);
  if (r1 < 0.0) {
    if (last_valid) *last_valid = 0.0;
    return false;
  }
  const double r2 = certifiedRadius(q2);
  if (r2 < 0.0 && !last_valid) return false;
  double D = 0.0;  // Lambda(q2 - q1), collision.hpp "Motion bound"
  for (int j = 0; j < dimension(); ++j) D += collision_->lever_arm(j) * std::abs(q2(j) - q1(j));

  struct Piece {
    double a, b, ra, rb;
    int depth;
  };
  constexpr int kMaxDepth = 70;
  std::array<Piece, kMaxDepth + 4> stack;  // left-first bisection keeps <= depth + 2 pieces
  int top = 0;
  stack[static_cast<std::size_t>(top++)] = {0.0, 1.0, r1, r2, 0};
  while (top > 0) {
    const Piece p = stack[static_cast<std::size_t>(--top)];
    if (p.rb >= 0.0 && p.ra + p.rb >= (p.b - p.a) * D) continue;  // the two balls cover [a, b]
    bool fail = (p.b - p.a) * D < kMinCertifiedStep || p.depth >= kMaxDepth || (deadline_ && deadline_->expired());
    double rm = -kInf;
    const double m = 0.5 * (p.a + p.b);
    if (!fail) {
      scratch_.noalias() = q1 + m * (q2 - q1);
      rm = certifiedRadius(scratch_);
      fail = rm < 0.0;
    }
    if (fail) {
      if (last_valid) *last_valid = p.a;
      return false;
    }
    stack[static_cast<std::size_t>(top++)] = {m, p.b, rm, p.rb, p.depth + 1};
    stack[static_cast<std::size_t>(top++)] = {p.a, m, p.ra, rm, p.depth + 1};
  }
  return true;
}

std::string StructureChecker::whyInvalid(const RefVecConst& q) const {
  checkSize("StructureChecker: q", q.size(), dimension());
  std::ostringstream os;
  for (int i = 0; i < dimension(); ++i) {
    if (!(q(i) >= lower_(i) && q(i) <= upper_(i))) {
      os << "joint " << i + 1 << " = " << q(i) << " rad outside its limits [" << lower_(i) << ", " << upper_(i) << "]";
      return os.str();
    }
  }
  int pair = -1;
  const double c = postureClearance(*collision_, data_, q, &pair);
  if (c < collision_->clearance) {
    os << "clearance " << c << " m < " << collision_->clearance << " m (" << describePair(*collision_, pair) << ")";
    return os.str();
  }
  return {};
}

}  // namespace symdock
