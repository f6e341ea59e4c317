#include "handoff/flight_icd.hpp"

#include "handoff/export_format_flight_detail.hpp"

#include <fmt/format.h>

#include <regex>
#include <stdexcept>

namespace symdock {

namespace {

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(b, e - b + 1));
}

/// Runs of white space (newlines included) as one space, trimmed.
std::string collapse(std::string_view s) {
  std::string out;
  bool space = false;
  for (const char c : s) {
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      space = !out.empty();
    } else {
      if (space) out += ' ';
      space = false;
      out += c;
    }
  }
  return out;
}

/// The lines of a comment's text: each without its leading white space and "* " (or "*").
std::vector<std::string> commentLines(std::string_view text) {
  std::vector<std::string> lines;
  std::size_t at = 0;
  while (at <= text.size()) {
    const auto nl = text.find('\n', at);
    std::string_view line = text.substr(at, nl == std::string_view::npos ? std::string_view::npos : nl - at);
    const auto b = line.find_first_not_of(" \t");
    line = b == std::string_view::npos ? std::string_view() : line.substr(b);
    if (line.substr(0, 2) == "* ") {
      line.remove_prefix(2);
    } else if (line.substr(0, 1) == "*") {
      line.remove_prefix(1);
    }
    while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.remove_suffix(1);
    lines.emplace_back(line);
    if (nl == std::string_view::npos) break;
    at = nl + 1;
  }
  return lines;
}

std::vector<IcdSection> sections(std::string_view h) {
  std::vector<IcdSection> v;
  for (auto at = h.find("/*#"); at != std::string_view::npos; at = h.find("/*#", at + 3)) {
    const auto end = h.find("*/", at);
    if (end == std::string_view::npos) throw std::invalid_argument("symdock_flight.h: an ICD section's comment is not closed");
    std::vector<std::string> lines = commentLines(h.substr(at + 3, end - at - 3));
    IcdSection s;
    s.title = trim(lines.front());
    s.lines.assign(lines.begin() + 1, lines.end());
    while (!s.lines.empty() && s.lines.back().empty()) s.lines.pop_back();
    v.push_back(std::move(s));
  }
  return v;
}

std::vector<IcdConstant> constants(const std::string& h) {
  static const std::regex re(R"(^#define (SDF_[A-Z0-9_]+)[ \t]+(.+?)[ \t]*(?:/\*[ \t]*(.*?)[ \t]*\*/)?[ \t]*$)",
                             std::regex::multiline);
  std::vector<IcdConstant> v;
  for (auto it = std::sregex_iterator(h.begin(), h.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1];
    const std::string value = (*it)[2];
    if (name.rfind("SDF_REAL_IS", 0) == 0 || name.rfind("SDF_HOST", 0) == 0 || value.find("##") != std::string::npos) continue;
    v.push_back({name, value, (*it)[3]});
  }
  return v;
}

std::string_view body(std::string_view h, const std::string& open, const std::string& close, const std::string& what) {
  const auto b = h.find(open);
  if (b == std::string_view::npos) throw std::invalid_argument(fmt::format("symdock_flight.h: no {}", what));
  const auto e = h.find(close, b);
  if (e == std::string_view::npos) throw std::invalid_argument(fmt::format("symdock_flight.h: {} is not closed", what));
  return h.substr(b + open.size(), e - b - open.size());
}

std::vector<IcdConstant> enumerators(std::string_view h, const std::string& name) {
  static const std::regex re(R"(^\s*(SDF_\w+)\s*=\s*(-?[0-9]+)\s*,?\s*(?:/\*\s*(.*?)\s*\*/)?\s*$)");
  std::vector<IcdConstant> v;
  const std::string_view b = body(h, fmt::format("typedef enum {} {{", name), fmt::format("}} {};", name), "enum " + name);
  for (const std::string& line : commentLines(b)) {
    if (trim(line).empty()) continue;
    std::smatch m;
    if (!std::regex_match(line, m, re)) {
      throw std::invalid_argument(fmt::format("symdock_flight.h: enum {}: '{}' is not NAME = value, /* meaning */", name, trim(line)));
    }
    v.push_back({m[1], m[2], m[3]});
  }
  return v;
}

IcdField field(const std::string& st, const std::string& decl, std::string_view note) {
  static const std::regex re(R"(^(.*?[ \*])(\w+)(?: ?\[([^\]]+)\])?$)");
  std::smatch m;
  const std::string d = collapse(decl);
  if (!std::regex_match(d, m, re) || d.find(',') != std::string::npos) {
    throw std::invalid_argument(fmt::format("symdock_flight.h: {}: '{}' is not one member declaration", st, d));
  }
  IcdField f;
  f.type = trim(m[1].str());
  f.name = m[2];
  f.extent = m[3];
  std::string text = collapse(note);
  std::vector<std::string> parts;
  for (int i = 0; i < 4; ++i) {
    const auto bar = text.find('|');
    if (bar == std::string::npos) {
      throw std::invalid_argument(fmt::format("symdock_flight.h: {}.{}: its comment has {} of the five fields "
                                              "(unit | frame | range | statuses | description)", st, f.name, i + 1));
    }
    parts.push_back(trim(text.substr(0, bar)));
    text = text.substr(bar + 1);
  }
  parts.push_back(trim(text));
  f.unit = parts[0];
  f.frame = parts[1];
  f.range = parts[2];
  f.statuses = parts[3];
  f.description = parts[4];
  return f;
}

/// The members of one struct body: each declaration followed on its line by its /*: ... */.
std::vector<IcdField> members(const std::string& st, std::string_view b) {
  std::vector<IcdField> v;
  std::size_t at = 0;
  while (true) {
    at = b.find_first_not_of(" \t\r\n", at);
    if (at == std::string_view::npos) break;
    if (b.substr(at, 2) == "/*") {
      const auto end = b.find("*/", at);
      if (b.substr(at, 3) == "/*:") {
        throw std::invalid_argument(fmt::format("symdock_flight.h: {}: an ICD comment without a member before it", st));
      }
      at = end + 2;
      continue;
    }
    const auto semi = b.find(';', at);
    if (semi == std::string_view::npos) throw std::invalid_argument(fmt::format("symdock_flight.h: {}: a member without ';'", st));
    const std::string decl(b.substr(at, semi - at));
    std::size_t c = semi + 1;
    while (c < b.size() && (b[c] == ' ' || b[c] == '\t')) ++c;
    if (b.substr(c, 3) != "/*:") {
      throw std::invalid_argument(fmt::format("symdock_flight.h: {}: member '{}' has no ICD comment (/*: unit | frame | range | "
                                              "statuses | description */) after it", st, collapse(decl)));
    }
    const auto end = b.find("*/", c);
    v.push_back(field(st, decl, b.substr(c + 3, end - c - 3)));
    at = end + 2;
  }
  return v;
}

std::vector<IcdStruct> structs(std::string_view h) {
  static const std::string open = "typedef struct ";
  std::vector<IcdStruct> v;
  for (auto at = h.find(open); at != std::string_view::npos; at = h.find(open, at + open.size())) {
    const auto brace = h.find(" {", at);
    IcdStruct s;
    s.name = std::string(h.substr(at + open.size(), brace - at - open.size()));
    // The summary: a comment that ends right before the typedef.
    const std::string_view before = h.substr(0, at);
    const auto close = before.rfind("*/");
    if (close != std::string_view::npos && trim(before.substr(close + 2)).empty()) {
      const auto open_c = before.rfind("/*", close);
      if (before.substr(open_c, 3) != "/*#") {
        for (const std::string& line : commentLines(before.substr(open_c + 2, close - open_c - 2))) s.summary += line + " ";
        s.summary = collapse(s.summary);
      }
    }
    s.fields = members(s.name, body(h.substr(at), " {", fmt::format("}} {};", s.name), "struct " + s.name));
    v.push_back(std::move(s));
  }
  return v;
}

std::vector<std::string> prototypes(const std::string& h) {
  static const std::regex re(R"(^(?:sdf_status|sdf_real|uint32_t|void) sdf_\w+\([^;]*\);)", std::regex::multiline);
  std::vector<std::string> v;
  for (auto it = std::sregex_iterator(h.begin(), h.end(), re); it != std::sregex_iterator(); ++it) v.push_back(collapse(it->str()));
  return v;
}

/// A Markdown table cell: '|' escaped, empty as "-".
std::string cell(const std::string& s) {
  if (s.empty()) return "-";
  std::string out;
  for (const char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

void renderSection(std::string& out, const IcdSection& s) {
  out += fmt::format("## {}\n\n", s.title);
  // Indented lines outside a list item are formulas: a code block.
  bool in_list = false, in_code = false;
  for (const std::string& line : s.lines) {
    const bool indented = line.rfind("  ", 0) == 0;
    if (indented && !in_list) {
      if (!in_code) out += "```\n";
      in_code = true;
      out += line.substr(2) + "\n";
      continue;
    }
    if (in_code) out += "```\n";
    in_code = false;
    if (!indented) in_list = line.rfind("- ", 0) == 0;
    out += line + "\n";
  }
  if (in_code) out += "```\n";
  out += "\n";
}

}  // namespace

FlightIcd parseFlightIcd(std::string_view header) {
  const std::string h(header);
  FlightIcd icd;
  icd.sections = sections(header);
  icd.constants = constants(h);
  icd.statuses = enumerators(header, "sdf_status");
  icd.modes = enumerators(header, "sdf_mode");
  icd.structs = structs(header);
  icd.functions = prototypes(h);
  return icd;
}

std::string renderFlightIcd(const FlightIcd& icd) {
  std::string out =
      "# Interface control document: the symdock onboard tracker\n\n"
      "Generated by `symdock export --format flight-c` from `symdock_flight.h`: every row is read from the\n"
      "header's own comments, so the two cannot disagree. Do not edit. Units are SI (angles in radians);\n"
      "an extent such as `[n-1] used` means that the first n - 1 entries of the array are read or written.\n"
      "The statuses column lists what a value outside its range makes `sdf_init` (plan fields) or\n"
      "`sdf_step` (input fields) return.\n\n";
  for (const IcdSection& s : icd.sections) renderSection(out, s);
  out += "## Constants\n\n| Name | Value | Meaning |\n|---|---|---|\n";
  for (const IcdConstant& c : icd.constants) out += fmt::format("| `{}` | `{}` | {} |\n", c.name, cell(c.value), cell(c.meaning));
  out += "\n## Statuses (`sdf_status`, returned and in `sdf_output.status`)\n\n| Value | Name | Meaning |\n|---|---|---|\n";
  for (const IcdConstant& c : icd.statuses) out += fmt::format("| {} | `{}` | {} |\n", c.value, c.name, cell(c.meaning));
  out += "\n## Modes (`sdf_mode`, in `sdf_output.mode` and `sdf_tracker.mode`)\n\n| Value | Name | Meaning |\n|---|---|---|\n";
  for (const IcdConstant& c : icd.modes) out += fmt::format("| {} | `{}` | {} |\n", c.value, c.name, cell(c.meaning));
  out += "\n## Structs\n\n";
  for (const IcdStruct& s : icd.structs) {
    out += fmt::format("### `{}`\n\n", s.name);
    if (!s.summary.empty()) out += s.summary + "\n\n";
    out += "| Field | Type | Unit | Frame | Range | Statuses | Description |\n|---|---|---|---|---|---|---|\n";
    for (const IcdField& f : s.fields) {
      const std::string type = f.extent.empty() ? f.type : fmt::format("{}[{}]", f.type, f.extent);
      out += fmt::format("| `{}` | `{}` | {} | {} | {} | {} | {} |\n", f.name, type, cell(f.unit), cell(f.frame), cell(f.range),
                         cell(f.statuses), cell(f.description));
    }
    out += "\n";
  }
  out += "## Functions\n\n```c\n";
  for (const std::string& f : icd.functions) out += f + "\n";
  out += "```\n";
  return out;
}

FlightIcd flightIcd() {
  for (const auto& f : export_detail::flightSourceFiles()) {
    if (f.name == "symdock_flight.h") return parseFlightIcd(f.bytes);
  }
  throw std::logic_error("symdock_flight.h is not embedded");
}

std::string flightIcdMarkdown() { return renderFlightIcd(flightIcd()); }

}  // namespace symdock
