// BNO08x UART-RVC ("Robot Vacuum Cleaner") packet parser and encoder.
//
// In RVC mode the BNO08x streams, at 115200 8N1 and 100 Hz, fixed 19-byte packets (BNO08x datasheet
// section 1.2.2 "UART-RVC"; the same layout as Adafruit's BNO08x_RVC driver):
//
//   offset  size  field
//   0       2     header 0xAA 0xAA
//   2       1     index: 8-bit sequence counter, +1 per packet (gaps = packets lost on the wire)
//   3       2     yaw    int16 little-endian, units 0.01 deg
//   5       2     pitch  int16 LE, 0.01 deg
//   7       2     roll   int16 LE, 0.01 deg
//   9       2     x acceleration int16 LE, mg
//   11      2     y acceleration int16 LE, mg
//   13      2     z acceleration int16 LE, mg
//   15      1     MI (motion intent, reserved in RVC mode)
//   16      1     MR (motion request, reserved in RVC mode)
//   17      1     reserved
//   18      1     checksum = (sum of bytes 2..17) mod 256
//
// The parser is fed byte by byte (or by buffer) and never throws, never allocates: it keeps one
// 19-byte candidate and, when a candidate fails its checksum, rescans the candidate's own bytes for the
// next 0xAA 0xAA so that a real packet that began inside a corrupt one is not lost. Everything
// discarded is counted (skipped bytes, corrupt packets) for the daemon's status message.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "imupose/core/angles.hpp"

namespace imupose {

/// One decoded RVC packet, in the device's integer units.
struct RvcPacket {
  std::uint8_t index = 0;
  std::int16_t yaw_cdeg = 0;    ///< 0.01 degree
  std::int16_t pitch_cdeg = 0;  ///< 0.01 degree
  std::int16_t roll_cdeg = 0;   ///< 0.01 degree
  std::array<std::int16_t, 3> accel_mg{0, 0, 0};
  std::uint8_t mi = 0;
  std::uint8_t mr = 0;
  std::uint8_t reserved = 0;

  /// yaw, pitch, roll in radians (the library's unit).
  [[nodiscard]] Eigen::Vector3d ypr_rad() const noexcept {
    constexpr double kCdegToRad = kPi / 18000.0;
    return {yaw_cdeg * kCdegToRad, pitch_cdeg * kCdegToRad, roll_cdeg * kCdegToRad};
  }
  /// Acceleration in m/s^2 (1 mg = 9.80665e-3 m/s^2).
  [[nodiscard]] Eigen::Vector3d accel_mps2() const noexcept {
    constexpr double kMgToMps2 = 9.80665e-3;
    return {accel_mg[0] * kMgToMps2, accel_mg[1] * kMgToMps2, accel_mg[2] * kMgToMps2};
  }
};

/// Stream statistics of one parser (all monotone).
struct RvcParserCounters {
  std::uint64_t bytes = 0;            ///< bytes fed
  std::uint64_t packets = 0;          ///< packets accepted
  std::uint64_t corrupt_packets = 0;  ///< complete candidates rejected (checksum or out-of-range angle)
  std::uint64_t skipped_bytes = 0;    ///< bytes discarded while looking for a header
  std::uint64_t lost_packets = 0;     ///< gaps in the index counter between accepted packets
};

inline constexpr std::size_t kRvcPacketSize = 19;
inline constexpr std::uint8_t kRvcHeaderByte = 0xAA;

namespace detail {
inline std::uint8_t rvc_checksum(const std::uint8_t* packet) noexcept {
  unsigned sum = 0;
  for (std::size_t i = 2; i < 18; ++i) sum += packet[i];
  return static_cast<std::uint8_t>(sum & 0xFFu);
}
inline std::int16_t rvc_le16(const std::uint8_t* p) noexcept {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0] | (p[1] << 8)));
}
inline void rvc_put_le16(std::uint8_t* p, std::int16_t v) noexcept {
  const auto u = static_cast<std::uint16_t>(v);
  p[0] = static_cast<std::uint8_t>(u & 0xFFu);
  p[1] = static_cast<std::uint8_t>(u >> 8);
}
}  // namespace detail

/// Byte-by-byte RVC parser with resynchronisation. Usage:
///   for each byte b: if (parser.push(b)) use(parser.packet());
class RvcParser {
 public:
  /// Feeds one byte. Returns true when it completed a valid packet (then packet() holds it, until the
  /// next push()).
  bool push(std::uint8_t b) noexcept {
    ++counters_.bytes;
    if (len_ == 0) {
      if (b == kRvcHeaderByte) {
        buf_[len_++] = b;
      } else {
        ++counters_.skipped_bytes;
      }
      return false;
    }
    if (len_ == 1 && b != kRvcHeaderByte) {
      // A lone 0xAA followed by something else: both are garbage.
      counters_.skipped_bytes += 2;
      len_ = 0;
      return false;
    }
    buf_[len_++] = b;
    if (len_ < kRvcPacketSize) return false;
    if (validate()) {
      len_ = 0;
      return true;
    }
    ++counters_.corrupt_packets;
    resync();
    return false;
  }

  /// Feeds a buffer; calls on_packet(const RvcPacket&) for every packet completed. Returns the number
  /// of packets.
  template <typename F>
  std::size_t feed(const std::uint8_t* data, std::size_t n, F&& on_packet) noexcept {
    std::size_t packets = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (push(data[i])) {
        ++packets;
        on_packet(packet_);
      }
    }
    return packets;
  }

  [[nodiscard]] const RvcPacket& packet() const noexcept { return packet_; }
  [[nodiscard]] const RvcParserCounters& counters() const noexcept { return counters_; }
  /// Bytes held in the current (incomplete) candidate.
  [[nodiscard]] std::size_t pending() const noexcept { return len_; }

  /// Drops a partial candidate (e.g. after the transport was re-opened) and forgets the index, so the
  /// gap across a reconnect is not counted as lost packets. Counters are kept.
  void reset() noexcept {
    counters_.skipped_bytes += len_;
    len_ = 0;
    have_index_ = false;
  }

 private:
  bool validate() noexcept {
    if (detail::rvc_checksum(buf_.data()) != buf_[18]) return false;
    RvcPacket p;
    p.index = buf_[2];
    p.yaw_cdeg = detail::rvc_le16(&buf_[3]);
    p.pitch_cdeg = detail::rvc_le16(&buf_[5]);
    p.roll_cdeg = detail::rvc_le16(&buf_[7]);
    for (int i = 0; i < 3; ++i) p.accel_mg[static_cast<std::size_t>(i)] = detail::rvc_le16(&buf_[9 + 2 * i]);
    p.mi = buf_[15];
    p.mr = buf_[16];
    p.reserved = buf_[17];
    // The datasheet's ranges: yaw and roll in [-180, 180], pitch in [-90, 90]. A checksum is only 8
    // bits, so about 1 in 256 corrupt candidates passes it; the range check rejects most of those.
    if (std::abs(p.yaw_cdeg) > 18000 || std::abs(p.pitch_cdeg) > 9000 || std::abs(p.roll_cdeg) > 18000)
      return false;
    if (have_index_) counters_.lost_packets += static_cast<std::uint8_t>(p.index - last_index_ - 1);
    last_index_ = p.index;
    have_index_ = true;
    packet_ = p;
    ++counters_.packets;
    return true;
  }

  // The full candidate failed: find the next header inside it (offset >= 1) and keep the bytes from
  // there, since a real packet may have started inside the corrupt one.
  void resync() noexcept {
    std::size_t p = 1;
    for (; p < len_; ++p) {
      if (buf_[p] != kRvcHeaderByte) continue;
      if (p + 1 == len_ || buf_[p + 1] == kRvcHeaderByte) break;
    }
    counters_.skipped_bytes += p;
    const std::size_t keep = len_ - p;
    for (std::size_t i = 0; i < keep; ++i) buf_[i] = buf_[p + i];
    len_ = keep;
  }

  std::array<std::uint8_t, kRvcPacketSize> buf_{};
  std::size_t len_ = 0;
  RvcPacket packet_{};
  RvcParserCounters counters_{};
  std::uint8_t last_index_ = 0;
  bool have_index_ = false;
};

/// Encodes one packet exactly as a BNO08x sends it (tests, pty stream synthesis, firmware authors).
inline std::array<std::uint8_t, kRvcPacketSize> encode_rvc(const RvcPacket& p) noexcept {
  std::array<std::uint8_t, kRvcPacketSize> out{};
  out[0] = kRvcHeaderByte;
  out[1] = kRvcHeaderByte;
  out[2] = p.index;
  detail::rvc_put_le16(&out[3], p.yaw_cdeg);
  detail::rvc_put_le16(&out[5], p.pitch_cdeg);
  detail::rvc_put_le16(&out[7], p.roll_cdeg);
  for (int i = 0; i < 3; ++i) detail::rvc_put_le16(&out[9 + 2 * i], p.accel_mg[static_cast<std::size_t>(i)]);
  out[15] = p.mi;
  out[16] = p.mr;
  out[17] = p.reserved;
  out[18] = detail::rvc_checksum(out.data());
  return out;
}

/// Builds a packet from radians: angles are wrapped to (-pi, pi] (pitch clamped to [-pi/2, pi/2]) and
/// rounded to the device's 0.01 deg resolution, as the sensor itself quantises them.
inline RvcPacket make_rvc_packet(
    std::uint8_t index, const Eigen::Ref<const Eigen::Vector3d>& ypr_rad,
    const Eigen::Ref<const Eigen::Vector3d>& accel_mps2 = Eigen::Vector3d(0, 0, 9.80665)) noexcept {
  constexpr double kRadToCdeg = 18000.0 / kPi;
  auto wrap = [](double a) {
    if (!std::isfinite(a)) return 0.0;
    a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
    return a;
  };
  auto to_cdeg = [](double a, long limit) {
    long v = std::lround(a * kRadToCdeg);
    if (v > limit) v = limit;
    if (v < -limit) v = -limit;
    return static_cast<std::int16_t>(v);
  };
  auto to_mg = [](double a) {
    if (!std::isfinite(a)) return std::int16_t{0};
    double v = std::round(a / 9.80665e-3);
    if (v > 32767.0) v = 32767.0;
    if (v < -32768.0) v = -32768.0;
    return static_cast<std::int16_t>(v);
  };
  RvcPacket p;
  p.index = index;
  p.yaw_cdeg = to_cdeg(wrap(ypr_rad[0]), 18000);
  p.pitch_cdeg = to_cdeg(wrap(ypr_rad[1]), 9000);
  p.roll_cdeg = to_cdeg(wrap(ypr_rad[2]), 18000);
  for (int i = 0; i < 3; ++i) p.accel_mg[static_cast<std::size_t>(i)] = to_mg(accel_mps2[i]);
  return p;
}

}  // namespace imupose
