#include "campaign/journal.hpp"

#include "handoff/checksum.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <vector>

namespace symdock {

namespace fs = std::filesystem;

namespace {

const std::string kMagic = "symdock-journal";

std::string errnoText() { return std::strerror(errno); }

/// A short spelling of a JSON value for a one-line message; long values (hashes, objects) are left out.
std::string shortValue(const nlohmann::ordered_json& v) {
  const std::string s = v.dump();
  return s.size() <= 24 ? s : std::string();
}

void checkIdentity(const nlohmann::ordered_json& found, const CampaignIdentity& expected, const std::string& name) {
  if (found == expected) return;
  for (const auto& [key, value] : expected.items()) {
    const auto it = found.find(key);
    if (it != found.end() && *it == value) continue;
    const std::string was = it == found.end() ? std::string() : shortValue(*it), now = shortValue(value);
    const std::string detail = it == found.end() ? fmt::format("{} is missing", key)
                               : !was.empty() && !now.empty()
                                   ? fmt::format("{} is {} there, {} here", key, was, now)
                                   : fmt::format("its {} differs", key);
    throw ResumeError(fmt::format("{} is the journal of another campaign ({}); resume with the same inputs, or delete {} to start again",
                                  name, detail, fs::path(name).parent_path().string()));
  }
  throw ResumeError(fmt::format("{} is the journal of another campaign (its identity has other fields); delete {} to start again",
                                name, fs::path(name).parent_path().string()));
}

}  // namespace

fs::path journalDir(const std::string& dir) { return fs::path(dir) / ".journal"; }

fs::path journalFile(const std::string& dir, int rank) { return journalDir(dir) / fmt::format("rank-{}.csv", rank); }

std::string journalHeader(const CampaignIdentity& identity) {
  return fmt::format("{} {} {}", kMagic, kJournalVersion, identity.dump());
}

std::string journalLine(std::size_t index, const std::string& row) {
  const std::string body = std::to_string(index) + '\t' + row;
  return body + '\t' + crcHex(crc32(body));
}

void parseJournal(const std::string& text, const std::string& name, const CampaignIdentity& identity, std::size_t count,
                  JournalRuns& into) {
  ++into.files;
  const std::size_t complete = text.rfind('\n');  // past it: the torn last line, if any
  if (complete == std::string::npos) {
    into.torn += text.empty() ? 0 : 1;
    return;
  }
  if (complete + 1 < text.size()) ++into.torn;
  std::size_t pos = 0, line_no = 0;
  while (pos <= complete) {
    const std::size_t end = text.find('\n', pos);
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line_no == 1) {
      const std::string prefix = kMagic + " ";
      if (line.rfind(prefix, 0) != 0) throw CorruptError(fmt::format("{}: line 1: not a symdock journal header", name));
      const std::size_t space = line.find(' ', prefix.size());
      const std::string version = line.substr(prefix.size(), space == std::string::npos ? std::string::npos : space - prefix.size());
      if (version != std::to_string(kJournalVersion)) {
        throw ResumeError(fmt::format("{}: journal version {}, this symdock reads version {}", name, version, kJournalVersion));
      }
      nlohmann::ordered_json found;
      try {
        found = nlohmann::ordered_json::parse(space == std::string::npos ? std::string() : line.substr(space + 1));
      } catch (const nlohmann::json::exception&) {
        throw CorruptError(fmt::format("{}: line 1: the campaign identity is not JSON", name));
      }
      checkIdentity(found, identity, name);
      continue;
    }
    const std::size_t tab1 = line.find('\t'), tab2 = line.rfind('\t');
    if (tab1 == std::string::npos || tab2 == tab1) throw CorruptError(fmt::format("{}: line {}: not a journal line", name, line_no));
    const std::string body = line.substr(0, tab2);
    if (line.substr(tab2 + 1) != crcHex(crc32(body))) throw CorruptError(fmt::format("{}: line {}: CRC mismatch", name, line_no));
    const std::string index_text = line.substr(0, tab1);
    std::size_t index = 0;
    bool ok = !index_text.empty() && index_text.size() <= 19 &&
              std::all_of(index_text.begin(), index_text.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (ok) index = std::stoull(index_text);
    if (!ok || index >= count) {
      throw CorruptError(fmt::format("{}: line {}: run index '{}' is not in [0, {})", name, line_no, printable(index_text), count));
    }
    into.rows.emplace(index, line.substr(tab1 + 1, tab2 - tab1 - 1));
  }
}

JournalRuns readJournal(const std::string& dir, const CampaignIdentity& identity, std::size_t count) {
  JournalRuns runs;
  const fs::path jd = journalDir(dir);
  std::error_code ec;
  if (!fs::is_directory(jd, ec)) return runs;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(jd, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("rank-", 0) == 0 && e.path().extension() == ".csv") files.push_back(e.path());
  }
  if (ec) throw OutputError(fmt::format("{}: cannot list: {}", jd.string(), ec.message()));
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) parseJournal(readBytes(f, kExitOutput), f.string(), identity, count, runs);
  return runs;
}

CampaignDirectory campaignDirectory(const std::string& out, const std::string& resume, std::string_view out_name,
                                    std::string_view resume_name) {
  auto norm = [](const std::string& d) {
    const fs::path p = fs::path(d).lexically_normal();
    return p.has_filename() ? p : p.parent_path();
  };
  if (!resume.empty() && !out.empty() && norm(resume) != norm(out)) {
    throw UsageError(fmt::format("{} {} and {} {} name different directories ({} alone writes into its directory)", out_name,
                                 out, resume_name, resume, resume_name));
  }
  const std::string dir = resume.empty() ? out : resume;
  return {dir, JournalOptions{dir, !resume.empty()}};
}

void removeJournal(const std::string& dir) {
  std::error_code ec;
  fs::remove_all(journalDir(dir), ec);
  if (ec) throw OutputError(fmt::format("{}: cannot remove: {}", journalDir(dir).string(), ec.message()));
}

JournalWriter::JournalWriter(const std::string& dir, int rank, const CampaignIdentity& identity) : path_(journalFile(dir, rank)) {
  std::error_code ec;
  fs::create_directories(path_.parent_path(), ec);  // other ranks may create it at the same time
  if (!fs::is_directory(path_.parent_path())) {
    throw OutputError(fmt::format("{}: cannot create the journal folder: {}", path_.parent_path().string(), ec.message()));
  }
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError(fmt::format("{}: cannot open the journal: {}", path_.string(), errnoText()));
  try {
    // Keep the complete lines only: a torn last line would otherwise run into the next one.
    const std::string text = readBytes(path_, kExitOutput);
    const std::size_t keep = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
    if (keep < text.size() && ::ftruncate(fd_, static_cast<off_t>(keep)) != 0) {
      throw OutputError(fmt::format("{}: cannot truncate its torn last line: {}", path_.string(), errnoText()));
    }
    if (keep == 0) writeAll(journalHeader(identity) + '\n', true);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

JournalWriter::~JournalWriter() {
  if (fd_ >= 0) {
    ::fdatasync(fd_);  // best effort: the lines are in the file whatever its outcome
    ::close(fd_);
  }
}

void JournalWriter::writeAll(const std::string& bytes, bool sync) {
  // One write(2) per line: O_APPEND places it at the end whole; a short write (a full disk) is
  // continued, and the line stays torn only if the process dies in between.
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw OutputError(fmt::format("{}: cannot append to the journal: {}", path_.string(), errnoText()));
    done += static_cast<std::size_t>(n);
  }
  const auto now = std::chrono::steady_clock::now();
  if (sync || now - last_sync_ >= std::chrono::duration<double>(kJournalSyncInterval)) {
    if (::fdatasync(fd_) != 0) throw OutputError(fmt::format("{}: cannot sync the journal: {}", path_.string(), errnoText()));
    last_sync_ = now;
  }
}

void JournalWriter::append(std::size_t index, const std::string& row) { writeAll(journalLine(index, row) + '\n', false); }

}  // namespace symdock
