// A downstream program built against an installed symdock (find_package(symdock)).
#include <campaign/statistics.hpp>
#include <dynamics/multibody.hpp>
#include <kinematics/symmetric_model.hpp>
#include <planner/trajectory.hpp>

#include <cstdio>

int main() {
  symdock::ChainModel c;
  c.links.assign(4, symdock::Link{0.3, 1.0, 0.01, 0.5, 0.0});
  const auto m = symdock::makeSymmetricModel(c);
  const symdock::FloatingChain f(c);
  // Homogeneous 4-link chain: M = (0.75, 0.25), b = (0.75 + 0.25) * 0.3 = 0.3.
  // Rest-to-rest over 1 rad with a = 1 rad/s^2 and v = 10 rad/s: triangular, T = 2 sqrt(D / a) = 2.
  std::printf("b = %.4f n = %d T = %.4f\n", m.ellipseB(), f.n, symdock::minimumJointTime(1.0, 10.0, 1.0, 0.0));
  // The campaign library: 40 of 40 runs, 95 % Wilson interval [40 / (40 + z^2), 1] = [0.9124, 1].
  const symdock::Interval w = symdock::wilsonInterval(40, 40);
  std::printf("wilson %.4f %.4f\n", w.low, w.high);
}
