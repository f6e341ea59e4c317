#include "handoff/checksum.hpp"

#include "planner/module_loader_detail.hpp"

#include <boost/crc.hpp>
#include <dlfcn.h>
#include <fmt/format.h>
#include <openssl/evp.h>
#include <openssl/opensslv.h>

#include <bit>
#include <fstream>
#include <sstream>

namespace symdock {

namespace {

#define SYMDOCK_STRINGIFY_(x) #x
#define SYMDOCK_STRINGIFY(x) SYMDOCK_STRINGIFY_(x)
/// libcrypto's soname for the OpenSSL major version compiled against (its ABI), e.g. libcrypto.so.3.
constexpr const char* kLibcrypto = "libcrypto.so." SYMDOCK_STRINGIFY(OPENSSL_VERSION_MAJOR);
#undef SYMDOCK_STRINGIFY
#undef SYMDOCK_STRINGIFY_

/// The two libcrypto functions SHA-256 needs, from libcrypto dlopen'ed by its soname on the first
/// SHA-256 of the process, so that the commands that hash nothing do not load it
/// (docs/architecture.md "The run-time modules"). Declared with OpenSSL's own prototypes.
struct Libcrypto {
  decltype(&EVP_Digest) digest = nullptr;
  decltype(&EVP_sha256) sha256 = nullptr;
  std::string error;  ///< when the functions are null: why, one line
};

const Libcrypto& libcrypto() {
  static const Libcrypto lib = [] {
    Libcrypto l;
    void* handle = ::dlopen(kLibcrypto, RTLD_LAZY | RTLD_LOCAL);  // the system's library search
    if (handle != nullptr) {
      l.digest = reinterpret_cast<decltype(&EVP_Digest)>(::dlsym(handle, "EVP_Digest"));
      l.sha256 = reinterpret_cast<decltype(&EVP_sha256)>(::dlsym(handle, "EVP_sha256"));
    }
    if (l.digest == nullptr || l.sha256 == nullptr) {
      const char* why = ::dlerror();
      l.digest = nullptr;
      l.sha256 = nullptr;
      l.error = fmt::format("the libcrypto library {} cannot be loaded: {}", kLibcrypto,
                            why != nullptr ? why : "EVP_Digest or EVP_sha256 is missing");
    }
    return l;
  }();
  return lib;
}

}  // namespace

std::uint32_t crc32(std::string_view bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

std::uint32_t crc32Doubles(const std::vector<double>& values) {
  boost::crc_32_type crc;
  unsigned char b[8];
  for (double v : values) {
    const auto u = std::bit_cast<std::uint64_t>(v);
    for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(u >> (8 * i));  // little-endian
    crc.process_bytes(b, 8);
  }
  return crc.checksum();
}

std::string crcHex(std::uint32_t crc) { return fmt::format("0x{:08x}", crc); }

std::string sha256Hex(std::string_view bytes) {
  const Libcrypto& lib = libcrypto();
  if (lib.digest == nullptr) throw module_detail::ModuleError(lib.error);
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (lib.digest(bytes.data(), bytes.size(), md, &len, lib.sha256(), nullptr) != 1) {
    throw InternalError("internal error: OpenSSL EVP_Digest(SHA-256) failed");
  }
  std::string hex;
  for (unsigned int i = 0; i < len; ++i) hex += fmt::format("{:02x}", md[i]);
  return hex;
}

std::string readBytes(const std::filesystem::path& path, ExitCode code) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(code, fmt::format("{}: cannot be read", path.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace symdock
