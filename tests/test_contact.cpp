// The contact model (dynamics/contact.hpp) against closed forms: a straight two-link chain whose
// CoM, inertia and lever arm are known by hand, and the printable() escaping of error messages.
#include "dynamics/contact.hpp"
#include "problems/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace symdock {
namespace {

// Two homogeneous links of length l, mass m, inertia I along the X axis: P = (-l, 0), (0, 0), (l, 0).
// CoM at the origin, I_c = 2 (I + m (l/2)^2), end A's arm (-l, 0).
struct StraightPair {
  double l = 0.4, m = 1.5, I = 0.03;
  ChainModel chain;
  Points2 P{2, 3};
  StraightPair() {
    chain.links.assign(2, Link{l, m, I, 0.5, 0.0});
    P << -l, 0.0, l, 0.0, 0.0, 0.0;
  }
  double Ic() const { return 2.0 * (I + m * 0.25 * l * l); }
};

TEST(Contact, DockingAxisClosedForm) {
  const StraightPair s;
  TargetSpec target;
  target.docking_axis = std::numbers::pi / 2.0;  // n = (0, 1): d = |(-l)(1) - 0| = l
  target.velocity = Vec2(0.001, 0.0);
  const Vec2 v_a(0.003, 0.01);  // v_rel = (0.002, 0.01)
  const ContactState c = contactState(s.chain, target, s.P, v_a);
  const double w = 1.0 / (2.0 * s.m) + s.l * s.l / s.Ic();
  EXPECT_NEAR(c.normal_speed, 0.01, 1e-15);
  EXPECT_NEAR(c.tangential_speed, 0.002, 1e-15);
  EXPECT_NEAR(c.relative_speed, std::hypot(0.002, 0.01), 1e-15);
  EXPECT_NEAR(c.inertia, s.Ic(), 1e-15);
  EXPECT_NEAR(c.lever_arm, s.l, 1e-15);
  EXPECT_NEAR(c.effective_inverse_mass, w, 1e-12);
  EXPECT_NEAR(c.impulse, 0.01 / w, 1e-15);
}

TEST(Contact, WithoutAxisTheNormalIsTheRelativeVelocity) {
  const StraightPair s;
  TargetSpec target;
  target.mass = 3.0;
  const Vec2 v_a(0.003, 0.004);  // |v_rel| = 0.005, n = (0.6, 0.8): d = |(-l)(0.8)| = 0.8 l
  const ContactState c = contactState(s.chain, target, s.P, v_a);
  const double d = 0.8 * s.l;
  const double w = 1.0 / (2.0 * s.m) + d * d / s.Ic() + 1.0 / 3.0;
  EXPECT_NEAR(c.normal_speed, 0.005, 1e-15);
  EXPECT_EQ(c.tangential_speed, 0.0);
  EXPECT_NEAR(c.lever_arm, d, 1e-15);
  EXPECT_NEAR(c.impulse, 0.005 / w, 1e-15);
}

TEST(Contact, AxisThroughTheCentreOfMassHasNoRotationalTerm) {
  const StraightPair s;
  TargetSpec target;
  target.docking_axis = std::numbers::pi;  // along the chain: the impulse line passes through the CoM
  const ContactState c = contactState(s.chain, target, s.P, Vec2(-0.01, 0.0));
  EXPECT_NEAR(c.lever_arm, 0.0, 1e-15);
  EXPECT_NEAR(c.impulse, 0.01 * 2.0 * s.m, 1e-14);
}

TEST(Contact, ChecksThePointCount) {
  const StraightPair s;
  EXPECT_THROW(contactState(s.chain, TargetSpec{}, Points2(2, 2), Vec2::Zero()), std::invalid_argument);
}

TEST(Errors, PrintableEscapesControlAndInvalidUtf8) {
  EXPECT_EQ(printable("plain text"), "plain text");
  EXPECT_EQ(printable("a\nb\tc"), "a\\x0Ab\\x09c");
  EXPECT_EQ(printable("caf\xC3\xA9 \xE2\x82\xAC"), "caf\xC3\xA9 \xE2\x82\xAC");  // valid 2- and 3-byte sequences kept
  EXPECT_EQ(printable("\xFF\xC3"), "\\xFF\\xC3");                              // invalid byte, truncated sequence
  EXPECT_EQ(printable("\xC0\xAF"), "\\xC0\\xAF");                              // overlong form
  EXPECT_EQ(printable("\xED\xA0\x80"), "\\xED\\xA0\\x80");                     // surrogate
  EXPECT_EQ(printable(std::string_view("\0x", 2)), "\\x00x");
  const CorruptError e("bad \x01 byte");
  EXPECT_STREQ(e.what(), "bad \\x01 byte");
  EXPECT_EQ(e.code(), kExitCrc);
  const ProblemError p("f.yaml", "structure.links", "must not be empty");
  EXPECT_EQ(p.code(), kExitProblem);
  EXPECT_EQ(p.field(), "structure.links");
}

}  // namespace
}  // namespace symdock
