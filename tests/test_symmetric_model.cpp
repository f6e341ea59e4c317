#include "kinematics/symmetric_model.hpp"

#include <gtest/gtest.h>

using namespace symdock;

TEST(SymmetricModel, Table1) {
  ChainModel chain;
  chain.links = {{0.3, 1.235, 0.0272, 0.410, 0.02}, {0.3, 1.011, 0.0232, 0.5, 0.02},
                 {0.3, 1.168, 0.0255, 0.5, 0.02}, {0.3, 1.182, 0.0263, 0.573, 0.02}};
  const SymmetricModel m = makeSymmetricModel(chain);
  EXPECT_NEAR(m.M(0), 0.694194, 1e-6);
  EXPECT_NEAR(m.M(1), 0.237054, 1e-6);
  EXPECT_NEAR(m.ellipseB(), 0.279374, 1e-6);
}
