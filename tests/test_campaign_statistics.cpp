// campaign/statistics.hpp: the type 7 quantile against hand-computed values, NaN and infinity
// ignored; the Wilson score interval at known values and at its edges (n = 0, k = 0, k = n).
#include "campaign/statistics.hpp"
#include "handoff/json_numbers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

using namespace symdock;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kZ95 = 1.959963984540054;  // the standard normal's 97.5 % quantile

}  // namespace

TEST(CampaignQuantile, Type7AgainstHandComputedValues) {
  // Sorted: 1 2 3 4 5 (order does not matter). h = 4 p.
  const std::vector<double> v = {3.0, 1.0, 5.0, 2.0, 4.0};
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(quantile(v, 0.1), 1.4);   // h = 0.4: 1 + 0.4 (2 - 1)
  EXPECT_DOUBLE_EQ(quantile(v, 0.95), 4.8);  // h = 3.8: 4 + 0.8 (5 - 4)
  // Four values 10 20 30 40: h = 3 p; p = 0.5 -> h = 1.5 -> 20 + 0.5 (30 - 20) = 25 (NumPy's 25.0).
  EXPECT_DOUBLE_EQ(quantile({40.0, 10.0, 30.0, 20.0}, 0.5), 25.0);
  EXPECT_DOUBLE_EQ(quantile({40.0, 10.0, 30.0, 20.0}, 0.25), 17.5);  // h = 0.75
  // One value is every quantile; p outside [0, 1] is clamped.
  EXPECT_DOUBLE_EQ(quantile({7.0}, 0.3), 7.0);
  EXPECT_DOUBLE_EQ(quantile(v, -1.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(v, 2.0), 5.0);
}

TEST(CampaignQuantile, NonFiniteValuesAreIgnored) {
  // The finite values 1 2 3 4 5 with NaN (a "not applicable" cell) and infinities mixed in.
  const std::vector<double> v = {kNaN, 3.0, kInf, 1.0, 5.0, -kInf, 2.0, 4.0, kNaN};
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(v, 0.95), 4.8);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 5.0);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
  EXPECT_TRUE(std::isnan(quantile({kNaN, kInf, -kInf}, 0.5)));
}

TEST(CampaignQuantile, MaxFinite) {
  EXPECT_DOUBLE_EQ(maxFinite({kNaN, 2.0, kInf, -3.0, 1.5}), 2.0);
  EXPECT_DOUBLE_EQ(maxFinite({-kInf, -4.0}), -4.0);
  EXPECT_TRUE(std::isnan(maxFinite({})));
  EXPECT_TRUE(std::isnan(maxFinite({kNaN, kInf})));
}

TEST(CampaignWilson, KnownValues) {
  // 50 of 100 at 95 %: centre 0.5, half width z / (1 + z^2/100) sqrt(0.0025 + z^2 / 40000).
  const double z2 = kZ95 * kZ95;
  const double half = kZ95 / (1.0 + z2 / 100.0) * std::sqrt(0.25 / 100.0 + z2 / 40000.0);
  const Interval a = wilsonInterval(50, 100);
  EXPECT_NEAR(a.low, 0.5 - half, 1e-14);
  EXPECT_NEAR(a.high, 0.5 + half, 1e-14);
  EXPECT_NEAR(a.low, 0.4038315, 1e-7);  // the tabulated value (e.g. R's prop.test without correction)
  EXPECT_NEAR(a.high, 0.5961685, 1e-7);
  // 8 of 10: [0.4901625, 0.9433178].
  const Interval b = wilsonInterval(8, 10);
  EXPECT_NEAR(b.low, 0.4901625, 1e-7);
  EXPECT_NEAR(b.high, 0.9433178, 1e-7);
  // Another confidence: 90 % is narrower.
  const Interval c = wilsonInterval(8, 10, 0.90);
  EXPECT_GT(c.low, b.low);
  EXPECT_LT(c.high, b.high);
}

TEST(CampaignWilson, Edges) {
  const Interval none = wilsonInterval(0, 0);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_EQ(none.high, 1.0);
  // k = 0: [0, z^2 / (n + z^2)]; k = n: [n / (n + z^2), 1].
  const double z2 = kZ95 * kZ95;
  const Interval zero = wilsonInterval(0, 40);
  EXPECT_EQ(zero.low, 0.0);
  EXPECT_NEAR(zero.high, z2 / (40.0 + z2), 1e-15);
  const Interval all = wilsonInterval(40, 40);
  EXPECT_NEAR(all.low, 40.0 / (40.0 + z2), 1e-15);
  EXPECT_EQ(all.high, 1.0);
  EXPECT_THROW(wilsonInterval(3, 2), std::invalid_argument);
  EXPECT_THROW(wilsonInterval(1, 2, 1.0), std::invalid_argument);
  EXPECT_THROW(wilsonInterval(1, 2, 0.0), std::invalid_argument);
}

TEST(JsonNumbers, RoundSigKeepsSignificantDigits) {
  EXPECT_EQ(roundSig(123.456789, 4), 123.5);
  EXPECT_EQ(roundSig(-0.000123456, 2), -0.00012);
  EXPECT_EQ(roundSig(0.0), 0.0);
  EXPECT_EQ(roundSig(kInf), kInf);
  EXPECT_TRUE(std::isnan(roundSig(kNaN)));
}
