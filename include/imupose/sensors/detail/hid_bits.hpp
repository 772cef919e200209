// Bit-field access inside HID reports: HID packs fields least-significant bit first, little-endian
// across bytes (HID 1.11 §5.8/§6.2.2.7), so field bit k of a report lives in byte k/8, bit k%8.
// Pure, noexcept and allocation-free: these run on the real-time path for every report.
#pragma once

#include <cstddef>
#include <cstdint>

namespace imupose::detail {

/// Reads `bit_size` (1..32) bits at `bit_offset` of `data` (`size` bytes), zero-extended.
/// Returns false (and leaves `out` untouched) when the field does not fit inside the buffer.
inline bool hid_read_bits(const std::uint8_t* data, std::size_t size, std::uint32_t bit_offset,
                          std::uint32_t bit_size, std::uint32_t& out) noexcept {
  if (bit_size == 0 || bit_size > 32) return false;
  const std::uint64_t end_bit = static_cast<std::uint64_t>(bit_offset) + bit_size;
  if (end_bit > static_cast<std::uint64_t>(size) * 8U) return false;
  const std::size_t first = bit_offset / 8U;
  const std::size_t last = static_cast<std::size_t>((end_bit - 1U) / 8U);
  std::uint64_t acc = 0;
  for (std::size_t i = last + 1; i-- > first;) acc = (acc << 8U) | data[i];
  acc >>= (bit_offset % 8U);
  const std::uint64_t mask = (bit_size == 32) ? 0xFFFFFFFFULL : ((1ULL << bit_size) - 1ULL);
  out = static_cast<std::uint32_t>(acc & mask);
  return true;
}

/// Two's-complement sign extension of the low `bit_size` bits (1..32).
inline std::int32_t hid_sign_extend(std::uint32_t v, std::uint32_t bit_size) noexcept {
  if (bit_size >= 32) return static_cast<std::int32_t>(v);
  const std::uint32_t sign = 1U << (bit_size - 1U);
  const std::uint32_t mask = (1U << bit_size) - 1U;
  v &= mask;
  return static_cast<std::int32_t>(static_cast<std::int64_t>(v ^ sign) - static_cast<std::int64_t>(sign));
}

/// Writes the low `bit_size` (1..32) bits of `value` at `bit_offset`; false when it does not fit.
inline bool hid_write_bits(std::uint8_t* data, std::size_t size, std::uint32_t bit_offset,
                           std::uint32_t bit_size, std::uint32_t value) noexcept {
  if (bit_size == 0 || bit_size > 32) return false;
  const std::uint64_t end_bit = static_cast<std::uint64_t>(bit_offset) + bit_size;
  if (end_bit > static_cast<std::uint64_t>(size) * 8U) return false;
  for (std::uint32_t b = 0; b < bit_size; ++b) {
    const std::uint32_t k = bit_offset + b;
    const auto bit = static_cast<std::uint8_t>(1U << (k % 8U));
    if (((value >> b) & 1U) != 0U) {
      data[k / 8U] = static_cast<std::uint8_t>(data[k / 8U] | bit);
    } else {
      data[k / 8U] = static_cast<std::uint8_t>(data[k / 8U] & static_cast<std::uint8_t>(~bit));
    }
  }
  return true;
}

}  // namespace imupose::detail
