// symdock — the flight tracker's interface control document (docs/flight.md §2.8), generated from
// symdock_flight.h: the typed rows read from the header's annotated comments, and ICD.md, their
// Markdown rendering, which every flight-c folder carries.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace symdock {

/// One member of an interface struct, from its `/*: unit | frame | range | statuses | description */`.
struct IcdField {
  std::string type;         ///< the C type, e.g. "const sdf_real *"
  std::string name;         ///< the member's name
  std::string extent;       ///< its array extent, e.g. "SDF_MAX_FULL_JOINTS" ("" for a scalar)
  std::string unit, frame, range, statuses, description;
};

struct IcdStruct {
  std::string name;     ///< e.g. "sdf_input"
  std::string summary;  ///< the comment above the typedef ("" if none)
  std::vector<IcdField> fields;
};

/// One enumerator of sdf_status or sdf_mode, or one object-like constant macro.
struct IcdConstant {
  std::string name, value, meaning;
};

struct IcdSection {
  std::string title;
  std::vector<std::string> lines;  ///< the block's lines without the comment's leading " * "
};

struct FlightIcd {
  std::vector<IcdSection> sections;     ///< the `/*# Title` blocks, in order
  std::vector<IcdConstant> constants;   ///< the header's object-like SDF_ macros
  std::vector<IcdConstant> statuses;    ///< sdf_status
  std::vector<IcdConstant> modes;       ///< sdf_mode
  std::vector<IcdStruct> structs;       ///< every typedef struct, in order
  std::vector<std::string> functions;   ///< the prototypes, one line each
};

/// Reads the ICD from the text of symdock_flight.h. Throws std::invalid_argument naming the struct
/// and member of a member without its five-field comment, or an enumerator without a value.
FlightIcd parseFlightIcd(std::string_view header);

/// ICD.md: the sections, the constants, statuses and modes, every struct's fields (type, extent,
/// unit, frame, range, statuses, description) and the prototypes.
std::string renderFlightIcd(const FlightIcd& icd);

/// parseFlightIcd of the symdock_flight.h this symdock carries (the one every export ships).
FlightIcd flightIcd();

/// renderFlightIcd(flightIcd()): the ICD.md an export carries.
std::string flightIcdMarkdown();

}  // namespace symdock
