#include "handoff/checksum.hpp"

#include <boost/crc.hpp>
#include <fmt/format.h>
#include <openssl/evp.h>

#include <bit>
#include <fstream>
#include <sstream>

namespace symdock {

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
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), md, &len, EVP_sha256(), nullptr) != 1) {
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
