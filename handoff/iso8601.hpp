// symdock — UTC times as ISO 8601 text: the creation time of an export and the epoch of t = 0 (the
// ccsds-aem epochs, docs/file-formats.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace symdock {

/// The current UTC time as "YYYY-MM-DDTHH:MM:SS.mmmZ".
std::string utcNow();
/// Parses "YYYY-MM-DDTHH:MM:SS[.fff...][Z]" (UTC, years 1970-9999, any number of fraction digits of
/// which the first 9 count) into whole seconds since 1970-01-01T00:00:00 and nanoseconds. Nothing for
/// any other text, an impossible date (2026-02-31) or a time beyond 23:59:59.
std::optional<std::pair<std::int64_t, std::int64_t>> parseIso8601(const std::string& text);
/// Seconds + nanoseconds since 1970 as "YYYY-MM-DDTHH:MM:SS.fffffffff" (UTC, no zone suffix: CCSDS).
/// Nanoseconds beyond a second carry into the seconds.
std::string formatIso8601(std::int64_t seconds, std::int64_t nanoseconds);

}  // namespace symdock
