// The hand-off's checksums and times: CRC-32/ISO-HDLC (boost::crc_32_type) against its check value,
// SHA-256 (OpenSSL EVP) against FIPS 180-2's examples, libcrypto loaded on the first SHA-256 only
// and linked by no binary, ISO 8601 round trips and rejections.
#include "handoff/checksum.hpp"
#include "handoff/iso8601.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

using namespace symdock;

namespace {

TEST(HandoffChecksum, Crc32CheckValue) {
  // The catalogue's check value of CRC-32/ISO-HDLC: the CRC of the ASCII digits "123456789".
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(crc32(""), 0u);
  EXPECT_EQ(crcHex(0xCBF43926u), "0xcbf43926");
  EXPECT_EQ(crcHex(0x1u), "0x00000001");
}

TEST(HandoffChecksum, Crc32DoublesIsTheCrcOfTheLittleEndianBytes) {
  const std::vector<double> v{0.0, 1.0, -2.5, 1e-300, 0.1};
  std::string bytes;
  for (double x : v) {
    const auto u = std::bit_cast<std::uint64_t>(x);
    for (int i = 0; i < 8; ++i) bytes += static_cast<char>(u >> (8 * i));
  }
  EXPECT_EQ(crc32Doubles(v), crc32(bytes));
  // 1.0 = 0x3FF0000000000000: little-endian 00 00 00 00 00 00 F0 3F.
  EXPECT_EQ(crc32Doubles({1.0}), crc32(std::string("\0\0\0\0\0\0\xF0\x3F", 8)));
  EXPECT_NE(crc32Doubles({1.0}), crc32Doubles(std::vector<double>{std::nextafter(1.0, 2.0)}));
}

/// Whether libcrypto is mapped into this process.
bool libcryptoMapped() { return symdock::testing::mapped("libcrypto.so"); }

TEST(HandoffChecksum, LibcryptoIsLoadedOnTheFirstSha256Only) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // a fresh process, which has loaded nothing yet
  EXPECT_EXIT(
      {
        if (libcryptoMapped()) std::exit(1);
        if (crc32("123456789") != 0xCBF43926u || libcryptoMapped()) std::exit(2);
        const bool right = sha256Hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
        std::exit(right && libcryptoMapped() ? 0 : 3);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(HandoffChecksum, NoSymdockBinaryLinksLibcrypto) {
  symdock::testing::expectNoCoreBinaryLoads(SYMDOCK_BINARY, {"libcrypto"});
}

TEST(HandoffChecksum, Sha256FipsExamples) {
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(HandoffChecksum, ReadBytesOfAMissingFileIsTheGivenError) {
  try {
    (void)readBytes("/nonexistent/symdock/file", kExitProblem);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), kExitProblem);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/symdock/file: cannot be read"), std::string::npos);
  }
}

TEST(HandoffIso8601, RoundTrips) {
  const auto t = parseIso8601("2026-12-17T12:00:00Z");
  ASSERT_TRUE(t);
  EXPECT_EQ(t->first, 1797508800);  // date -u -d 2026-12-17T12:00:00Z +%s
  EXPECT_EQ(t->second, 0);
  EXPECT_EQ(formatIso8601(t->first, t->second), "2026-12-17T12:00:00.000000000");
  const auto f = parseIso8601("2024-02-29T23:59:59.123456789");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->second, 123456789);
  EXPECT_EQ(formatIso8601(f->first, f->second), "2024-02-29T23:59:59.123456789");
  EXPECT_EQ(parseIso8601(formatIso8601(f->first, f->second)), f);
  // Fewer fraction digits are tenths, hundredths, ...; beyond 9 digits they are cut.
  EXPECT_EQ(parseIso8601("1970-01-01T00:00:00.5")->second, 500000000);
  EXPECT_EQ(parseIso8601("1970-01-01T00:00:00.1234567899Z")->second, 123456789);
  EXPECT_EQ(parseIso8601("1970-01-01T00:00:00Z")->first, 0);
  // Nanoseconds beyond a second carry (the ccsds-aem epochs are epoch + t).
  EXPECT_EQ(formatIso8601(0, 1500000000), "1970-01-01T00:00:01.500000000");
  EXPECT_EQ(formatIso8601(59, 1000000000), "1970-01-01T00:01:00.000000000");
  // utcNow: milliseconds and Z, and it parses.
  const std::string now = utcNow();
  EXPECT_EQ(now.size(), 24u) << now;
  EXPECT_EQ(now.back(), 'Z');
  EXPECT_TRUE(parseIso8601(now)) << now;
}

TEST(HandoffIso8601, Rejections) {
  for (const char* bad : {"", "2026-12-17", "2026-12-17 12:00:00", "2026-12-17T12:00", "2026-13-01T00:00:00",
                          "2026-00-01T00:00:00", "2026-02-31T00:00:00", "2026-02-29T00:00:00", "2026-12-32T00:00:00",
                          "2026-12-17T24:00:00", "2026-12-17T12:60:00", "2026-12-17T12:00:60", "1969-12-31T23:59:59",
                          "2026-12-17T12:00:00.", "2026-12-17T12:00:00+01:00", "2026-12-17T12:00:00ZZ",
                          "2026-12-17T 1:00:00", "2026-12-17T-1:00:00", "+026-12-17T12:00:00", "2026-1-17T12:00:00",
                          "2026-12-17t12:00:00", "2026-12-17T12:00:00.5x"}) {
    EXPECT_FALSE(parseIso8601(bad)) << bad;
  }
}

}  // namespace
