// CRC-16/CCITT-FALSE (a.k.a. CRC-16/IBM-3740): polynomial 0x1021, initial value 0xFFFF, no input or
// output reflection, no final xor; check value over the ASCII bytes "123456789" is 0x29B1. Chosen for
// the body-hub report because every MCU vendor library and most firmware CRC peripherals provide it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace imupose::detail {

constexpr std::array<std::uint16_t, 256> make_crc16_ccitt_table() noexcept {
  std::array<std::uint16_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i << 8U;
    for (int k = 0; k < 8; ++k) c = (c & 0x8000U) != 0U ? (c << 1U) ^ 0x1021U : c << 1U;
    table[i] = static_cast<std::uint16_t>(c & 0xFFFFU);
  }
  return table;
}

inline constexpr std::array<std::uint16_t, 256> kCrc16CcittTable = make_crc16_ccitt_table();

/// CRC-16/CCITT-FALSE of `size` bytes; pass a previous result as `crc` to continue over more bytes.
inline std::uint16_t crc16_ccitt_false(const void* data, std::size_t size,
                                       std::uint16_t crc = 0xFFFF) noexcept {
  const auto* p = static_cast<const std::uint8_t*>(data);
  for (std::size_t i = 0; i < size; ++i)
    crc = static_cast<std::uint16_t>((crc << 8U) ^ kCrc16CcittTable[((crc >> 8U) ^ p[i]) & 0xFFU]);
  return crc;
}

}  // namespace imupose::detail
