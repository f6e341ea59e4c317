// The sources and docs/ point at each other correctly. Every `docs/<name>.md §N` citation in the
// source tree (§N.M a subsection; several as `§A-§B`, `§A, §B`) names a docs file and a numbered
// section of it. A quoted title (`docs/<name>.md "Title"`) names a heading or an emphasised or code
// term (**term**, *term*, `term`) of the page, and `§N "term"` one of section N. Inside docs/ the
// same holds for `<name>.md §N` and for a bare `§N` (of the file itself, or of the page a link
// around or just before it points to). Every repository path that docs/*.md names (planner/x.hpp, problems/*.yaml,
// tests/flight/, ...) and every relative link there exists. A failure lists each bad citation or
// path as file:line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kSource = fs::path(SYMDOCK_PROBLEMS_DIR).parent_path();

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string repositoryName(const fs::path& p) { return p.lexically_relative(kSource).generic_string(); }

/// One heading of a docs page: its number ("9", "11.4"; empty if unnumbered), its title (lower
/// case, without backticks) and its text up to the next heading of the same or a higher level.
struct Section {
  std::string number, title, text;
};
using Docs = std::map<std::string, std::vector<Section>>;  // by file name: "physics.md"

std::vector<Section> sectionsOf(const std::string& text) {
  static const std::regex heading(R"(^(#+) +(?:(\d+(?:\.\d+)*)\.? +)?(.*)$)");
  std::vector<Section> out;
  std::vector<std::size_t> levels, open;  // the sections still collecting text
  bool fenced = false;
  for (const std::string& l : lines(text)) {
    if (l.rfind("```", 0) == 0) fenced = !fenced;
    std::smatch m;
    if (!fenced && std::regex_match(l, m, heading)) {
      const std::size_t level = m[1].length();
      while (!open.empty() && levels[open.back()] >= level) open.pop_back();
      std::string title = m[3].str();
      title.erase(std::remove(title.begin(), title.end(), '`'), title.end());
      out.push_back({m[2].str(), lower(title), ""});
      levels.push_back(level);
      open.push_back(out.size() - 1);
    }
    for (std::size_t i : open) out[i].text += lower(l) + "\n";
  }
  return out;
}

Docs loadDocs() {
  Docs docs;
  for (const auto& e : fs::directory_iterator(kSource / "docs")) {
    if (e.path().extension() == ".md") docs[e.path().filename().string()] = sectionsOf(slurp(e.path()));
  }
  return docs;
}

/// The source tree without build trees, outputs, caches and hidden directories.
bool skippedDirectory(const fs::path& dir) {
  const std::string name = dir.filename().string();
  if (name.empty() || name[0] == '.' || name == "node_modules" || name == "__pycache__" ||
      name.ends_with(".egg-info") || fs::exists(dir / "CMakeCache.txt")) {
    return true;
  }
  return dir.parent_path() == kSource && (name.starts_with("build") || name == "out" || name == "dist");
}

bool textSource(const fs::path& p) {
  static const std::set<std::string> exts = {".cpp", ".hpp", ".h",    ".c",   ".inc", ".py", ".pyi", ".cmake", ".sh",
                                             ".yaml", ".yml", ".toml", ".txt", ".awk", ".ld", ".js", ".md",   ".in"};
  if (exts.contains(p.extension().string())) return true;
  return p.extension().empty() && slurp(p).rfind("#!", 0) == 0;  // scripts
}

std::vector<fs::path> sourceFiles() {
  std::vector<fs::path> out;
  for (auto it = fs::recursive_directory_iterator(kSource, fs::directory_options::skip_permission_denied);
       it != fs::recursive_directory_iterator(); ++it) {
    if (it->is_directory()) {
      if (skippedDirectory(it->path())) it.disable_recursion_pending();
    } else if (it->is_regular_file() && textSource(it->path())) {
      out.push_back(it->path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

const std::string kNumber = R"(§(\d+(?:\.\d+)*))";
const std::string kChain = kNumber + R"((?:\s*(?:,|-|–|and|or)\s*§\d+(?:\.\d+)*)*)";

/// Whether `text` has `term` as an emphasised or code term (*term, **term, `term, **`term), then no
/// word character.
bool hasTerm(const std::string& text, const std::string& term) {
  for (const std::string open : {"*", "`", "*`"}) {
    const std::string needle = open + term;
    for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) {
      const std::size_t end = at + needle.size();
      if (end == text.size() || !(std::isalnum(static_cast<unsigned char>(text[end])) || text[end] == '_')) return true;
    }
  }
  return false;
}

/// Checks one citation of `page` (sections `numbers`, a quoted `title` or phrase); returns what is wrong.
std::string checkCitation(const Docs& docs, const std::string& page, const std::string& chain, const std::string& title) {
  const auto doc = docs.find(page);
  if (doc == docs.end()) return "docs/" + page + " does not exist";
  const std::vector<Section>& secs = doc->second;
  std::string bad;
  std::vector<const Section*> cited;
  static const std::regex number(kNumber);
  for (auto it = std::sregex_iterator(chain.begin(), chain.end(), number); it != std::sregex_iterator(); ++it) {
    const auto s = std::find_if(secs.begin(), secs.end(), [&](const Section& x) { return x.number == (*it)[1].str(); });
    if (s == secs.end()) {
      bad += " §" + (*it)[1].str() + " is not a section of docs/" + page + ";";
    } else {
      cited.push_back(&*s);
    }
  }
  if (!title.empty() && bad.empty()) {
    const std::string t = lower(title);
    if (cited.empty()) {
      for (const Section& s : secs) cited.push_back(&s);
    }
    const bool found = std::any_of(cited.begin(), cited.end(), [&](const Section* s) { return s->title == t || hasTerm(s->text, t); });
    if (!found) bad += " no heading or term \"" + title + "\" in the cited part of docs/" + page + ";";
  }
  return bad;
}

struct Scan {
  std::vector<std::string> bad;
  int citations = 0;
};

/// The citations of one line of `file` (in docs/ when `in_docs`), into `scan`.
void scanLine(const Docs& docs, const std::string& file, bool in_docs, int line_no, const std::string& line, Scan& scan) {
  static const std::regex prefixed("(docs/)?([A-Za-z0-9_-]+)\\.md(?: ?(" + kChain + "))?(?: \"([A-Za-z][^\"]*)\")?");
  static const std::regex bare("(" + kChain + ")(\\]\\(([A-Za-z0-9_-]+\\.md))?");
  static const std::regex link_before(R"(\]\(([A-Za-z0-9_-]+\.md)[^)]*\) ?$)");
  std::vector<std::pair<std::size_t, std::size_t>> spans;  // of prefixed citations, not bare ones
  const auto report = [&](const std::string& what, const std::string& cite) {
    ++scan.citations;
    if (!what.empty()) scan.bad.push_back(file + ":" + std::to_string(line_no) + ": " + cite + ":" + what);
  };
  for (auto it = std::sregex_iterator(line.begin(), line.end(), prefixed); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    if (!m[3].matched && !m[5].matched) continue;
    const std::size_t at = m.position(0);
    const bool word_before = at > 0 && (std::isalnum(static_cast<unsigned char>(line[at - 1])) || line[at - 1] == '_' ||
                                        line[at - 1] == '/' || line[at - 1] == '.' || line[at - 1] == '-');
    const std::string page = m[2].str() + ".md";
    if (!m[1].matched && (!in_docs || word_before || !docs.contains(page))) continue;
    spans.emplace_back(at, at + m.length(0));
    report(checkCitation(docs, page, m[3].str(), m[5].str()), m.str(0));
  }
  if (!in_docs) return;
  for (auto it = std::sregex_iterator(line.begin(), line.end(), bare); it != std::sregex_iterator(); ++it) {
    const std::size_t at = it->position(0);
    if (std::any_of(spans.begin(), spans.end(), [&](const auto& s) { return at >= s.first && at < s.second; })) continue;
    // The page: a link around the numbers ([§9](physics.md#...)) or just before them ([flight.md](flight.md) §6),
    // else the file itself.
    std::string page = fs::path(file).filename().string();
    std::smatch before;
    const std::string head = line.substr(0, at);
    if ((*it)[4].matched) {
      page = (*it)[4].str();
    } else if (std::regex_search(head, before, link_before)) {
      page = before[1].str();
    }
    report(checkCitation(docs, page, (*it)[1].str(), ""), (*it)[1].str());
  }
}

// -- paths named by the docs --

/// `pattern` with `*` matching any run of characters.
bool wildcard(const std::string& pattern, const std::string& name) {
  const std::size_t star = pattern.find('*');
  if (star == std::string::npos) return pattern == name;
  if (name.size() < star || name.compare(0, star, pattern, 0, star) != 0) return false;
  const std::string rest = pattern.substr(star + 1);
  for (std::size_t i = star; i <= name.size(); ++i) {
    if (wildcard(rest, name.substr(i))) return true;
  }
  return false;
}

/// Whether the repository path (relative to the source tree, components may hold `*`) names something.
bool exists(const fs::path& base, const std::vector<std::string>& parts, std::size_t i) {
  if (i == parts.size()) return fs::exists(base);
  if (parts[i].find('*') == std::string::npos) return exists(base / parts[i], parts, i + 1);
  if (!fs::is_directory(base)) return false;
  for (const auto& e : fs::directory_iterator(base)) {
    if (wildcard(parts[i], e.path().filename().string()) && exists(e.path(), parts, i + 1)) return true;
  }
  return false;
}

bool repositoryPathExists(const std::string& path) {
  std::vector<std::string> parts;
  std::istringstream in(path);
  for (std::string p; std::getline(in, p, '/');) {
    if (!p.empty()) parts.push_back(p);
  }
  return exists(kSource, parts, 0);
}

/// An upper-case component (PROBLEM.yaml, DIR) is a placeholder of the prose, not a file.
bool placeholder(const std::string& path) {
  static const std::regex upper(R"((^|/)[A-Z][A-Z0-9_]*(\.[a-z]+)?(/|$))");
  return std::regex_search(path, upper) && !repositoryPathExists(path);
}

std::string topDirectoryAlternatives() {
  std::vector<std::string> tops;
  for (const auto& e : fs::directory_iterator(kSource)) {
    if (e.is_directory() && !skippedDirectory(e.path())) tops.push_back(e.path().filename().string());
  }
  std::sort(tops.begin(), tops.end());
  std::string alt;
  for (const std::string& t : tops) alt += (alt.empty() ? "" : "|") + t;
  return alt;
}

}  // namespace

TEST(DocsCitations, EveryCitedDocsSectionExists) {
  const Docs docs = loadDocs();
  ASSERT_TRUE(docs.contains("physics.md") && docs.contains("flight.md"));
  Scan scan;
  std::size_t files = 0;
  for (const fs::path& p : sourceFiles()) {
    const std::string file = repositoryName(p);
    const bool in_docs = file.starts_with("docs/");
    int n = 0;
    for (const std::string& l : lines(slurp(p))) {
      ++n;
      if (l.find("§") != std::string::npos || l.find(".md \"") != std::string::npos) scanLine(docs, file, in_docs, n, l, scan);
    }
    ++files;
  }
  std::string report;
  for (const std::string& b : scan.bad) report += b + "\n";
  EXPECT_TRUE(scan.bad.empty()) << scan.bad.size() << " bad citations:\n" << report;
  EXPECT_GT(files, 300u);           // the walk found the tree
  EXPECT_GT(scan.citations, 400);  // and its citations
}

TEST(DocsPaths, EveryRepositoryPathAndLinkInTheDocsExists) {
  const std::regex path_re("(?:^|[^A-Za-z0-9_./~$-])((?:" + topDirectoryAlternatives() + ")/[A-Za-z0-9_.*/-]*)");
  const std::regex shorthand(R"((.*)\.(\w+)/\.(\w+))");  // a.hpp/.cpp: both files
  const std::regex link_re(R"(\]\(([^)\s]+)\))");
  std::vector<std::string> bad;
  int paths = 0;
  for (const auto& e : fs::directory_iterator(kSource / "docs")) {
    if (e.path().extension() != ".md") continue;
    const std::string file = repositoryName(e.path());
    int n = 0;
    for (const std::string& l : lines(slurp(e.path()))) {
      ++n;
      const std::string where = file + ":" + std::to_string(n) + ": ";
      for (auto it = std::sregex_iterator(l.begin(), l.end(), path_re); it != std::sregex_iterator(); ++it) {
        std::string p = (*it)[1].str();
        while (p.ends_with(".")) p.pop_back();
        std::vector<std::string> named = {p};
        std::smatch m;
        if (std::regex_match(p, m, shorthand)) named = {m[1].str() + "." + m[2].str(), m[1].str() + "." + m[3].str()};
        for (const std::string& q : named) {
          ++paths;
          if (!placeholder(q) && !repositoryPathExists(q)) bad.push_back(where + q + " does not exist");
        }
      }
      for (auto it = std::sregex_iterator(l.begin(), l.end(), link_re); it != std::sregex_iterator(); ++it) {
        std::string target = (*it)[1].str();
        if (target.starts_with("http:") || target.starts_with("https:") || target.starts_with("mailto:")) continue;
        target = target.substr(0, target.find('#'));
        if (target.empty()) continue;
        ++paths;
        if (!fs::exists(e.path().parent_path() / target)) bad.push_back(where + "link " + target + " does not exist");
      }
    }
  }
  std::string report;
  for (const std::string& b : bad) report += b + "\n";
  EXPECT_TRUE(bad.empty()) << bad.size() << " paths named by docs/ that do not exist:\n" << report;
  EXPECT_GT(paths, 250);  // the docs name the tree
}
