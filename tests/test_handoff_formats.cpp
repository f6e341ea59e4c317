// The six export formats in process (handoff/export_formats.hpp): each written and read back gives
// the same table and CRC (ros2 and ccsds-aem: the columns they carry and their content_crc32), and
// the verification of the bytes passes; bytes changed at seeded positions of the data are refused
// with CorruptError and a message that is valid UTF-8.
#include "handoff_fixtures.hpp"

#include "handoff/export_formats.hpp"
#include "handoff/export_metadata.hpp"
#include "handoff/verify.hpp"

#include "kinematics/types.hpp"
#include "problems/errors.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

using namespace symdock;

namespace {

constexpr const char* kEpoch = "2026-12-17T12:00:00.000000000";

class HandoffFormats : public ::testing::Test {
 protected:
  void SetUp() override {
    bytes_ = readBytes(fx::table1Path(), kExitProblem);
    problem_ = parseProblem(bytes_, fx::table1Path());
    data_ = fx::smoothPlan(problem_, bytes_, 3.3);
    table_ = sampleTable(problem_, data_, 50.0);
  }
  std::string render(const std::string& format) const {
    return renderExport(format, exportMetadata(problem_, data_, table_, 50.0, format, "2026-12-17T11:00:00.000Z", kEpoch),
                        table_);
  }

  std::string bytes_;
  DockingProblem problem_;
  PlanData data_;
  SampleTable table_;
};

bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST_F(HandoffFormats, FullTableFormatsReadBackBitForBit) {
  for (const std::string format : {"csv", "json", "c-header", "hdf5"}) {
    const std::string file = render(format);
    const ExportFile f = readExport("x", file);
    EXPECT_EQ(f.format, format);
    EXPECT_TRUE(f.full_table) << format;
    EXPECT_TRUE(f.joints) << format;
    EXPECT_FALSE(f.text_mismatch) << format << ": " << f.text_mismatch.value_or("");
    ASSERT_EQ(f.table.data.size(), table_.data.size()) << format;
    for (std::size_t i = 0; i < table_.data.size(); ++i) ASSERT_TRUE(sameBits(f.table.data[i], table_.data[i])) << format << " " << i;
    EXPECT_EQ(f.content_crc_key, "crc32");
    EXPECT_EQ(f.content_crc, table_.crc());
    EXPECT_EQ(f.meta["crc32"], crcHex(table_.crc()));
    EXPECT_EQ(f.meta["format"], format);
    EXPECT_EQ(f.meta["sample_count"], table_.rows());
    const VerifyReport v = verifyExportBytes(file, "x." + format);
    EXPECT_EQ(v.crc_value, crcHex(table_.crc()));
    EXPECT_EQ(v.exitCode(), kExitSuccess);
  }
}

TEST_F(HandoffFormats, Ros2CarriesTheJointsAndItsContentCrc) {
  const std::string file = render("ros2");
  const ExportFile f = readExport("x", file);
  EXPECT_EQ(f.format, "ros2");
  EXPECT_FALSE(f.full_table);
  EXPECT_TRUE(f.joints);
  EXPECT_EQ(f.content_crc_key, "content_crc32");
  EXPECT_EQ(f.meta["content_crc32"], crcHex(f.content_crc));
  EXPECT_EQ(f.meta["crc32"], crcHex(table_.crc()));
  ASSERT_EQ(f.table.rows(), table_.rows());
  for (int r = 0; r < table_.rows(); ++r) {
    EXPECT_NEAR(f.table.at(r, 0), table_.at(r, 0), 1e-9);  // time_from_start in whole nanoseconds
    for (int c = 1; c < table_.colEndA(); ++c) ASSERT_TRUE(sameBits(f.table.at(r, c), table_.at(r, c))) << r << " " << c;
  }
  EXPECT_EQ(verifyExportBytes(file, "x.ros2.yaml").crc_field, "content_crc32");
}

TEST_F(HandoffFormats, CcsdsAemCarriesTheAttitudeOfLink1) {
  const std::string file = render("ccsds-aem");
  const ExportFile f = readExport("x", file);
  EXPECT_EQ(f.format, "ccsds-aem");
  EXPECT_FALSE(f.joints);
  EXPECT_EQ(f.meta["content_crc32"], crcHex(f.content_crc));
  EXPECT_NE(file.find("START_TIME = 2026-12-17T12:00:00.000000000\n"), std::string::npos);
  ASSERT_EQ(f.table.rows(), table_.rows());
  for (int r = 0; r < table_.rows(); ++r) {
    EXPECT_NEAR(f.table.at(r, 0), table_.at(r, 0), 1e-9);
    EXPECT_NEAR(wrapAngle(f.table.at(r, f.table.colBase()) - table_.at(r, table_.colBase())), 0.0, 1e-12);
    EXPECT_NEAR(f.table.at(r, f.table.colBase() + 1), table_.at(r, table_.colBase() + 1), 1e-15);
  }
  const VerifyReport v = verifyExportBytes(file, "x.aem");
  EXPECT_FALSE(v.limits_checked);
  EXPECT_EQ(v.crc_field, "content_crc32");
}

TEST_F(HandoffFormats, UnknownFormatAndNonExportsAreRefused) {
  EXPECT_THROW((void)render("xml"), UsageError);
  EXPECT_THROW((void)defaultExportName("xml"), UsageError);
  EXPECT_EQ(defaultExportName("ros2"), "export.ros2.yaml");
  EXPECT_THROW((void)readExport("x", "hello\n"), CorruptError);
  EXPECT_THROW((void)readExport("x", ""), CorruptError);
  EXPECT_THROW((void)readExport("x", "{\"metadata\": {\"joint_count\": \"three\"}}"), CorruptError);
  EXPECT_THROW((void)readExport("x", "# schema: 1\n# crc32: 7\n"), CorruptError);
}

TEST_F(HandoffFormats, TheSameDoublesSpelledOtherwiseAreRefusedAfterTheCrc) {
  // A value spelled otherwise that reads as the same double (t = 0 as "0.0", as a digit changed
  // beyond the 17th significant one would): the CRC matches, the text does not.
  std::string csv = render("csv");
  const std::size_t row = csv.find('\n', csv.find("t [s]")) + 1;
  const std::string zero = "0,";  // t = 0 of the first row, spelled "0.0" (the same double)
  ASSERT_EQ(csv.substr(row, 2), zero);
  csv.replace(row, 1, "0.0");
  const ExportFile f = readExport("x", csv);
  EXPECT_EQ(f.content_crc, table_.crc());
  ASSERT_TRUE(f.text_mismatch);
  try {
    (void)verifyExportBytes(csv, "x.csv");
    FAIL() << "verified";
  } catch (const CorruptError& e) {
    EXPECT_NE(std::string(e.what()).find("not the %.17g text"), std::string::npos) << e.what();
  }
}

/// The byte range of a format's data: what the CRC (and, for csv and c-header, the text check)
/// covers. The metadata outside it is not covered (a changed limit there is a limit check's finding).
std::pair<std::size_t, std::size_t> dataRange(const std::string& format, const std::string& bytes) {
  if (format == "csv") return {bytes.find("\nt [s]") + 1, bytes.size()};
  if (format == "c-header") {
    const std::string decl = "symdock_plan_table[SYMDOCK_PLAN_ROWS][SYMDOCK_PLAN_COLS] = {";
    const std::size_t a = bytes.find(decl) + decl.size();
    return {a, bytes.find("};", a) + 2};
  }
  return {bytes.find("DATA_START\n"), bytes.find("DATA_STOP\n") + 10};  // ccsds-aem
}

TEST_F(HandoffFormats, ChangedBytesOfTheDataAreCorruptWithValidUtf8Messages) {
  std::mt19937 rng(20261217);
  int refused = 0;
  for (const std::string format : {"csv", "c-header", "ccsds-aem"}) {
    const std::string file = render(format);
    ASSERT_NO_THROW((void)verifyExportBytes(file, "plan/export"));
    const auto [a, b] = dataRange(format, file);
    ASSERT_LT(a, b);
    std::uniform_int_distribution<std::size_t> at(a, b - 1);
    std::uniform_int_distribution<int> flip(1, 255);
    for (int k = 0; k < 50; ++k) {
      std::string bytes = file;
      const std::size_t p = at(rng);
      bytes[p] = static_cast<char>(static_cast<unsigned char>(bytes[p]) ^ flip(rng));
      try {
        (void)verifyExportBytes(bytes, "plan/export");
        ADD_FAILURE() << format << ": byte " << p << " changed, still verified";
      } catch (const CorruptError& e) {
        ++refused;
        EXPECT_EQ(e.code(), kExitCrc);
        EXPECT_TRUE(fx::validUtf8(e.what())) << format << " byte " << p;
        EXPECT_EQ(std::string(e.what()).rfind("plan/export", 0), 0u) << e.what();
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << format << ": byte " << p << ": not a CorruptError: " << e.what();
      }
    }
  }
  EXPECT_EQ(refused, 150);
}

TEST(HandoffUtf8, TheCheckItself) {
  EXPECT_TRUE(fx::validUtf8("plain ASCII"));
  EXPECT_TRUE(fx::validUtf8("\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80"));  // é € 😀
  EXPECT_FALSE(fx::validUtf8("\xFF"));
  EXPECT_FALSE(fx::validUtf8("\xC3"));                 // truncated
  EXPECT_FALSE(fx::validUtf8("\xC0\xAF"));             // overlong '/'
  EXPECT_FALSE(fx::validUtf8("\xED\xA0\x80"));         // a surrogate
  EXPECT_FALSE(fx::validUtf8("\xF4\x90\x80\x80"));     // beyond U+10FFFF
  EXPECT_TRUE(fx::validUtf8(printable("bad \xFF\xC3 bytes")));
}

}  // namespace
