// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, init 0xFFFFFFFF, final xor 0xFFFFFFFF), the
// checksum of zlib, PNG and Ethernet, so any reader can verify model-file sections with a stock routine.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace imupose::detail {

constexpr std::array<std::uint32_t, 256> make_crc32_table() noexcept {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) {
      c = (c & 1U) != 0U ? 0xEDB88320U ^ (c >> 1U) : c >> 1U;
    }
    table[i] = c;
  }
  return table;
}

inline constexpr std::array<std::uint32_t, 256> kCrc32Table = make_crc32_table();

/// Continues a CRC-32 over more bytes: crc32(b, crc32(a)) == crc32(a ++ b). Start with crc = 0.
inline std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0) noexcept {
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) {
    crc = kCrc32Table[(crc ^ bytes[i]) & 0xFFU] ^ (crc >> 8U);
  }
  return ~crc;
}

}  // namespace imupose::detail
