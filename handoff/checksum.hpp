// symdock — the checksums of the hand-off: CRC-32 of the sample tables (boost::crc_32_type) and
// SHA-256 of the problem files (OpenSSL EVP), plus reading a file's bytes.
#pragma once

#include "problems/errors.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace symdock {

/// CRC-32/ISO-HDLC (the zlib / PNG CRC: polynomial 0x04C11DB7 reflected, init and final XOR
/// 0xFFFFFFFF) of `bytes`, with boost::crc_32_type. crc32("123456789") = 0xCBF43926.
std::uint32_t crc32(std::string_view bytes);
/// CRC-32/ISO-HDLC of the values as little-endian IEEE-754 float64, in order (whatever the host's
/// byte order).
std::uint32_t crc32Doubles(const std::vector<double>& values);
/// "0x%08x", the spelling of every CRC in symdock's files and reports.
std::string crcHex(std::uint32_t crc);

/// The lowercase hex SHA-256 of `bytes` (OpenSSL EVP, from libcrypto loaded on the first call).
/// Throws Error(kExitModule) if libcrypto cannot be loaded, InternalError if OpenSSL fails.
std::string sha256Hex(std::string_view bytes);

/// The bytes of the file at `path`; throws Error(code) naming it when it cannot be read.
std::string readBytes(const std::filesystem::path& path, ExitCode code);

}  // namespace symdock
