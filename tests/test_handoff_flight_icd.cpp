// The interface control document (handoff/flight_icd.hpp, docs/flight.md §2.8) read from the real
// symdock_flight.h: its statuses and modes are the compiled enumerators, and its fields, laid out
// with C's natural alignment, give the compiled sizeof of every struct (a member missing from the
// ICD, or one with another type or extent, changes a size). Malformed annotations are refused with
// the struct and member named.
#include "handoff/flight_icd.hpp"

#include <symdock_flight.h>

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <string>

using namespace symdock;

namespace {

struct Layout {
  std::size_t size = 0, align = 1;
};

/// The extent of an array: a number, or one of the header's maxima.
std::size_t extent(const std::string& e) {
  if (e.empty()) return 1;
  if (e == "SDF_MAX_JOINTS") return SDF_MAX_JOINTS;
  if (e == "SDF_MAX_FULL_JOINTS") return SDF_MAX_FULL_JOINTS;
  return std::stoul(e);
}

/// Every struct's size and alignment from its ICD fields in order (natural alignment, the host ABI).
std::map<std::string, Layout> layouts(const FlightIcd& icd) {
  std::map<std::string, Layout> known{{"int32_t", {4, 4}},  {"uint32_t", {4, 4}},
                                      {"sdf_real", {sizeof(sdf_real), alignof(sdf_real)}},
                                      {"sdf_time", {8, alignof(double)}}};
  for (const IcdStruct& s : icd.structs) {
    Layout l;
    for (const IcdField& f : s.fields) {
      const Layout m = f.type.back() == '*' ? Layout{sizeof(void*), alignof(void*)} : known.at(f.type);
      l.size = (l.size + m.align - 1) / m.align * m.align + m.size * extent(f.extent);
      l.align = std::max(l.align, m.align);
    }
    l.size = (l.size + l.align - 1) / l.align * l.align;
    known[s.name] = l;
  }
  return known;
}

}  // namespace

TEST(FlightIcd, StatusesAndModesAreTheCompiledEnumerators) {
  const FlightIcd icd = flightIcd();
  const std::map<std::string, int> statuses{
      {"SDF_OK", SDF_OK}, {"SDF_ERR_NULL", SDF_ERR_NULL}, {"SDF_ERR_NOT_INITIALISED", SDF_ERR_NOT_INITIALISED},
      {"SDF_ERR_SCHEMA", SDF_ERR_SCHEMA}, {"SDF_ERR_SIZE", SDF_ERR_SIZE}, {"SDF_ERR_HEADER_CRC", SDF_ERR_HEADER_CRC},
      {"SDF_ERR_CRC", SDF_ERR_CRC}, {"SDF_ERR_PLAN_VALUE", SDF_ERR_PLAN_VALUE}, {"SDF_ERR_TIME_INVALID", SDF_ERR_TIME_INVALID},
      {"SDF_ERR_TIME_BACKWARDS", SDF_ERR_TIME_BACKWARDS}, {"SDF_ERR_TIME_JUMP", SDF_ERR_TIME_JUMP},
      {"SDF_ERR_ENCODER", SDF_ERR_ENCODER}, {"SDF_WARN_VISION_DROPOUT", SDF_WARN_VISION_DROPOUT},
      {"SDF_ERR_VISION_LOST", SDF_ERR_VISION_LOST}, {"SDF_ERR_SINGULAR", SDF_ERR_SINGULAR},
      {"SDF_ERR_TIMEOUT", SDF_ERR_TIMEOUT}, {"SDF_ERR_NUMERIC", SDF_ERR_NUMERIC}, {"SDF_ERR_SAFE_HOLD", SDF_ERR_SAFE_HOLD},
      {"SDF_ERR_NO_SAMPLE", SDF_ERR_NO_SAMPLE}, {"SDF_ERR_TIME_RANGE", SDF_ERR_TIME_RANGE}, {"SDF_ERR_ABI", SDF_ERR_ABI}};
  ASSERT_EQ(icd.statuses.size(), statuses.size());
  for (std::size_t i = 0; i < icd.statuses.size(); ++i) {
    EXPECT_EQ(std::stoi(icd.statuses[i].value), static_cast<int>(i));
    EXPECT_EQ(statuses.at(icd.statuses[i].name), static_cast<int>(i)) << icd.statuses[i].name;
    EXPECT_FALSE(icd.statuses[i].meaning.empty()) << icd.statuses[i].name;
  }
  const std::map<std::string, int> modes{{"SDF_MODE_TRACK", SDF_MODE_TRACK}, {"SDF_MODE_TERMINAL", SDF_MODE_TERMINAL},
                                         {"SDF_MODE_FEEDBACK", SDF_MODE_FEEDBACK}, {"SDF_MODE_CAPTURED", SDF_MODE_CAPTURED},
                                         {"SDF_MODE_SAFE_HOLD", SDF_MODE_SAFE_HOLD}};
  ASSERT_EQ(icd.modes.size(), modes.size());
  for (const IcdConstant& m : icd.modes) EXPECT_EQ(modes.at(m.name), std::stoi(m.value)) << m.name;
}

TEST(FlightIcd, TheFieldsLaidOutGiveEveryCompiledStructSize) {
  const FlightIcd icd = flightIcd();
  const auto l = layouts(icd);
  const std::map<std::string, std::size_t> compiled{
      {"sdf_model", sizeof(sdf_model)},   {"sdf_gains", sizeof(sdf_gains)},   {"sdf_limits", sizeof(sdf_limits)},
      {"sdf_timing", sizeof(sdf_timing)}, {"sdf_trajectory", sizeof(sdf_trajectory)},
      {"sdf_target", sizeof(sdf_target)}, {"sdf_plan", sizeof(sdf_plan)},   {"sdf_input", sizeof(sdf_input)},
      {"sdf_output", sizeof(sdf_output)}, {"sdf_hold", sizeof(sdf_hold)},   {"sdf_tracker", sizeof(sdf_tracker)}};
  ASSERT_EQ(icd.structs.size(), compiled.size());
  for (const IcdStruct& s : icd.structs) {
    EXPECT_EQ(l.at(s.name).size, compiled.at(s.name)) << s.name;
    for (const IcdField& f : s.fields) {
      EXPECT_FALSE(f.unit.empty() || f.frame.empty() || f.range.empty() || f.statuses.empty() || f.description.empty())
          << s.name << "." << f.name;
    }
  }
  // The sections an integrator needs besides the fields.
  std::map<std::string, bool> titles;
  for (const IcdSection& s : icd.sections) titles[s.title] = !s.lines.empty();
  EXPECT_TRUE(titles["Frames"] && titles["Knot-to-encoder map"] && titles["Camera vector"]);
  EXPECT_EQ(icd.functions.size(), 11u);
}

TEST(FlightIcd, TheMarkdownHasARowPerFieldAndEscapesBars) {
  const FlightIcd icd = flightIcd();
  const std::string md = renderFlightIcd(icd);
  EXPECT_EQ(md, flightIcdMarkdown());
  for (const IcdStruct& s : icd.structs) {
    EXPECT_NE(md.find("### `" + s.name + "`"), std::string::npos) << s.name;
    for (const IcdField& f : s.fields) EXPECT_NE(md.find("| `" + f.name + "` |"), std::string::npos) << f.name;
  }
  EXPECT_NE(md.find("\\|rate_j\\| limit"), std::string::npos);
  EXPECT_NE(md.find("| 20 | `SDF_ERR_ABI` |"), std::string::npos);
}

TEST(FlightIcd, AMemberWithoutItsFiveFieldsIsRefusedByName) {
  const std::string head = "typedef enum sdf_status {\n  SDF_OK = 0\n} sdf_status;\ntypedef enum sdf_mode {\n  SDF_MODE_TRACK = 1\n} sdf_mode;\n";
  auto refused = [&](const std::string& body, const std::string& want) {
    try {
      parseFlightIcd(head + "typedef struct sdf_x {\n" + body + "} sdf_x;\n");
      ADD_FAILURE() << "accepted: " << body;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  };
  refused("  int32_t a; /*: - | - | 0 | - | a */\n  int32_t b; /* plain comment */\n", "sdf_x: member 'int32_t b' has no ICD comment");
  refused("  int32_t a;\n", "sdf_x: member 'int32_t a' has no ICD comment");
  refused("  int32_t a; /*: s | - | 0 */\n", "sdf_x.a: its comment has 3 of the five fields");
  refused("  int32_t a, b; /*: - | - | 0 | - | a */\n", "is not one member declaration");
  refused("  /*: - | - | 0 | - | a */\n", "an ICD comment without a member");
  EXPECT_NO_THROW(parseFlightIcd(head + "typedef struct sdf_x {\n  int32_t a; /*: - | - | 0 | - | a |b| */\n} sdf_x;\n"));
  EXPECT_THROW(parseFlightIcd("typedef enum sdf_status {\n  SDF_OK,\n} sdf_status;\n"), std::invalid_argument);
}
