// End-to-end tests of `symdock export` and `symdock verify` on the Table 1 plan: every
// format is read back by software symdock did not write (gcc/g++ compiling a C program against the
// header, node with the ROS 2 message definitions and CDR serializer, h5dump and GNU Octave for
// hdf5), the CRC is the same in every format and is recomputed here from the csv text, a flipped
// digit or byte gives exit 12, limits give exit 13, the replay exit 14. The consumers are installed
// by scripts/setup (and `npm ci` in tests/consumers by scripts/test): a missing one FAILS the test.
#include "cli_runner.hpp"
#include "kinematics/types.hpp"

#include <boost/crc.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using symdock::testing::readFile;
using symdock::testing::runSymdock;
using symdock::testing::RunResult;

const std::string kTable1 = "problems/matunaga_four_link.yaml";
const fs::path kConsumers = fs::path(SYMDOCK_PROBLEMS_DIR) / ".." / "tests" / "consumers";
const std::vector<std::string> kFormats{"csv", "json", "c-header", "ros2", "hdf5", "ccsds-aem"};
const std::map<std::string, std::string> kFiles{{"csv", "export.csv"},      {"json", "export.json"},
                                                {"c-header", "export.h"},   {"ros2", "export.ros2.yaml"},
                                                {"hdf5", "export.h5"},      {"ccsds-aem", "export.aem"}};

/// Runs a shell command: exit code and stdout (stderr appended to it).
RunResult shell(const std::string& cmd) {
  static int counter = 0;
  const fs::path out = fs::temp_directory_path() / ("symdock_export_sh_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const int status = std::system(("(" + cmd + ") >'" + out.string() + "' 2>&1").c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readFile(out);
  fs::remove(out);
  return r;
}

/// Fails (not skips) when a consumer the set-up installs is missing.
void requireTool(const std::string& tool) {
  ASSERT_EQ(shell("command -v " + tool).code, 0) << tool << " is missing: run scripts/setup";
}

std::string sha256(const fs::path& p) {
  const RunResult r = shell("sha256sum '" + p.string() + "'");
  return r.out.substr(0, 64);
}

std::string crcHex(std::uint32_t c) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", c);
  return b;
}

/// The csv export's data rows parsed as doubles (the %.17g text), row-major.
std::vector<double> csvTable(const std::string& csv, int* cols = nullptr) {
  std::istringstream in(csv);
  std::string line;
  std::vector<double> v;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) continue;
    if (header) {
      header = false;
      if (cols) *cols = 1 + static_cast<int>(std::count(line.begin(), line.end(), ','));
      continue;
    }
    std::istringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
  }
  return v;
}

std::uint32_t crcOfDoubles(const std::vector<double>& v) {
  boost::crc_32_type crc;
  for (double x : v) {
    const auto u = std::bit_cast<std::uint64_t>(x);
    unsigned char b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(u >> (8 * i));
    crc.process_bytes(b, 8);
  }
  return crc.checksum();
}

/// The csv's metadata line "# key: value" as JSON.
json csvMeta(const std::string& csv, const std::string& key) {
  const std::string tag = "# " + key + ": ";
  const auto p = csv.find(tag);
  if (p == std::string::npos) return json();
  const auto e = csv.find('\n', p);
  return json::parse(csv.substr(p + tag.size(), e - p - tag.size()));
}

void writeFile(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

/// The csv text with its data rows replaced by `table` (%.17g) and its crc32 line re-signed.
std::string resignedCsv(const std::string& csv, const std::vector<double>& table, int cols) {
  std::string out;
  std::istringstream in(csv);
  std::string line;
  std::size_t k = 0;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.rfind("# crc32: ", 0) == 0) line = "# crc32: \"" + crcHex(crcOfDoubles(table)) + "\"";
    if (line.rfind("# ", 0) != 0) {
      if (!header) {
        line.clear();
        for (int c = 0; c < cols; ++c) {
          char b[40];
          std::snprintf(b, sizeof b, "%s%.17g", c ? "," : "", table[k++]);
          line += b;
        }
      }
      header = false;
    }
    out += line + "\n";
  }
  return out;
}

/// The Table 1 plan and its six exports, made once for the suite.
class CliExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = symdock::testing::scratchDir("export", "suite");
    plan_ = base_ / "plan";
    const RunResult p = runSymdock("plan " + kTable1 + " --out '" + plan_.string() + "'");
    ASSERT_EQ(p.code, 0) << p.err;
    for (const std::string& f : kFormats) {
      const RunResult r =
          runSymdock("export '" + plan_.string() + "' --format " + f + " --epoch 2026-12-17T12:00:00Z --json");
      ASSERT_EQ(r.code, 0) << f << "\n" << r.err;
      results_[f] = json::parse(r.out);
    }
  }
  static void TearDownTestSuite() { fs::remove_all(base_); }
  static fs::path file(const std::string& format) { return plan_ / kFiles.at(format); }
  static fs::path copyTo(const std::string& format, const std::string& name) {
    const fs::path p = base_ / name;
    fs::copy_file(file(format), p, fs::copy_options::overwrite_existing);
    return p;
  }

  static inline fs::path base_, plan_;
  static inline std::map<std::string, json> results_;
};

TEST_F(CliExport, PlanDirHoldsVersionedKnotsAndTheProblemBytes) {
  const json d = json::parse(readFile(plan_ / "plan_data.json"));
  EXPECT_EQ(d["schema"], "symdock.plan_data");
  EXPECT_EQ(d["version"], 1);
  EXPECT_EQ(d["interpolation"], "cubic-hermite");
  EXPECT_EQ(d["problem"]["sha256"], sha256(fs::path(SYMDOCK_PROBLEMS_DIR) / "matunaga_four_link.yaml"));
  EXPECT_EQ(readFile(plan_ / "problem.yaml"), readFile(fs::path(SYMDOCK_PROBLEMS_DIR) / "matunaga_four_link.yaml"));
  EXPECT_EQ(d["knots"]["t"].size(), d["knots"]["q"].size());
  EXPECT_EQ(d["knots"]["q"][0].size(), 2u);  // N = 2 symmetric joints
  EXPECT_EQ(d["validation_trace"]["t"].size(), d["validation_trace"]["base_attitude"].size());
}

TEST_F(CliExport, TheTable1PlanIsWithinItsLimitsBetweenKnotsAndAnUnretimedOneIsExit13) {
  // The collocation bounds the rates at the knots only (planner/collocation.hpp: between them the
  // cubic Hermite's quadratic rate can exceed them by max_accel h / 16); plan() retimes the solution
  // (planner/plan.hpp), so the default export of a fresh plan passes the 1e-9 check (SetUpTestSuite).
  const json& j = results_["csv"];
  const json d = json::parse(readFile(plan_ / "plan_data.json"));
  const json pj = json::parse(readFile(plan_ / "plan.json"));
  const double s = d["retime_factor"];
  EXPECT_EQ(j["time_scale"].get<double>(), s);  // the planner's factor: the export never retimes
  EXPECT_EQ(pj["stages"]["optimization"]["retime_factor"].get<double>(), s);
  EXPECT_GT(s, 1.0);    // measured 1.00108: the optimiser's rate peaks between the knots
  EXPECT_LT(s, 1.015);  // at most 1 + max_accel h / (4 max_rate) = 1.0145 for K = 31 (planner/plan.hpp)
  EXPECT_LE(j["peaks"]["rate"].get<double>(), 0.5 * (1 + 1e-9));
  EXPECT_LE(j["peaks"]["acceleration"].get<double>(), 0.2 * (1 + 1e-9));
  EXPECT_EQ(j["duration"].get<double>(), j["planned_duration"].get<double>());
  // The optimiser's own solution (the knots un-retimed, as plan_data.json files before the planner
  // retimed): beyond max_rate between the knots, exit 13, with the advice to re-plan.
  const fs::path old = base_ / "unretimed";
  fs::create_directories(old);
  fs::copy_file(plan_ / "problem.yaml", old / "problem.yaml", fs::copy_options::overwrite_existing);
  json u = d;
  u.erase("retime_factor");
  for (json& t : u["knots"]["t"]) t = t.get<double>() / s;
  for (json& k : u["knots"]["qdot"]) for (json& v : k) v = v.get<double>() * s;
  for (json& k : u["knots"]["u"]) for (json& v : k) v = v.get<double>() * s * s;
  writeFile(old / "plan_data.json", u.dump());
  const RunResult r = runSymdock("export '" + old.string() + "' --format csv");
  EXPECT_EQ(r.code, 13) << r.err;
  EXPECT_NE(r.err.find("max_rate"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("re-run `symdock plan --out`"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(old / "export.csv"));
}

TEST_F(CliExport, CrcIsTheSameInEveryFormatAndRecomputedFromTheCsvText) {
  const std::string crc = results_["csv"]["crc32"];
  for (const std::string& f : kFormats) EXPECT_EQ(results_[f]["crc32"], crc) << f;
  int cols = 0;
  const std::string csv = readFile(file("csv"));
  const std::vector<double> table = csvTable(csv, &cols);
  EXPECT_EQ(cols, 17);  // t + 3 joints x 4 + end A (2) + base attitude and rate
  EXPECT_EQ(crcHex(crcOfDoubles(table)), crc);
  EXPECT_EQ(csvMeta(csv, "crc32"), crc);
  const int rows = static_cast<int>(table.size()) / cols;
  const double T = results_["csv"]["duration"];
  EXPECT_EQ(rows, results_["csv"]["sample_count"]);
  EXPECT_EQ(rows, static_cast<int>(std::ceil(T * 50.0 - 1e-9)) + 1);
  EXPECT_EQ(table[0], 0.0);
  EXPECT_EQ(table[static_cast<std::size_t>(cols)], 1.0 / 50.0);
  EXPECT_EQ(table[static_cast<std::size_t>((rows - 1) * cols)], T);
  for (int r = 0; r < rows; ++r) {  // mirrored joints expanded: theta_3 = theta_1 (docs/physics.md §2)
    EXPECT_EQ(table[static_cast<std::size_t>(r * cols + 1)], table[static_cast<std::size_t>(r * cols + 3)]);
  }
  // Initial posture (-120, 120, -120) deg, end A at the problem's start, base rate finite.
  EXPECT_NEAR(table[1], -120.0 * symdock::kDegToRad, 1e-9);
  EXPECT_NEAR(table[2], 120.0 * symdock::kDegToRad, 1e-9);
  EXPECT_NEAR(table[13], 0.2991558747, 1e-6);
  // The last end A sample is the validation flight's at T: within the 5 mm capture tolerance of the target.
  const std::size_t last = static_cast<std::size_t>((rows - 1) * cols);
  EXPECT_LT(std::hypot(table[last + 13] - 0.55, table[last + 14]), 0.005);
}

TEST_F(CliExport, CHeaderCompilesAsC99AndCxx17AndRecomputesTheCrc) {
  requireTool("gcc");
  requireTool("g++");
  const std::string crc = results_["c-header"]["crc32"];
  const std::string src = (kConsumers / "crc_check.c").string();
  const std::string def = "-DSYMDOCK_PLAN_HEADER='\"" + file("c-header").string() + "\"'";
  for (const std::string& cc : {std::string("gcc -std=c99 -Wall -Wextra -Werror -pedantic"),
                                std::string("g++ -std=c++17 -x c++ -Wall -Wextra -Werror -pedantic")}) {
    const fs::path exe = base_ / "crc_check";
    const RunResult c = shell(cc + " " + def + " '" + src + "' -o '" + exe.string() + "'");
    ASSERT_EQ(c.code, 0) << cc << "\n" << c.out;
    const RunResult r = shell("'" + exe.string() + "'");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(r.out.rfind("crc32 " + crc + " rows " + std::to_string(results_["csv"]["sample_count"].get<int>()) + " cols 17 joints 3", 0), 0u)
        << r.out;
    EXPECT_NE(r.out.find("first_column t [s]"), std::string::npos) << r.out;
  }
}

TEST_F(CliExport, Ros2RoundTripsThroughTheRealMessageDefinitionsAndCdr) {
  requireTool("node");
  ASSERT_TRUE(fs::exists(kConsumers / "node_modules" / "@foxglove" / "rosmsg2-serialization"))
      << "tests/consumers/node_modules is missing: run `npm ci` in tests/consumers (scripts/test does)";
  const RunResult r = shell("cd '" + kConsumers.string() + "' && node ros2_roundtrip.js '" + file("ros2").string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["equal"]);
  EXPECT_EQ(j["points"], results_["csv"]["sample_count"]);
  EXPECT_EQ(j["joints"], 3);
  EXPECT_GT(j["cdr_bytes"].get<int>(), 200 * 4 * 3 * 8);
  // node recomputed the content CRC from the DECODED CDR message: the file's metadata value.
  const std::string yaml = readFile(file("ros2"));
  const json meta = json::parse(yaml.substr(std::string("# symdock-metadata: ").size(), yaml.find('\n') - 20));
  EXPECT_EQ(j["content_crc32"], meta["content_crc32"]);
  // The last point: t = T to the nanosecond, positions equal to the csv's last row.
  const double T = results_["csv"]["duration"];
  EXPECT_EQ(j["last_time"][0].get<long>(), static_cast<long>(std::floor(T)));
  EXPECT_EQ(j["last_time"][1].get<long>(), std::llround(T * 1e9) % 1000000000);
  int cols = 0;
  const std::vector<double> table = csvTable(readFile(file("csv")), &cols);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(j["last_positions"][k].get<double>(), table[table.size() - cols + 1 + k]);
}

TEST_F(CliExport, Hdf5ReadByH5dumpAndOctave) {
  requireTool("h5dump");
  requireTool("octave-cli");
  int cols = 0;
  const std::vector<double> table = csvTable(readFile(file("csv")), &cols);
  const int rows = static_cast<int>(table.size()) / cols;
  const RunResult a = shell("h5dump -A '" + file("hdf5").string() + "'");
  ASSERT_EQ(a.code, 0) << a.out;
  const std::string crc = results_["hdf5"]["crc32"];
  EXPECT_NE(a.out.find("ATTRIBUTE \"crc32\""), std::string::npos);
  EXPECT_NE(a.out.find(std::to_string(std::stoul(crc, nullptr, 16))), std::string::npos) << "crc32 attribute as an integer";
  EXPECT_NE(a.out.find("DATASET \"positions\""), std::string::npos);
  EXPECT_NE(a.out.find("\"rad/s^2\""), std::string::npos);  // units attribute of accelerations
  EXPECT_NE(a.out.find("( " + std::to_string(rows) + ", 17 )"), std::string::npos) << "samples dataspace";
  const RunResult d = shell("h5dump -d /time -m %.17g '" + file("hdf5").string() + "'");
  ASSERT_EQ(d.code, 0) << d.out;
  char last[64];
  std::snprintf(last, sizeof last, "%.17g", table[table.size() - cols]);
  EXPECT_NE(d.out.find(last), std::string::npos) << "t = T at full precision";

  const RunResult o = shell("cd '" + kConsumers.string() + "' && octave-cli --no-gui --quiet load_hdf5.m '" + file("hdf5").string() + "'");
  ASSERT_EQ(o.code, 0) << o.out;
  EXPECT_NE(o.out.find("time " + std::to_string(rows) + " last " + last), std::string::npos) << o.out;
  char values[200];
  std::snprintf(values, sizeof values, "value %.17g %.17g %.17g", table[static_cast<std::size_t>(cols + 1)],
                table[table.size() - cols + 1], table.back());
  EXPECT_NE(o.out.find(values), std::string::npos) << o.out << "\nexpected " << values;
}

TEST_F(CliExport, CcsdsAemKeywordsAndQuaternions) {
  const std::string aem = readFile(file("ccsds-aem"));
  EXPECT_EQ(aem.rfind("CCSDS_AEM_VERS = 2.0\n", 0), 0u);
  for (const char* k : {"\nCREATION_DATE = ", "\nORIGINATOR = ", "\nOBJECT_NAME = ", "\nOBJECT_ID = ", "\nREF_FRAME_A = ",
                        "\nREF_FRAME_B = ", "\nTIME_SYSTEM = UTC\n", "\nSTART_TIME = 2026-12-17T12:00:00.000000000\n",
                        "\nSTOP_TIME = ", "\nATTITUDE_TYPE = QUATERNION/ANGVEL\n", "\nQUATERNION_TYPE = LAST\n",
                        "\nMETA_START\n", "\nMETA_STOP\n", "\nDATA_START\n", "\nDATA_STOP\n"}) {
    EXPECT_NE(aem.find(k), std::string::npos) << k;
  }
  const std::size_t d0 = aem.find("\nDATA_START\n") + 12, d1 = aem.find("\nDATA_STOP\n");
  ASSERT_LT(d0, d1);
  const std::string data = aem.substr(d0, d1 + 1 - d0);
  int cols = 0;
  const std::vector<double> table = csvTable(readFile(file("csv")), &cols);
  std::istringstream in(data);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string epoch;
    double q1, q2, q3, qc, wx, wy, wz;
    ASSERT_TRUE(f >> epoch >> q1 >> q2 >> q3 >> qc >> wx >> wy >> wz) << line;
    EXPECT_NEAR(q1 * q1 + q2 * q2 + q3 * q3 + qc * qc, 1.0, 1e-15);
    EXPECT_EQ(q1, 0.0);
    EXPECT_EQ(wx, 0.0);
    if (n == 1) {
      EXPECT_EQ(epoch, "2026-12-17T12:00:00.020000000");
    }
    // The csv row's base attitude psi_1 and its rate: q = (0, 0, sin(psi/2), cos(psi/2)), deg/s.
    const std::size_t row = static_cast<std::size_t>(n * cols);
    EXPECT_NEAR(2.0 * std::atan2(q3, qc), table[row + 15], 1e-14) << line;
    EXPECT_NEAR(wz, table[row + 16] * symdock::kRadToDeg, 1e-12) << line;
    ++n;
  }
  EXPECT_EQ(n, results_["csv"]["sample_count"]);
}

TEST_F(CliExport, VerifyAcceptsEveryFormatWithTheStableJson) {
  for (const std::string& f : kFormats) {
    const RunResult r = runSymdock("verify '" + file(f).string() + "' --json");
    ASSERT_EQ(r.code, 0) << f << "\n" << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["status"], "verified") << f;
    EXPECT_EQ(j["format"], f);
    EXPECT_EQ(j["schema"], "symdock.export");
    EXPECT_EQ(j["schema_version"], 1);
    EXPECT_EQ(j["crc32"], results_["csv"]["crc32"]);
    EXPECT_EQ(j["sample_count"], results_["csv"]["sample_count"]);
    EXPECT_EQ(j["limits_checked"], f != "ccsds-aem");
    EXPECT_TRUE(j["replay"].is_null());
  }
}

TEST_F(CliExport, FlippingOneDigitOrByteInEachFormatIsExit12) {
  for (const std::string& f : kFormats) {
    std::string bytes = readFile(file(f));
    std::size_t pos = std::string::npos;
    if (f == "hdf5") {
      // A byte of the samples data: the little-endian bytes of the csv's t = 0.02 s row, theta_1.
      int cols = 0;
      const std::vector<double> table = csvTable(readFile(file("csv")), &cols);
      const auto u = std::bit_cast<std::uint64_t>(table[static_cast<std::size_t>(cols + 1)]);
      std::string le(8, '\0');
      for (int i = 0; i < 8; ++i) le[static_cast<std::size_t>(i)] = static_cast<char>(u >> (8 * i));
      pos = bytes.find(le);
      ASSERT_NE(pos, std::string::npos);
      bytes[pos + 3] = static_cast<char>(bytes[pos + 3] ^ 0x01);
    } else {
      // A digit well inside the data (past the metadata): the middle of the file, then the next digit 1-8.
      pos = bytes.find_first_of("12345678", f == "ccsds-aem" ? bytes.find("\nDATA_START\n") + bytes.size() / 4 : bytes.size() / 2);
      ASSERT_NE(pos, std::string::npos);
      bytes[pos] = static_cast<char>(bytes[pos] + 1);
    }
    const fs::path p = base_ / ("flipped_" + kFiles.at(f));
    writeFile(p, bytes);
    const RunResult r = runSymdock("verify '" + p.string() + "'");
    EXPECT_EQ(r.code, 12) << f << "\n" << r.err;
    EXPECT_EQ(symdock::testing::lineCount(r.err.substr(r.err.find("symdock: error:"))), 1) << r.err;
    // hdf5: the value is in "samples" (CRC) and in its block dataset (checked against "samples").
    EXPECT_TRUE(r.err.find("CRC mismatch") != std::string::npos ||
                (f == "hdf5" && r.err.find("differs from samples") != std::string::npos))
        << f << "\n" << r.err;
  }
}

TEST_F(CliExport, LimitViolationsAreExit13NamingJointTimeAndLimit) {
  // export: the plan's problem with a tighter max_rate (and its hash updated): refused, nothing written.
  const fs::path dir = base_ / "tight";
  fs::copy(plan_, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  fs::remove(dir / "export.csv");
  std::string yaml = readFile(dir / "problem.yaml");
  yaml.replace(yaml.find("max_rate: 0.5"), 13, "max_rate: 0.2");
  writeFile(dir / "problem.yaml", yaml);
  json d = json::parse(readFile(dir / "plan_data.json"));
  d["problem"]["sha256"] = sha256(dir / "problem.yaml");
  writeFile(dir / "plan_data.json", d.dump());
  const RunResult e = runSymdock("export '" + dir.string() + "' --format csv");
  EXPECT_EQ(e.code, 13) << e.err;
  EXPECT_NE(e.err.find("joint_"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find(" at t = "), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("max_rate"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("limit 0.2 rad/s"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(dir / "export.csv"));

  // verify: a csv whose recorded acceleration limit is below the plan's (the CRC covers the table only).
  std::string csv = readFile(file("csv"));
  const std::string key = "\"acceleration\":0.2";
  ASSERT_NE(csv.find(key), std::string::npos);
  csv.replace(csv.find(key), key.size(), "\"acceleration\":0.1");
  writeFile(base_ / "tight.csv", csv);
  const RunResult v = runSymdock("verify '" + (base_ / "tight.csv").string() + "' --json");
  EXPECT_EQ(v.code, 13) << v.err;
  EXPECT_NE(v.err.find("max_accel"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("limit 0.1 rad/s^2"), std::string::npos) << v.err;
  EXPECT_EQ(json::parse(v.out)["exit_code"], 13);
}

TEST(CliExportTorque, TheOddFiveLinkPlanKeepsItsTorqueLimitAndATighterOneIsExit13) {
  // five_link_odd has max_torque 2 N m and a middle link: the planner keeps 10 % headroom.
  const fs::path base = symdock::testing::scratchDir("export", "torque");
  const RunResult p = runSymdock("plan problems/five_link_odd.yaml --out '" + (base / "plan").string() + "'");
  ASSERT_EQ(p.code, 0) << p.err;
  const RunResult e = runSymdock("export '" + (base / "plan").string() + "' --format json --json");
  ASSERT_EQ(e.code, 0) << e.err;
  const json j = json::parse(e.out);
  EXPECT_EQ(j["joint_count"], 4);
  EXPECT_EQ(j["columns"], 1 + 4 * 4 + 4);
  const double peak = j["peaks"]["torque"];
  EXPECT_GT(peak, 0.0);
  EXPECT_LE(peak, 0.9 * 2.0 * 1.02);  // the planner's rows: 90 % of the limit, 2 % tolerance at fine resolution
  const json x = json::parse(readFile(base / "plan" / "export.json"));
  double table_peak = 0.0;
  for (int k = 1; k <= 4; ++k) {
    for (const json& v : x["data"]["tau_" + std::to_string(k)]) table_peak = std::max(table_peak, std::abs(v.get<double>()));
  }
  // peaks.torque is the plan's, sampled as the collocation samples it (20 points per interval).
  EXPECT_LE(table_peak, 1.001 * peak);
  EXPECT_GT(table_peak, 0.9 * peak);
  // The problem with max_torque at 90 % of that peak: the export names the torque limit.
  const fs::path dir = base / "plan";
  std::string yaml = readFile(dir / "problem.yaml");
  const auto at = yaml.find("max_torque: ");
  ASSERT_NE(at, std::string::npos);
  const auto end = yaml.find_first_of(" \n#", at + 12);
  char limit[32];
  std::snprintf(limit, sizeof limit, "%.6g", 0.9 * table_peak);
  yaml.replace(at, end - at, std::string("max_torque: ") + limit);
  writeFile(dir / "problem.yaml", yaml);
  json d = json::parse(readFile(dir / "plan_data.json"));
  d["problem"]["sha256"] = sha256(dir / "problem.yaml");
  writeFile(dir / "plan_data.json", d.dump());
  const RunResult t = runSymdock("export '" + dir.string() + "' --format csv --out '" + (base / "t.csv").string() + "'");
  EXPECT_EQ(t.code, 13) << t.err;
  EXPECT_NE(t.err.find("torque |tau| (max_torque)"), std::string::npos) << t.err;
  EXPECT_NE(t.err.find(std::string("limit ") + limit + " N m"), std::string::npos) << t.err;
  EXPECT_FALSE(fs::exists(base / "t.csv"));
  fs::remove_all(base);
}

TEST_F(CliExport, Ros2EffortIsTheCsvTorqueColumns) {
  int cols = 0;
  const std::vector<double> table = csvTable(readFile(file("csv")), &cols);
  const json y = json::parse(runSymdock("verify '" + file("ros2").string() + "' --json").out);
  EXPECT_EQ(y["crc_checked"]["field"], "content_crc32");
  // ros2 effort of the second point = the csv's tau_1..3 of row 1 (the YAML text at %.17g).
  const std::string yaml = readFile(file("ros2"));
  const auto second = yaml.find("effort: [", yaml.find("effort: [") + 1);
  ASSERT_NE(second, std::string::npos);
  char expect[128];
  std::snprintf(expect, sizeof expect, "effort: [%.17g, %.17g, %.17g]", table[static_cast<std::size_t>(cols + 10)],
                table[static_cast<std::size_t>(cols + 11)], table[static_cast<std::size_t>(cols + 12)]);
  EXPECT_EQ(yaml.substr(second, std::strlen(expect)), expect);
}

TEST_F(CliExport, ReplayWithTheProblemReportsEndAErrorAndContactSpeed) {
  const RunResult r = runSymdock("verify '" + file("json").string() + "' --problem " + kTable1 + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  const json& rp = j["replay"];
  EXPECT_TRUE(rp["problem_sha256_match"]);
  EXPECT_EQ(rp["tracked"]["status"], "captured");
  EXPECT_LT(rp["tracked"]["final_error"].get<double>(), 0.005);
  EXPECT_GT(rp["tracked"]["normal_speed"].get<double>(), 0.0);
  EXPECT_LE(rp["tracked"]["normal_speed"].get<double>(), 0.03);
  // The validation flight of the plan itself: the same tracker on the same dynamics, so the contact
  // speed agrees closely (the replay flies the 50 Hz samples, not the knots).
  const json plan = json::parse(readFile(plan_ / "plan.json"));
  EXPECT_NEAR(rp["tracked"]["normal_speed"].get<double>(), plan["stages"]["validation"]["normal_speed"].get<double>(), 2e-4);
  // Open loop: no feedback, the asymmetry of the true chain shows as an end A error of millimetres.
  EXPECT_GT(rp["open_loop"]["final_error"].get<double>(), 1e-4);
  EXPECT_LT(rp["open_loop"]["final_error"].get<double>(), 0.05);
  EXPECT_NEAR(rp["open_loop"]["time"].get<double>(), results_["csv"]["duration"].get<double>(), 1e-9);

  // Another problem file: hash mismatch, exit 3.
  const RunResult m = runSymdock("verify '" + file("csv").string() + "' --problem problems/blocked_four_link.yaml");
  EXPECT_EQ(m.code, 3) << m.err;
  EXPECT_NE(m.err.find("SHA-256"), std::string::npos) << m.err;
}

TEST_F(CliExport, ATamperedTableWithARecomputedCrcFailsTheReplayWithExit14) {
  // Bend the middle joint by 0.05 rad all along (inside its limits) and re-sign the table: CRC and
  // limits pass, but the structure no longer reaches the target at T.
  const std::string csv = readFile(file("csv"));
  int cols = 0;
  std::vector<double> table = csvTable(csv, &cols);
  for (std::size_t i = 2; i < table.size(); i += static_cast<std::size_t>(cols)) table[i] += 0.05;  // theta_2
  const std::string out = resignedCsv(csv, table, cols);
  writeFile(base_ / "slow.csv", out);
  ASSERT_EQ(runSymdock("verify '" + (base_ / "slow.csv").string() + "'").code, 0);
  const RunResult r = runSymdock("verify '" + (base_ / "slow.csv").string() + "' --problem " + kTable1 + " --json");
  EXPECT_EQ(r.code, 14) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["status"], "replay_failed");
  EXPECT_GT(j["replay"]["tracked"]["error_at_T"].get<double>(), 0.005);
  EXPECT_NE(r.err.find("tracked replay"), std::string::npos) << r.err;
}

TEST_F(CliExport, ATimeOffTheFixedPeriodIsExit12EvenWithAValidCrc) {
  const std::string csv = readFile(file("csv"));
  int cols = 0;
  std::vector<double> table = csvTable(csv, &cols);
  table[static_cast<std::size_t>(10 * cols)] += 1e-6;  // t of sample 11
  writeFile(base_ / "late.csv", resignedCsv(csv, table, cols));
  const RunResult r = runSymdock("verify '" + (base_ / "late.csv").string() + "'");
  EXPECT_EQ(r.code, 12) << r.err;
  EXPECT_NE(r.err.find("sample 11 at t = 0.20000"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not the fixed period 0.02"), std::string::npos) << r.err;
}

TEST_F(CliExport, BadInputIsOneLineWithItsExitCode) {
  const RunResult rate = runSymdock("export '" + plan_.string() + "' --format csv --rate 0");
  EXPECT_EQ(rate.code, 2) << rate.err;
  EXPECT_EQ(symdock::testing::lineCount(rate.err), 1) << rate.err;
  EXPECT_EQ(runSymdock("export '" + plan_.string() + "' --format csv --rate 1001").code, 2);
  EXPECT_EQ(runSymdock("export '" + plan_.string() + "' --format xml").code, 2);
  EXPECT_EQ(runSymdock("export '" + plan_.string() + "' --format ccsds-aem --epoch 2026-13-01T00:00:00").code, 2);
  const RunResult nodir = runSymdock("export '" + (base_ / "nothing").string() + "' --format csv");
  EXPECT_EQ(nodir.code, 2) << nodir.err;
  EXPECT_EQ(symdock::testing::lineCount(nodir.err), 1) << nodir.err;
  // An unwritable --out: exit 4 before any work, nothing left.
  const RunResult out =
      runSymdock("export '" + plan_.string() + "' --format hdf5 --out '" + (base_ / "no" / "x.h5").string() + "'");
  EXPECT_EQ(out.code, 4) << out.err;
  EXPECT_FALSE(fs::exists(base_ / "no"));
  // A problem.yaml changed after planning: exit 3.
  const fs::path dir = base_ / "changed";
  fs::copy(plan_, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  writeFile(dir / "problem.yaml", readFile(dir / "problem.yaml") + "\n# edited\n");
  const RunResult ch = runSymdock("export '" + dir.string() + "' --format csv --json");
  EXPECT_EQ(ch.code, 3) << ch.err;
  EXPECT_EQ(json::parse(ch.out)["exit_code"], 3);
  // A newer schema version of the export (verify: exit 12) and of plan_data.json (export: exit 3).
  std::string csv = readFile(file("csv"));
  csv.replace(csv.find("# schema_version: 1\n"), 20, "# schema_version: 2\n");
  writeFile(base_ / "v2.csv", csv);
  const RunResult v2 = runSymdock("verify '" + (base_ / "v2.csv").string() + "'");
  EXPECT_EQ(v2.code, 12) << v2.err;
  EXPECT_NE(v2.err.find("schema_version 2 is not supported"), std::string::npos) << v2.err;
  json pd = json::parse(readFile(dir / "plan_data.json"));
  pd["version"] = 2;
  writeFile(dir / "plan_data.json", pd.dump());
  const RunResult pv = runSymdock("export '" + dir.string() + "' --format csv");
  EXPECT_EQ(pv.code, 3) << pv.err;
  EXPECT_NE(pv.err.find("plan_data.json: version: must be 1"), std::string::npos) << pv.err;
  // Not an export; a missing file.
  writeFile(base_ / "junk.txt", "hello\n");
  EXPECT_EQ(runSymdock("verify '" + (base_ / "junk.txt").string() + "'").code, 12);
  EXPECT_EQ(runSymdock("verify '" + (base_ / "missing.csv").string() + "'").code, 2);
  // --help of both commands.
  EXPECT_EQ(runSymdock("export --help").code, 0);
  const RunResult help = runSymdock("verify --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--problem"), std::string::npos);
}

TEST_F(CliExport, RateAndOutOptions) {
  const fs::path p = base_ / "ten.csv";
  const RunResult r = runSymdock("export '" + plan_.string() + "' --format csv --rate 10 --out '" + p.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  const double T = j["duration"];
  EXPECT_EQ(j["sample_count"], static_cast<int>(std::ceil(T * 10.0 - 1e-9)) + 1);
  EXPECT_EQ(j["file"], p.string());
  EXPECT_EQ(j["bytes"], fs::file_size(p));
  EXPECT_EQ(runSymdock("verify '" + p.string() + "'").code, 0);
}

// flight-c through the CLI: the folder, its --json, verify --out's tracker log (the plan's, row for
// row), and the exit codes: a flipped byte 12, --real with another format 2, a non-export --out 4.
TEST_F(CliExport, FlightCFolderVerifiesAndItsErrorsHaveTheirExitCodes) {
  const fs::path fc = base_ / "fc";
  const RunResult r = runSymdock("export '" + plan_.string() + "' --format flight-c --real float --out '" + fc.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["format"], "flight-c");
  EXPECT_EQ(j["real"], "float");
  EXPECT_EQ(j["crc32"], j["plan_crc"]["float"]["crc"]);
  EXPECT_EQ(j["files"].size(), 23u);  // 15 (ICD.md among them) and example/'s 8
  EXPECT_TRUE(fs::is_regular_file(fc / "sdf_plan_data.c"));
  const RunResult v = runSymdock("verify '" + fc.string() + "' --problem " + kTable1 + " --out '" + (base_ / "fcv").string() + "' --json");
  ASSERT_EQ(v.code, 0) << v.err;
  const json vj = json::parse(v.out);
  EXPECT_EQ(vj["format"], "flight-c");
  EXPECT_EQ(vj["replay"]["tracked"]["captured_at_T"], true);
  EXPECT_EQ(vj["tracker_log"], (base_ / "fcv" / "tracker_log.csv").string());
  EXPECT_EQ(readFile(base_ / "fcv" / "tracker_log.csv"), readFile(plan_ / "tracker_log.csv"));
  std::string c = readFile(fc / "sdf_plan_data.c");
  c[c.size() / 2] ^= 0x01;
  writeFile(fc / "sdf_plan_data.c", c);
  const RunResult bad = runSymdock("verify '" + fc.string() + "'");
  EXPECT_EQ(bad.code, 12) << bad.err;
  const auto at = bad.err.find("symdock: error: ");  // one error line after the progress lines
  ASSERT_NE(at, std::string::npos) << bad.err;
  EXPECT_EQ(symdock::testing::lineCount(bad.err.substr(at)), 1) << bad.err;
  EXPECT_NE(bad.err.find("sdf_plan_data.c", at), std::string::npos) << bad.err;
  EXPECT_EQ(runSymdock("export '" + plan_.string() + "' --format csv --real float --out '" + (base_ / "r.csv").string() + "'").code, 2);
  EXPECT_FALSE(fs::exists(base_ / "r.csv"));
  EXPECT_EQ(runSymdock("export '" + plan_.string() + "' --format flight-c --real half").code, 2);
  const RunResult out = runSymdock("export '" + plan_.string() + "' --format flight-c --out '" + plan_.string() + "'");
  EXPECT_EQ(out.code, 4) << out.err;  // the plan directory is not a flight-c folder: never replaced
  EXPECT_TRUE(fs::is_regular_file(plan_ / "plan_data.json"));
}

}  // namespace
