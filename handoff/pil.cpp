#include "handoff/pil.hpp"

#include "handoff/checksum.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sstream>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

namespace symdock {

namespace fs = std::filesystem;

const char* toString(PilTarget target) { return target == PilTarget::CortexM7 ? "cortex-m7" : "cortex-m4f"; }

PilTarget parsePilTarget(std::string_view name) {
  if (name == "cortex-m7") return PilTarget::CortexM7;
  if (name == "cortex-m4f") return PilTarget::CortexM4F;
  throw UsageError(fmt::format("--pil: \"{}\" is not cortex-m7 or cortex-m4f", name));
}

FlightReal pilReal(PilTarget target) { return target == PilTarget::CortexM7 ? FlightReal::Double : FlightReal::Float; }
const char* pilMachine(PilTarget target) { return target == PilTarget::CortexM7 ? "mps2-an500" : "mps2-an386"; }
double pilClockHz(PilTarget target) { return target == PilTarget::CortexM7 ? 300e6 : 168e6; }

namespace {

bool onPath(const std::string& tool) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (!dir.empty() && ::access((fs::path(dir) / tool).c_str(), X_OK) == 0) return true;
  }
  return false;
}

/// The last `lines` lines of a file (for an error message).
std::string tail(const fs::path& file, int lines = 6) {
  std::ifstream in(file);
  std::vector<std::string> v;
  for (std::string l; std::getline(in, l);) v.push_back(l);
  std::string s;
  for (std::size_t i = v.size() > static_cast<std::size_t>(lines) ? v.size() - lines : 0; i < v.size(); ++i) {
    s += (s.empty() ? "" : " | ") + v[i];
  }
  return s;
}

/// Starts argv[0] (looked up on PATH) with stdout and stderr to `log`; returns its pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw PilError(fmt::format("cannot start {}: {}", args[0], std::strerror(rc)));
  return pid;
}

/// Runs args to completion; returns its exit status (-1 when killed by a signal).
int run(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = spawn(args, log);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

constexpr unsigned char kSync0 = 0xA5, kSync1 = 0x5A;
constexpr int kReplyTimeoutMs = 60000;  ///< the board answers a call within this (wall clock)

void putU32(std::string& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
}
void putF64(std::string& b, double x) {
  std::uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<char>((u >> (8 * i)) & 0xFFu));
}
std::uint32_t getU32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  return v;
}
double getF64(const std::string& b, std::size_t at) {
  const std::uint64_t u = static_cast<std::uint64_t>(getU32(b, at)) | (static_cast<std::uint64_t>(getU32(b, at + 4)) << 32);
  double x = 0.0;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

}  // namespace

std::optional<std::string> pilUnavailable() {
  for (const char* tool : {"make", "arm-none-eabi-gcc", "qemu-system-arm"}) {
    if (!onPath(tool)) return fmt::format("{} not found on PATH", tool);
  }
  return std::nullopt;
}

struct PilTracker::Impl {
  PilTarget target = PilTarget::CortexM7;
  fs::path work;
  int joints = 0;
  int listener = -1, conn = -1;
  pid_t qemu = -1;
  PilHello hello;
  PilCost cost;
  std::string inbox;  ///< bytes read and not yet framed
  bool own_work = false;  ///< work is a temporary directory of the tracker's

  ~Impl() {
    if (conn >= 0) ::close(conn);
    if (listener >= 0) ::close(listener);
    if (qemu > 0) {
      ::kill(qemu, SIGKILL);
      int status = 0;
      ::waitpid(qemu, &status, 0);
    }
    if (own_work) {
      std::error_code ec;
      fs::remove_all(work, ec);
    }
  }

  [[noreturn]] void fail(const std::string& what) const {
    const std::string qemu_log = tail(work / "qemu.log");
    throw PilError(fmt::format("processor in the loop ({}): {}{}", toString(target), what,
                               qemu_log.empty() ? std::string() : fmt::format(" (QEMU: {})", qemu_log)));
  }

  void send(char type, const std::string& payload) {
    std::string f;
    f.push_back(static_cast<char>(kSync0));
    f.push_back(static_cast<char>(kSync1));
    std::string body;
    body.push_back(type);
    body.push_back(static_cast<char>(payload.size() & 0xFFu));
    body.push_back(static_cast<char>((payload.size() >> 8) & 0xFFu));
    body += payload;
    f += body;
    putU32(f, crc32(body));
    std::size_t done = 0;
    while (done < f.size()) {
      const ssize_t n = ::send(conn, f.data() + done, f.size() - done, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail(fmt::format("the link closed while sending ({})", std::strerror(errno)));
      done += static_cast<std::size_t>(n);
    }
  }

  /// Reads until a whole frame is in the inbox; returns its type and payload.
  std::pair<char, std::string> receive() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(kReplyTimeoutMs);
    for (;;) {
      // Drop bytes before a sync pair; a complete frame is 5 + L + 4 bytes.
      std::size_t s = 0;
      while (s + 1 < inbox.size() && !(static_cast<unsigned char>(inbox[s]) == kSync0 &&
                                        static_cast<unsigned char>(inbox[s + 1]) == kSync1)) {
        ++s;
      }
      if (s > 0) inbox.erase(0, s);
      if (inbox.size() >= 5) {
        const std::size_t len = static_cast<unsigned char>(inbox[3]) | (static_cast<std::size_t>(static_cast<unsigned char>(inbox[4])) << 8);
        if (inbox.size() >= 9 + len) {
          const std::string body = inbox.substr(2, 3 + len);
          const std::uint32_t crc = getU32(inbox, 5 + len);
          const std::string payload = inbox.substr(5, len);
          inbox.erase(0, 9 + len);
          if (crc != crc32(body)) fail("a frame from the board failed its CRC");
          if (body[0] == 'E') fail(fmt::format("the board refused a frame (code {})", len >= 4 ? getU32(payload, 0) : 0));
          return {body[0], payload};
        }
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) fail(fmt::format("no answer from the board within {} s", kReplyTimeoutMs / 1000));
      pollfd p{conn, POLLIN, 0};
      const int r = ::poll(&p, 1, static_cast<int>(left.count()));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) continue;
      char buf[4096];
      const ssize_t n = ::recv(conn, buf, sizeof buf, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("the board's link closed (the emulator stopped)");
      inbox.append(buf, static_cast<std::size_t>(n));
    }
  }

  std::pair<char, std::string> expect(char type, std::size_t size) {
    auto f = receive();
    if (f.first != type || f.second.size() != size) {
      fail(fmt::format("expected a '{}' frame of {} bytes, got '{}' of {}", type, size, f.first, f.second.size()));
    }
    return f;
  }
};

PilTracker::PilTracker(const fs::path& folder, PilTarget target, const fs::path& work, int joints)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.target = target;
  m.joints = joints;
  if (const auto why = pilUnavailable()) throw PilError(fmt::format("processor in the loop: {}", *why));
  std::error_code ec;
  if (work.empty()) {
    std::string name = (fs::temp_directory_path() / "symdock-pil-XXXXXX").string();
    if (::mkdtemp(name.data()) == nullptr) throw PilError(fmt::format("processor in the loop: cannot create {}", name));
    m.work = name;
    m.own_work = true;
  } else {
    m.work = fs::absolute(work);
    fs::create_directories(m.work, ec);
    if (ec) throw PilError(fmt::format("processor in the loop: cannot create {} ({})", m.work.string(), ec.message()));
  }
  const std::string goal = target == PilTarget::CortexM7 ? "pil-m7" : "pil-m4f";
  const fs::path elf = m.work / (goal + ".elf");
  if (run({"make", "-s", "-C", fs::absolute(folder).string(), "BUILD=" + m.work.string(), goal}, m.work / "make.log") != 0 ||
      !fs::exists(elf)) {
    throw PilError(fmt::format("processor in the loop: the firmware does not build (make {}: {})", goal,
                               tail(m.work / "make.log")));
  }
  // The link: a Unix socket the emulator connects UART1 to.
  const fs::path sock = m.work / "link.sock";
  fs::remove(sock, ec);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (sock.string().size() >= sizeof addr.sun_path) m.fail("the work directory's path is too long for a socket");
  std::strncpy(addr.sun_path, sock.c_str(), sizeof addr.sun_path - 1);
  m.listener = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (m.listener < 0 || ::bind(m.listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(m.listener, 1) != 0) {
    m.fail(fmt::format("cannot listen on {} ({})", sock.string(), std::strerror(errno)));
  }
  m.qemu = spawn({"qemu-system-arm", "-M", pilMachine(target), "-display", "none", "-monitor", "none", "-icount",
                  "shift=6", "-semihosting-config", "enable=on,target=native", "-serial",
                  "file:" + (m.work / "console.txt").string(), "-chardev",
                  "socket,id=link,path=" + sock.string(), "-serial", "chardev:link", "-kernel", elf.string()},
                 m.work / "qemu.log");
  pollfd p{m.listener, POLLIN, 0};
  if (::poll(&p, 1, 20000) <= 0) m.fail("the emulator did not connect to the link");
  m.conn = ::accept4(m.listener, nullptr, nullptr, SOCK_CLOEXEC);
  if (m.conn < 0) m.fail(fmt::format("accept: {}", std::strerror(errno)));
  const auto h = m.expect('H', 28).second;
  m.hello.schema = getU32(h, 0);
  m.hello.real_size = getU32(h, 4);
  m.hello.max_joints = getU32(h, 8);
  m.hello.n_links = static_cast<int>(getU32(h, 12));
  m.hello.init_status = static_cast<int>(getU32(h, 16));
  m.hello.init_instructions = getU32(h, 20);
  m.hello.tracker_bytes = getU32(h, 24);
  const std::uint32_t want_real = pilReal(target) == FlightReal::Double ? 8u : 4u;
  if (m.hello.n_links != joints + 1 || m.hello.real_size != want_real) {
    m.fail(fmt::format("the board flies n = {} links with {}-byte reals; this plan has n = {}, the {} build {}-byte reals",
                       m.hello.n_links, m.hello.real_size, joints + 1, toString(target), want_real));
  }
  if (m.hello.init_status != kFlightOk) m.fail(fmt::format("sdf_init on the board returned {}", flightStatusName(m.hello.init_status)));
}

PilTracker::~PilTracker() {
  if (impl_ && impl_->conn >= 0) {
    try {
      (void)finish();
    } catch (...) {  // the destructor stops the emulator in any case (Impl)
    }
  }
}

int PilTracker::init() { return impl_->hello.init_status; }

int PilTracker::step(const FlightInput& in, FlightOutput& out) {
  Impl& m = *impl_;
  std::string p;
  putF64(p, in.t);
  putU32(p, in.valid);
  putF64(p, in.target_rel.x());
  putF64(p, in.target_rel.y());
  for (int j = 0; j < m.joints; ++j) putF64(p, in.theta(j));
  m.send('S', p);
  const std::string r = m.expect('O', 36 + 8 * static_cast<std::size_t>(m.joints)).second;
  m.cost.step.push_back(getU32(r, 0));
  out.status = static_cast<int>(getU32(r, 4));
  out.mode = static_cast<int>(getU32(r, 8));
  out.t_next = getF64(r, 12);
  out.sigma_min = getF64(r, 20);
  out.distance = getF64(r, 28);
  out.rate.resize(m.joints);
  for (int j = 0; j < m.joints; ++j) out.rate(j) = getF64(r, 36 + 8 * j);
  return out.status;
}

int PilTracker::rate(double t, RefVec rate) const {
  Impl& m = *impl_;
  std::string p;
  putF64(p, t);
  m.send('R', p);
  const std::string r = m.expect('r', 8 + 8 * static_cast<std::size_t>(m.joints)).second;
  const std::uint32_t insns = getU32(r, 0);
  m.cost.rate_sum += insns;
  m.cost.rate_max = std::max(m.cost.rate_max, insns);
  ++m.cost.rate_calls;
  for (int j = 0; j < m.joints && j < rate.size(); ++j) rate(j) = getF64(r, 8 + 8 * j);
  return static_cast<int>(getU32(r, 4));
}

FlightReal PilTracker::real() const { return pilReal(impl_->target); }
const PilHello& PilTracker::hello() const { return impl_->hello; }
const PilCost& PilTracker::cost() const { return impl_->cost; }

std::string PilTracker::finish() {
  Impl& m = *impl_;
  if (m.conn >= 0) {
    m.send('Q', std::string());
    ::shutdown(m.conn, SHUT_WR);
  }
  // The firmware returns from main and stops the board (semihosting exit).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  int status = 0;
  bool stopped = false;
  while (m.qemu > 0 && std::chrono::steady_clock::now() < deadline) {
    const pid_t r = ::waitpid(m.qemu, &status, WNOHANG);
    if (r == m.qemu) {
      stopped = true;
      m.qemu = -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (m.conn >= 0) {
    ::close(m.conn);
    m.conn = -1;
  }
  std::ifstream in(m.work / "console.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  if (!stopped) m.fail("the firmware did not stop after the end of the run");
  return ss.str();
}

double floatRateBound(const FlightPlanData& p, const FlightOutput& o, double r_max) {
  // The plan's scales (docs/flight.md §7.3): the largest |q| of the knots, the shortest knot
  // interval, the trace bound of J_v J_v^T over all postures, the largest |P_T(t)|.
  const double q_max = p.knot_q.size() ? p.knot_q.cwiseAbs().maxCoeff() : 0.0;
  double h_min = HUGE_VAL, sx = 0.0, sy = 0.0, sigma_sq = 0.0;
  for (int k = 0; k + 1 < p.numKnots(); ++k) h_min = std::min(h_min, p.knot_t(k + 1) - p.knot_t(k));
  for (int i = 0; i < p.n_joints; ++i) {
    sx += p.length(i);
    sy += p.mass_factor(i) * p.length(i);
    sigma_sq += p.c(i) * p.c(i) * (sx * sx + sy * sy);
  }
  const double target = p.target_p0.norm() + (p.duration() + p.extra_time) * p.target_v.norm();
  const double u = FLT_EPSILON / 2.0, N = p.n_joints, l = p.total_length, K = p.gain / p.sampling_time;
  const double angle = 3.0 * N * q_max;
  if (o.mode == static_cast<int>(FlightMode::Track) || o.mode == static_cast<int>(FlightMode::Terminal)) {
    const double sg = std::max(o.sigma_min, p.feedback_sigma0);  // |J^+| <= 1 / sg
    const double E = (4.0 + angle) * o.distance + 2.0 * target + 0.5 * l * (angle + 2.0);
    const double kappa = N * sigma_sq / (sg * sg) + angle + 4.0;
    return u * (12.0 * q_max / h_min + 4.0 * r_max + 2.0 * K * E / sg + 2.0 * kappa * (r_max + p.max_rate));
  }
  if (o.mode == static_cast<int>(FlightMode::Feedback)) {
    const double sg = std::max(o.sigma_min, p.final_sigma0);
    const double kappa = N * sigma_sq / (sg * sg) + angle + 4.0;
    return u * (4.0 * r_max + 2.0 * p.speed * (4.0 + angle) / sg + kappa * r_max);
  }
  return 0.0;  // CAPTURED, SAFE_HOLD: exactly zero
}

namespace {

/// |a - b| relative to max(scale, floor).
double rel(double a, double b, double scale, double floor) { return std::abs(a - b) / std::max(scale, floor); }

/// The rates' deviation of one row, relative to the row's largest rate (at least 1e-3 max_rate).
double rateDeviation(const VecX& a, const VecX& b, double rate_floor) {
  const double rs = b.size() ? b.cwiseAbs().maxCoeff() : 0.0;
  double d = 0.0;
  for (Eigen::Index j = 0; j < b.size() && j < a.size(); ++j) d = std::max(d, rel(a(j), b(j), rs, rate_floor));
  return d;
}

/// The host's double tracker with every command multiplied by `factor` (closedLoopSensitivity).
class ScaledTracker final : public FlightTracker {
 public:
  ScaledTracker(const FlightPlanData& plan, double factor) : inner_(makeFlightTracker(plan)), factor_(factor) {}
  int init() override { return inner_->init(); }
  int step(const FlightInput& in, FlightOutput& out) override {
    const int st = inner_->step(in, out);
    out.rate *= factor_;
    return st;
  }
  int rate(double t, RefVec rate) const override {
    const int st = inner_->rate(t, rate);
    rate *= factor_;
    return st;
  }
  FlightReal real() const override { return inner_->real(); }

 private:
  std::unique_ptr<FlightTracker> inner_;
  double factor_;
};

}  // namespace

double logDeviation(const FlightPlanData& plan, const std::vector<TrackerLogRow>& a, const std::vector<TrackerLogRow>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    const TrackerLogRow &x = a[i], &y = b[i];
    d = std::max(d, rel(x.in.t, y.in.t, std::abs(y.in.t), 1.0));
    d = std::max(d, rateDeviation(x.out.rate, y.out.rate, 1e-3 * plan.max_rate));
    const double ts = y.in.theta.size() ? y.in.theta.cwiseAbs().maxCoeff() : 0.0;
    for (Eigen::Index j = 0; j < y.in.theta.size() && j < x.in.theta.size(); ++j) {
      d = std::max(d, rel(x.in.theta(j), y.in.theta(j), ts, 1.0));
    }
    if ((y.in.valid & kFlightValidVision) != 0u) {
      for (int j = 0; j < 2; ++j) d = std::max(d, rel(x.in.target_rel(j), y.in.target_rel(j), 0.0, plan.total_length));
    }
  }
  return d;
}

double closedLoopSensitivity(const DockingProblem& problem, const FlightPlanData& plan, const Trajectory& trajectory,
                             const ValidationOptions& options, const std::vector<TrackerLogRow>& host) {
  double s = 0.0;
  for (const double factor : {1.0 + DBL_EPSILON, 1.0 - DBL_EPSILON}) {
    ScaledTracker tracker(plan, factor);
    s = std::max(s, logDeviation(plan, validatePlanWith(problem, plan, trajectory, tracker, options).tracker_log, host));
  }
  return s;
}

PilComparison comparePil(const FlightPlanData& plan, FlightReal real, const std::vector<TrackerLogRow>& pil,
                         const std::vector<TrackerLogRow>& host, double sensitivity) {
  PilComparison c;
  c.rows = static_cast<int>(pil.size());
  c.host_rows = static_cast<int>(host.size());
  // The board computes what the host computes: the host's double tracker on the board's measurements.
  const std::unique_ptr<FlightTracker> shadow = makeFlightTracker(plan);
  FlightOutput s;
  for (const TrackerLogRow& a : pil) {
    const int st = shadow->step(a.in, s);
    if (a.out.mode != s.mode) ++c.mode_mismatches;
    if (a.out.status != st) ++c.status_mismatches;
    if (real == FlightReal::Double) {
      c.max_relative_deviation = std::max(c.max_relative_deviation, rateDeviation(a.out.rate, s.rate, 1e-3 * plan.max_rate));
    } else {
      const double r_max = s.rate.size() ? s.rate.cwiseAbs().maxCoeff() : 0.0;
      const double dev = s.rate.size() ? (a.out.rate - s.rate).cwiseAbs().maxCoeff() : 0.0;
      const double bound = floatRateBound(plan, a.out, r_max);
      if (dev > 0.0) c.max_bound_ratio = std::max(c.max_bound_ratio, bound > 0.0 ? dev / bound : HUGE_VAL);
    }
  }
  // The loop closes as the host's.
  for (std::size_t i = 0; i < std::min(pil.size(), host.size()); ++i) {
    if (pil[i].out.mode != host[i].out.mode || pil[i].out.status != host[i].out.status) ++c.closed_loop_mismatches;
  }
  c.closed_loop_deviation = logDeviation(plan, pil, host);
  c.closed_loop_allowance = std::max(1e-12, 10.0 * sensitivity);
  const bool same = real == FlightReal::Double ? c.max_relative_deviation <= 1e-12 : c.max_bound_ratio <= 1.0;
  // The float build's closed loop differs from the double host's by rounding of the float commands
  // (docs/flight.md §7.3), not by last bits: only its rows, modes and statuses must agree.
  const bool loop = c.rows == c.host_rows && c.closed_loop_mismatches == 0 &&
                    (real == FlightReal::Float || c.closed_loop_deviation <= c.closed_loop_allowance);
  c.passed = c.rows > 0 && c.mode_mismatches == 0 && c.status_mismatches == 0 && same && loop;
  return c;
}

}  // namespace symdock
