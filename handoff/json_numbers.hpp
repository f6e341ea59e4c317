// symdock — the numbers of symdock's JSON reports: rounded to significant digits so that the
// reports are stable and readable (the plan data file, which keeps full precision, does not use them).
#pragma once

#include "kinematics/types.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace symdock {

/// The JSON type of every report: object keys keep their insertion order (the field order is part
/// of each report's contract).
using Json = nlohmann::ordered_json;

/// `v` rounded to `digits` significant digits; 0, NaN and infinities unchanged.
double roundSig(double v, int digits = 10);
/// roundSig(v), or null when v is not finite.
Json numOrNull(double v);
/// A vector as a JSON array of roundSig(scale * v_i).
Json vecJson(const VecX& v, double scale = 1.0);
/// A planar point as [roundSig(x), roundSig(y)].
Json pointJson(const Vec2& p);
/// `text` as a JSON string that can always be dumped: printable() (problems/errors.hpp) of it, so a
/// file name or a field read from a file with bytes that are not UTF-8 is escaped, not a dump error.
Json textJson(std::string_view text);

}  // namespace symdock
