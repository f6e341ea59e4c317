// symdock — the flight tracker's sources as this symdock carries them (embedded from flight/ at
// build time by cmake/embed_files.cmake). Internal to handoff/: use flightTrackerSources().
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace symdock::export_detail {

struct EmbeddedFile {
  std::string name;        ///< the file's name in flight/
  std::string_view bytes;  ///< its bytes
};

/// symdock_flight.h, sdf_host_names.h, sdf_internal.h, sdf_tracker.c, sdf_kinematics.c,
/// sdf_trajectory.c, sdf_crc.c (the generated flight_sources_embedded.cpp).
const std::vector<EmbeddedFile>& flightSourceFiles();

}  // namespace symdock::export_detail
