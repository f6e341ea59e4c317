// campaign/table.hpp: number cells (%.10g, "" for NaN, inf) and their round trip through
// cellNumber, lines split and joined, and CsvTable's columns by name.
#include "campaign/table.hpp"
#include "problems/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

using namespace symdock;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

TEST(CampaignCell, Format) {
  EXPECT_EQ(cell(0.0), "0");
  EXPECT_EQ(cell(1.5), "1.5");
  EXPECT_EQ(cell(-2.0), "-2");
  EXPECT_EQ(cell(1.0 / 3.0), "0.3333333333");            // ten significant digits
  EXPECT_EQ(cell(123456789012.0), "1.23456789e+11");     // %g switches to the exponent form
  EXPECT_EQ(cell(1.0e-7), "1e-07");
  EXPECT_EQ(cell(std::nan("")), "");
  EXPECT_EQ(cell(kInf), "inf");
  EXPECT_EQ(cell(-kInf), "-inf");
  EXPECT_EQ(cell(std::optional<double>()), "");
  EXPECT_EQ(cell(std::optional<double>(0.25)), "0.25");
}

TEST(CampaignCell, RoundTrip) {
  // A number read back from its cell prints as the same cell (%.10g is a fixed point of the trip).
  for (const double v : {0.0, 1.0 / 3.0, -2.5e-12, 6.02214076e23, 0.1, 123.456, -kInf, kInf}) {
    const std::string c = cell(v);
    EXPECT_EQ(cell(cellNumber(c)), c) << v;
  }
  EXPECT_EQ(cellNumber("0.3333333333"), 0.3333333333);
  EXPECT_TRUE(std::isnan(cellNumber("")));
  EXPECT_EQ(cellNumber("inf"), kInf);
  EXPECT_EQ(cellNumber("-inf"), -kInf);
  // Text that is not a whole number is a corrupt table.
  EXPECT_THROW(cellNumber("captured"), CorruptError);
  EXPECT_THROW(cellNumber("1.5x"), CorruptError);
  EXPECT_THROW(cellNumber("1e999"), CorruptError);  // out of range
}

TEST(CampaignCsv, SplitAndJoin) {
  EXPECT_EQ(splitCsv("a,b,c"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(splitCsv("a,,c"), (std::vector<std::string>{"a", "", "c"}));
  EXPECT_EQ(splitCsv("a,b,"), (std::vector<std::string>{"a", "b", ""}));  // a trailing empty cell
  EXPECT_EQ(splitCsv(",a"), (std::vector<std::string>{"", "a"}));
  EXPECT_TRUE(splitCsv("").empty());
  for (const std::string line : {"a,b,c", "a,,c", "a,b,", ",a", "x"}) EXPECT_EQ(joinCsv(splitCsv(line)), line);
}

TEST(CampaignCsv, TableByColumnName) {
  const CsvTable t("run,time [s],status,v_n [m/s]", {"0,1.5,captured,0.002", "1,,timeout,", "2,inf,captured,-inf"});
  ASSERT_EQ(t.rows(), 3u);
  EXPECT_TRUE(t.hasColumn("time"));       // the unit is not part of the name
  EXPECT_FALSE(t.hasColumn("time [s]"));
  EXPECT_EQ(t.text(0, "status"), "captured");
  EXPECT_EQ(t.number(0, "time"), 1.5);
  EXPECT_EQ(t.number(0, "v_n"), 0.002);
  EXPECT_TRUE(std::isnan(t.number(1, "time")));
  EXPECT_TRUE(std::isnan(t.number(1, "v_n")));  // the last cell, empty
  EXPECT_EQ(t.number(2, "time"), kInf);
  EXPECT_EQ(t.number(2, "v_n"), -kInf);
  EXPECT_THROW((void)t.text(0, "nope"), std::invalid_argument);
  EXPECT_THROW((void)t.text(3, "run"), std::out_of_range);
  EXPECT_THROW((void)t.number(1, "status"), CorruptError);
  // A row with another cell count than the header.
  EXPECT_THROW(CsvTable("a,b", {"1,2", "1,2,3"}), CorruptError);
  EXPECT_THROW(CsvTable("a,b", {"1"}), CorruptError);
  EXPECT_EQ(CsvTable("a,b", {}).rows(), 0u);
}
