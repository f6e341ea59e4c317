// The flight-c export (handoff/export_format_flight.hpp) on Table 1 planned as `symdock plan` plans
// it: the folder's layout, the tracker sources byte for byte against flight/, the manifest's SHA-256,
// both builds' CRCs, --real float, verify's checks (every corruption is a CorruptError, exit 12), its
// flight of the folder's plan with the C tracker (the same log as the plan's validation), a replay
// that misses (exit 14), and the atomic folder (whole or not at all); the plan source written on its
// own (writeFlightPlanSource, handoff/flight_plan_source.hpp), both files or none.
#include "handoff_fixtures.hpp"

#include "handoff/export.hpp"
#include "handoff/export_format_flight.hpp"
#include "handoff/flight_icd.hpp"
#include "handoff/flight_plan_source.hpp"
#include "handoff/plan_directory.hpp"
#include "handoff/verify.hpp"

#include "dynamics/problem_setup.hpp"
#include "planner/flight_tracker.hpp"
#include "planner/plan.hpp"
#include "problems/errors.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>

using namespace symdock;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) { return readBytes(p, kExitUsage); }
void spit(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary | std::ios::trunc) << s; }

const fs::path kFlightDir = fs::path(SYMDOCK_PROBLEMS_DIR).parent_path() / "flight";

class HandoffFlightC : public fx::PlannedTable1 {
 protected:
  void SetUp() override {
    PlannedTable1::SetUp();
    if (HasFatalFailure()) return;
    savePlanDirectory(dir_ / "plan", problem_, bytes_, result_, planRunInfo(options_));
  }

  ExportReport exportFolder(std::optional<FlightReal> real = std::nullopt) {
    return exportPlan(dir_ / "plan", "flight-c", kDefaultExportRate, dir_ / "fc", "", {}, real);
  }
  /// Rewrites the manifest entry of `name` to the file's current bytes (a consistent forgery).
  void reseal(const std::string& name) {
    Json m = Json::parse(slurp(dir_ / "fc" / kFlightCMetadataFile));
    for (Json& f : m["files"]) {
      if (f["name"] == name) {
        const std::string b = slurp(dir_ / "fc" / name);
        f["bytes"] = b.size();
        f["sha256"] = sha256Hex(b);
      }
    }
    spit(dir_ / "fc" / kFlightCMetadataFile, m.dump(1) + "\n");
  }
  void expectCorrupt(const std::string& what, const std::string& needle) {
    try {
      (void)verifyExport(dir_ / "fc");
      ADD_FAILURE() << what << ": verified";
    } catch (const CorruptError& e) {
      EXPECT_EQ(e.code(), kExitCrc) << what;
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << what << ": " << e.what();
    }
  }
};

TEST_F(HandoffFlightC, FolderCarriesTheTrackerSourcesByteForByteAndTheManifest) {
  const ExportReport r = exportFolder();
  EXPECT_EQ(r.format, "flight-c");
  EXPECT_EQ(r.real, "double");
  EXPECT_EQ(r.knots, 31);
  const std::set<std::string> expected{"symdock_flight.h", "sdf_host_names.h", "sdf_internal.h", "sdf_tracker.c",
                                       "sdf_kinematics.c", "sdf_trajectory.c", "sdf_crc.c", "sdf_plan_data.h",
                                       "sdf_plan_data.c", "Makefile", "README.md", "ICD.md", "plan_data.json", "problem.yaml",
                                       "export_metadata.json"};
  // The example firmware (docs/flight.md §5.4) in the folder's example/.
  const std::set<std::string> example{"example/main.c", "example/board.h", "example/board_mps2.c",
                                      "example/startup_mps2.c", "example/mps2.ld", "example/plant.h",
                                      "example/plant_model.c", "example/plant_link.c"};
  std::set<std::string> found, listed = expected;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "fc")) {
    if (e.is_regular_file()) found.insert(fs::relative(e.path(), dir_ / "fc").string());
  }
  listed.insert(example.begin(), example.end());
  EXPECT_EQ(found, listed);
  EXPECT_EQ(std::set<std::string>(r.files.begin(), r.files.end()), listed);
  // Every file of flight/ the tracker and the example are built from, byte for byte (and the
  // embedded copy too).
  const auto sources = flightTrackerSources();
  EXPECT_EQ(sources.size(), 7u + example.size());
  for (const auto& [name, bytes] : sources) {
    EXPECT_EQ(slurp(dir_ / "fc" / name), slurp(kFlightDir / name)) << name;
    EXPECT_EQ(std::string(bytes), slurp(kFlightDir / name)) << name;
  }
  for (const fs::path& sub : {fs::path(), fs::path("example")}) {
    for (const auto& e : fs::directory_iterator(kFlightDir / sub)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".c" || ext == ".h" || ext == ".ld")) {
        EXPECT_TRUE(found.count((sub / e.path().filename()).string())) << e.path() << " not exported";
      }
    }
  }
  // The plan source: the contract's symbol, and exactly flightPlanSource of the recorded plan.
  const FlightPlanData data = makeFlightPlanData(problem_, result_.optimization->trajectory);
  const FlightPlanSource src = flightPlanSource(data);
  EXPECT_EQ(slurp(dir_ / "fc" / "sdf_plan_data.h"), src.header);
  EXPECT_EQ(slurp(dir_ / "fc" / "sdf_plan_data.c"), src.source);
  EXPECT_NE(src.header.find("extern const sdf_plan symdock_plan;"), std::string::npos);
  EXPECT_NE(src.source.find("const sdf_plan symdock_plan = {"), std::string::npos);
  EXPECT_EQ(slurp(dir_ / "fc" / "plan_data.json"), slurp(dir_ / "plan" / "plan_data.json"));
  EXPECT_EQ(slurp(dir_ / "fc" / "problem.yaml"), bytes_);
  // The manifest: size and SHA-256 of every other file; the CRCs of both builds.
  const Json m = Json::parse(slurp(dir_ / "fc" / kFlightCMetadataFile));
  EXPECT_EQ(m["schema"], "symdock.export");
  EXPECT_EQ(m["format"], "flight-c");
  EXPECT_EQ(m["real"], "double");
  EXPECT_EQ(m["files"].size(), listed.size() - 1);
  for (const Json& f : m["files"]) {
    const std::string b = slurp(dir_ / "fc" / f["name"].get<std::string>());
    EXPECT_EQ(f["sha256"], sha256Hex(b)) << f["name"];
    EXPECT_EQ(f["bytes"], b.size()) << f["name"];
  }
  for (const FlightReal real : {FlightReal::Double, FlightReal::Float}) {
    EXPECT_EQ(m["plan_crc"][toString(real)]["crc"], crcHex(flightPlanCrc(data, real)));
    EXPECT_EQ(m["plan_crc"][toString(real)]["header_crc"], crcHex(flightPlanHeaderCrc(data, real)));
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%08Xu", flightPlanCrc(data, real));
    EXPECT_NE(src.source.find(hex), std::string::npos);
  }
  EXPECT_EQ(m["crc32"], crcHex(flightPlanCrc(data, FlightReal::Double)));
  EXPECT_EQ(r.crc32, m["crc32"]);
  EXPECT_NE(slurp(dir_ / "fc" / "Makefile").find("REAL ?= double\n"), std::string::npos);
  EXPECT_EQ(slurp(dir_ / "fc" / "ICD.md"), flightIcdMarkdown());
  const Json j = exportReportJson(r);
  EXPECT_EQ(j["real"], "double");
  EXPECT_EQ(j["plan_crc"], m["plan_crc"]);
  EXPECT_EQ(j["files"].size(), listed.size());
}

// The folder's README for an integrator who has only the folder: every file it names is in the
// folder, it points to nothing outside it (no docs/), and the libm functions it lists are exactly
// those the library's sources call.
TEST_F(HandoffFlightC, TheReadmeNamesOnlyWhatTheFolderHasAndTheLibraryUses) {
  exportFolder();
  const fs::path fc = dir_ / "fc";
  const std::string readme = slurp(fc / "README.md");
  EXPECT_EQ(readme.find("docs/"), std::string::npos);
  EXPECT_EQ(readme.find("](http"), std::string::npos);
  // Every `name.ext` in backticks that looks like a file of the folder exists.
  const std::regex file_re(R"(`((?:example/)?[A-Za-z0-9_]+\.(?:c|h|md|json|yaml|ld))`)");
  int named = 0;
  for (auto it = std::sregex_iterator(readme.begin(), readme.end(), file_re); it != std::sregex_iterator(); ++it) {
    EXPECT_TRUE(fs::is_regular_file(fc / (*it)[1].str())) << (*it)[1].str() << " named by the README, not in the folder";
    ++named;
  }
  EXPECT_GE(named, 6);
  // libm: the functions the sources call (directly or through the SDF_ macros of sdf_internal.h).
  std::string library;
  for (const char* f : {"sdf_internal.h", "sdf_tracker.c", "sdf_kinematics.c", "sdf_trajectory.c", "sdf_crc.c"}) {
    library += slurp(fc / f);
  }
  std::set<std::string> used;
  for (const std::string fn : {"sqrt", "sin", "cos", "fabs", "atan2", "atan", "asin", "acos", "tan", "exp", "log",
                               "pow", "hypot", "floor", "ceil", "fmod", "round", "trunc"}) {
    const std::regex call_re("\\b" + fn + "f?\\b");
    if (std::regex_search(library, call_re)) used.insert(fn);
  }
  EXPECT_EQ(used, (std::set<std::string>{"sqrt", "sin", "cos", "fabs"}));
  EXPECT_NE(readme.find("libm's sqrt, sin, cos and fabs only"), std::string::npos);
  EXPECT_EQ(readme.find("atan2"), std::string::npos);
}

TEST_F(HandoffFlightC, RealFloatSelectsTheFloatBuildAndKeepsBothCrcPairs) {
  const ExportReport r = exportFolder(FlightReal::Float);
  const FlightPlanData data = makeFlightPlanData(problem_, result_.optimization->trajectory);
  EXPECT_EQ(r.real, "float");
  EXPECT_EQ(r.crc32, crcHex(flightPlanCrc(data, FlightReal::Float)));
  const std::string mk = slurp(dir_ / "fc" / "Makefile");
  EXPECT_NE(mk.find("REAL ?= float\n"), std::string::npos);
  for (const char* flag : {"-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb",
                           "-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb -DSDF_REAL=float",
                           "-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wdouble-promotion -Werror"}) {
    EXPECT_NE(mk.find(flag), std::string::npos) << flag;
  }
  EXPECT_EQ(slurp(dir_ / "fc" / "sdf_plan_data.c"), flightPlanSource(data).source);  // one source for both builds
  const VerifyReport v = verifyExport(dir_ / "fc");
  EXPECT_EQ(v.crc_value, crcHex(flightPlanCrc(data, FlightReal::Float)));
  EXPECT_EQ(v.metadata["real"], "float");
}

TEST_F(HandoffFlightC, VerifyFliesTheFoldersPlanWithTheCTrackerAsThePlanWasValidated) {
  exportFolder();
  const VerifyReport v = verifyExport(dir_ / "fc", fs::path(fx::table1Path()), {}, dir_ / "verify");
  EXPECT_EQ(v.exitCode(), kExitSuccess) << v.replay_message;
  EXPECT_EQ(v.format, "flight-c");
  EXPECT_EQ(v.sample_count, 31);
  EXPECT_DOUBLE_EQ(v.duration, result_.optimization->trajectory.duration());
  EXPECT_TRUE(v.limits_checked);
  ASSERT_TRUE(v.replay && v.replay->tracked);
  const TrackedReplay& tr = *v.replay->tracked;
  EXPECT_TRUE(tr.captured_at_T);
  EXPECT_TRUE(tr.inside_window);
  EXPECT_LT(tr.contact.final_error, problem_.control.capture_tolerance);
  // The flight is the plan's validation flight: the same tracker log, row for row, digit for digit.
  ASSERT_TRUE(v.tracker_log);
  EXPECT_EQ(slurp(*v.tracker_log), slurp(dir_ / "plan" / kPlanTrackerLogFile));
  EXPECT_DOUBLE_EQ(tr.contact.final_error, result_.validation->final_error);
  const Json j = verifyReportJson(v);
  EXPECT_EQ(fx::keys(j), (std::vector<std::string>{"status", "file", "format", "schema", "schema_version", "problem",
                                                   "crc32", "crc_checked", "sample_count", "sample_period", "duration",
                                                   "limits_checked", "replay", "tracker_log", "pil"}));
  EXPECT_EQ(j["status"], "verified");
  EXPECT_TRUE(j["pil"].is_null());
  EXPECT_EQ(j["replay"]["tracked"]["status"], "captured");
  // Without a problem: the checks of the folder only; --out needs --problem.
  EXPECT_EQ(verifyExport(dir_ / "fc").exitCode(), kExitSuccess);
  EXPECT_THROW((void)verifyExport(dir_ / "fc", std::nullopt, {}, dir_ / "v2"), UsageError);
  // Another problem's file is a problem error (exit 3).
  try {
    (void)verifyExport(dir_ / "fc", fs::path(SYMDOCK_PROBLEMS_DIR) / "blocked_four_link.yaml");
    ADD_FAILURE() << "verified against another problem";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), kExitProblem);
  }
}

TEST_F(HandoffFlightC, EveryCorruptionIsACorruptErrorNamingTheFile) {
  exportFolder();
  const fs::path fc = dir_ / "fc";
  auto restore = [&] {
    fs::remove_all(fc);
    exportFolder();
    ASSERT_EQ(verifyExport(fc).exitCode(), kExitSuccess);
  };
  // A flipped byte in any file: the manifest's SHA-256.
  for (const char* name : {"sdf_plan_data.c", "sdf_tracker.c", "Makefile", "plan_data.json", "problem.yaml"}) {
    std::string b = slurp(fc / name);
    b[b.size() / 2] ^= 0x01;
    spit(fc / name, b);
    expectCorrupt(name, name);
    restore();
  }
  // A missing file.
  fs::remove(fc / "sdf_crc.c");
  expectCorrupt("missing", "sdf_crc.c: missing");
  restore();
  // Forgeries that re-seal the manifest: a changed tracker, a plan source that is not the recorded
  // plan's (one knot value, with its CRC line untouched), the recorded plan changed under it.
  {
    std::string b = slurp(fc / "sdf_tracker.c");
    b += "\n";
    spit(fc / "sdf_tracker.c", b);
    reseal("sdf_tracker.c");
    expectCorrupt("tracker", "not the tracker source");
    restore();
  }
  {
    std::string b = slurp(fc / "ICD.md");
    b.replace(b.find("| `theta` |"), 11, "| `thetas` |");
    spit(fc / "ICD.md", b);
    reseal("ICD.md");
    expectCorrupt("ICD", "ICD.md: not the interface control document generated from symdock_flight.h");
    restore();
  }
  {
    std::string b = slurp(fc / "sdf_plan_data.c");
    const auto p = b.find("sdf_pd_knot_q[");
    const auto d = b.find_first_of("123456789", b.find("SDF_PD_R(", p) + 9);
    b[d] = b[d] == '9' ? '8' : static_cast<char>(b[d] + 1);
    spit(fc / "sdf_plan_data.c", b);
    reseal("sdf_plan_data.c");
    expectCorrupt("plan source", "not the plan source regenerated");
    restore();
  }
  {
    Json m = Json::parse(slurp(fc / kFlightCMetadataFile));
    m["plan_crc"]["float"]["crc"] = "0x00000000";
    spit(fc / kFlightCMetadataFile, m.dump());
    expectCorrupt("plan_crc", "plan_crc");
    restore();
  }
  {
    Json m = Json::parse(slurp(fc / kFlightCMetadataFile));
    m["schema_version"] = 2;
    spit(fc / kFlightCMetadataFile, m.dump());
    expectCorrupt("version", "schema_version 2");
    restore();
  }
  {
    Json m = Json::parse(slurp(fc / kFlightCMetadataFile));
    m["files"].erase(0);
    spit(fc / kFlightCMetadataFile, m.dump());
    expectCorrupt("unlisted", "is not listed");
    restore();
  }
  spit(fc / kFlightCMetadataFile, "{not json");
  expectCorrupt("json", "not JSON");
  restore();
  // Build products beside the files (make writes build/) are not the export's: still verified.
  fs::create_directories(fc / "build");
  spit(fc / "build" / "x.o", "object");
  EXPECT_EQ(verifyExport(fc).exitCode(), kExitSuccess);
}

TEST_F(HandoffFlightC, APlanThatMissesTheTargetIsAReplayFailure) {
  // A rest-to-rest plan that does not end at the target: the folder checks pass, the flight misses.
  fs::create_directories(dir_ / "smooth");
  fx::writePlanData(dir_ / "smooth", fx::smoothPlan(problem_, bytes_, 3.3), bytes_);
  (void)exportPlan(dir_ / "smooth", "flight-c", kDefaultExportRate, dir_ / "fc");
  const VerifyReport v = verifyExport(dir_ / "fc", fs::path(fx::table1Path()), {}, dir_ / "verify");
  EXPECT_TRUE(v.replay_failed);
  EXPECT_EQ(v.exitCode(), kExitReplay);
  EXPECT_FALSE(v.replay->tracked->captured_at_T);
  EXPECT_EQ(verifyReportJson(v)["status"], "replay_failed");
  EXPECT_TRUE(v.tracker_log && fs::is_regular_file(*v.tracker_log));  // the log of the failed flight, for diagnosis
}

TEST_F(HandoffFlightC, TheFolderAppearsWholeOrNotAtAll) {
  // --real belongs to flight-c; a non-export folder is never replaced; nothing is left behind.
  EXPECT_THROW((void)exportPlan(dir_ / "plan", "csv", 50.0, std::nullopt, "", {}, FlightReal::Float), UsageError);
  fs::create_directories(dir_ / "mine");
  spit(dir_ / "mine" / "notes.txt", "keep");
  EXPECT_THROW((void)exportPlan(dir_ / "plan", "flight-c", 50.0, dir_ / "mine"), OutputError);
  EXPECT_EQ(slurp(dir_ / "mine" / "notes.txt"), "keep");
  EXPECT_THROW((void)exportPlan(dir_ / "plan", "flight-c", 50.0, dir_ / "no" / "fc"), OutputError);
  EXPECT_FALSE(fs::exists(dir_ / "no"));
  // The default folder, then a re-export over it (float) replaces it whole.
  const ExportReport d = exportPlan(dir_ / "plan", "flight-c");
  EXPECT_EQ(d.file, dir_ / "plan" / "flight-c");
  spit(d.file / "stale.txt", "old");
  (void)exportPlan(dir_ / "plan", "flight-c", 50.0, std::nullopt, "", {}, FlightReal::Float);
  EXPECT_FALSE(fs::exists(d.file / "stale.txt"));
  EXPECT_EQ(Json::parse(slurp(d.file / kFlightCMetadataFile))["real"], "float");
  for (const auto& e : fs::directory_iterator(dir_ / "plan")) {
    EXPECT_EQ(e.path().filename().string().rfind(".flight-c", 0), std::string::npos) << e.path();  // no temporaries
  }
}

// writeFlightPlanSource: both files, flightPlanSource's bytes; a directory that cannot be written
// is an OutputError (exit 4) naming the path, with neither file left behind.
TEST_F(HandoffFlightC, ThePlanSourceIsWrittenAsBothFilesOrNeither) {
  const FlightPlanData data = makeFlightPlanData(problem_, result_.optimization->trajectory);
  const FlightPlanSource src = flightPlanSource(data);
  writeFlightPlanSource(data, (dir_ / "src").string());
  EXPECT_EQ(slurp(dir_ / "src" / kFlightPlanHeaderFile), src.header);
  EXPECT_EQ(slurp(dir_ / "src" / kFlightPlanSourceFile), src.source);
  try {
    writeFlightPlanSource(data, (dir_ / "no" / "src").string());
    ADD_FAILURE() << "wrote into a missing parent";
  } catch (const OutputError& e) {
    EXPECT_EQ(e.code(), kExitOutput);
    EXPECT_NE(std::string(e.what()).find((dir_ / "no").string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "no"));
  // sdf_plan_data.c is a directory there: refused before either file is written.
  fs::create_directories(dir_ / "busy" / kFlightPlanSourceFile);
  EXPECT_THROW(writeFlightPlanSource(data, (dir_ / "busy").string()), OutputError);
  EXPECT_FALSE(fs::exists(dir_ / "busy" / kFlightPlanHeaderFile));
}

}  // namespace
