#include <kinematics/symmetric_model.hpp>
#include <dynamics/multibody.hpp>
#include <cstdio>
int main() {
  symdock::ChainModel c; c.links.assign(4, symdock::Link{0.3, 1.0, 0.01, 0.5, 0.0});
  auto m = symdock::makeSymmetricModel(c);
  symdock::FloatingChain f(c);
  // Homogeneous 4-link chain: M = (0.75, 0.25), b = (0.75 + 0.25) * 0.3 = 0.3.
  std::printf("b = %.4f n = %d\n", m.ellipseB(), f.n);
}
