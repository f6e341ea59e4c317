#include "dynamics/contact.hpp"

#include <cmath>

namespace symdock {

ContactState contactState(const ChainModel& chain, const TargetSpec& target, const Points2& P, const Vec2& v_a) {
  const int n = chain.numLinks();
  checkSize("contactState: joint points", P.cols(), n + 1);
  const Vec2 v_rel = v_a - target.velocity;
  ContactState s;
  s.relative_speed = v_rel.norm();
  Vec2 nrm;
  if (target.docking_axis) {
    nrm = Vec2(std::cos(*target.docking_axis), std::sin(*target.docking_axis));
    s.normal_speed = v_rel.dot(nrm);
    s.tangential_speed = std::abs(v_rel.dot(perp(nrm)));
  } else {
    s.normal_speed = s.relative_speed;
    nrm = s.relative_speed > 0.0 ? Vec2(v_rel / s.relative_speed) : Vec2(1.0, 0.0);
  }
  Points2 C(2, n);
  linkCentres(chain, P, C);
  const Vec2 rc = centreOfMass(chain, P);
  double Ic = 0.0;
  for (int i = 0; i < n; ++i) {
    const Link& L = chain.links[static_cast<std::size_t>(i)];
    Ic += L.inertia + L.mass * (C.col(i) - rc).squaredNorm();
  }
  const Vec2 arm = P.col(0) - rc;
  s.inertia = Ic;
  s.lever_arm = std::abs(arm.x() * nrm.y() - arm.y() * nrm.x());
  s.effective_inverse_mass = 1.0 / chain.totalMass() + s.lever_arm * s.lever_arm / Ic +
                             (std::isfinite(target.mass) ? 1.0 / target.mass : 0.0);
  s.impulse = s.normal_speed / s.effective_inverse_mass;
  return s;
}

}  // namespace symdock
