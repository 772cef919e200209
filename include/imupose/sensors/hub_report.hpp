// The "body hub" HID input report: one report carries the orientation of every body site the hub
// serves (v1: up to 8, the shipped descriptor declares 4), so a 4-sensor suit needs one USB interface
// and the host sees all sites from one instant. Firmware-facing specification: docs/hid-hub-report.md.
//
// Wire layout, version 1 (all multi-byte fields little-endian; offsets include the report-id byte,
// which hidraw delivers as byte 0 because the hub descriptor uses report ids):
//   0        u8      report id = 0x21
//   1        u8      version = 1
//   2        u8      site count N (1..8), must equal what the descriptor's report length implies
//   3        u8      flags: bit0 = hub clock restarted since the previous report; bits 1-7 zero
//   4        u16     sequence: +1 per report, wraps at 65536 (gaps count lost reports)
//   6+14k    u32     site k: sample timestamp, hub clock, microseconds (free-running, wraps every 2^32 µs)
//   10+14k   i16×4   site k: orientation quaternion w, x, y, z in Q14 (16384 = 1.0), sensor → world
//   18+14k   u8      site k: status bits (kHubSite*)
//   19+14k   u8      site k: reserved, 0
//   6+14N    u16     CRC-16/CCITT-FALSE over bytes 0 .. 5+14N (report id included)
// With N = 4 the report is 64 bytes: one full-speed interrupt packet.
//
// The encoder is for tests and as the firmware authors' reference; the decoder never throws, never
// allocates, and counts what it rejects.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "imupose/sensors/detail/crc16.hpp"

namespace imupose {

namespace hub {
inline constexpr std::uint8_t kReportId = 0x21;        ///< input report: the samples
inline constexpr std::uint8_t kConfigReportId = 0x22;  ///< feature report: interval + power
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kMaxSites = 8;
inline constexpr std::size_t kHeaderBytes = 6;
inline constexpr std::size_t kSiteBytes = 14;
inline constexpr std::size_t kCrcBytes = 2;
inline constexpr std::size_t kConfigBytes = 7;       ///< id, u32 interval_us, u8 power, u8 reserved
inline constexpr std::uint16_t kUsagePage = 0xFF00;  ///< vendor-defined page of the hub's collection
inline constexpr std::uint16_t kUsage = 0x01;
inline constexpr double kQ14 = 16384.0;

/// Site status bits.
inline constexpr std::uint8_t kSitePresent = 1U << 0U;     ///< a sensor is connected on this channel
inline constexpr std::uint8_t kSiteFresh = 1U << 1U;       ///< a new sample since the previous report
inline constexpr std::uint8_t kSiteError = 1U << 2U;       ///< sensor fault: the sample is not valid
inline constexpr std::uint8_t kSiteCalibrated = 1U << 3U;  ///< the sensor's fusion reports calibrated
inline constexpr std::uint8_t kSiteAccuracyShift = 4U;     ///< bits 4-5: accuracy 0 (unreliable) .. 3 (high)
inline constexpr std::uint8_t kSiteAccuracyMask = 0x30U;
/// Header flags.
inline constexpr std::uint8_t kFlagClockRestart = 1U << 0U;

constexpr std::size_t report_size(std::size_t sites) noexcept {
  return kHeaderBytes + kSiteBytes * sites + kCrcBytes;
}
/// N of a report of `bytes` bytes (6 + 14 N + 2, N >= 1), or 0 when no N gives that size.
constexpr std::size_t sites_in_report(std::size_t bytes) noexcept {
  if (bytes < report_size(1) || (bytes - kHeaderBytes - kCrcBytes) % kSiteBytes != 0) return 0;
  return (bytes - kHeaderBytes - kCrcBytes) / kSiteBytes;
}
}  // namespace hub

struct HubSite {
  std::uint32_t timestamp_us = 0;                   ///< hub clock
  std::array<std::int16_t, 4> q14{16384, 0, 0, 0};  ///< w, x, y, z in Q14
  std::uint8_t status = 0;

  /// True when the sample may be used: present, fresh and not in error.
  [[nodiscard]] bool usable() const noexcept {
    return (status & (hub::kSitePresent | hub::kSiteFresh | hub::kSiteError)) ==
           (hub::kSitePresent | hub::kSiteFresh);
  }
  [[nodiscard]] int accuracy() const noexcept {
    return (status & hub::kSiteAccuracyMask) >> hub::kSiteAccuracyShift;
  }
  /// Sets the quaternion (w, x, y, z) rounding to Q14; values are clamped to [-2, 2).
  void set_quaternion(double w, double x, double y, double z) noexcept {
    const double v[4] = {w, x, y, z};
    for (int i = 0; i < 4; ++i) {
      const double s = std::round(std::clamp(v[i], -2.0, 32767.0 / hub::kQ14) * hub::kQ14);
      q14[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(s);
    }
  }
  /// Yaw, pitch, roll (Z-Y'-X'', radians); false for a zero quaternion.
  bool ypr(Eigen::Vector3d& out) const noexcept {
    const Eigen::Quaterniond q(q14[0] / hub::kQ14, q14[1] / hub::kQ14, q14[2] / hub::kQ14,
                               q14[3] / hub::kQ14);
    if (!(q.squaredNorm() > 1e-6)) return false;
    out = quaternion_to_ypr(q);
    return true;
  }
};

struct HubReport {
  std::uint8_t version = hub::kVersion;
  std::uint8_t flags = 0;
  std::uint16_t sequence = 0;
  std::uint8_t site_count = 0;
  std::array<HubSite, hub::kMaxSites> sites{};
};

/// Encodes `r` into `out` (capacity `cap`); returns the bytes written, 0 if site_count is not 1..8 or
/// `cap` is too small.
inline std::size_t encode_hub_report(const HubReport& r, std::uint8_t* out, std::size_t cap) noexcept {
  if (r.site_count == 0 || r.site_count > hub::kMaxSites) return 0;
  const std::size_t n = hub::report_size(r.site_count);
  if (cap < n) return 0;
  auto put16 = [&](std::size_t at, std::uint16_t v) {
    out[at] = static_cast<std::uint8_t>(v & 0xFFU);
    out[at + 1] = static_cast<std::uint8_t>(v >> 8U);
  };
  out[0] = hub::kReportId;
  out[1] = r.version;
  out[2] = r.site_count;
  out[3] = r.flags;
  put16(4, r.sequence);
  for (std::size_t k = 0; k < r.site_count; ++k) {
    const HubSite& s = r.sites[k];
    const std::size_t b = hub::kHeaderBytes + hub::kSiteBytes * k;
    for (std::size_t i = 0; i < 4; ++i)
      out[b + i] = static_cast<std::uint8_t>((s.timestamp_us >> (8U * i)) & 0xFFU);
    for (std::size_t i = 0; i < 4; ++i) put16(b + 4 + 2 * i, static_cast<std::uint16_t>(s.q14[i]));
    out[b + 12] = s.status;
    out[b + 13] = 0;
  }
  const std::size_t crc_at = n - hub::kCrcBytes;
  put16(crc_at, detail::crc16_ccitt_false(out, crc_at));
  return n;
}

/// Convenience for tests: throws InvalidArgument when site_count is not 1..8.
inline std::vector<std::uint8_t> encode_hub_report(const HubReport& r) {
  if (r.site_count == 0 || r.site_count > hub::kMaxSites)
    throw InvalidArgument("hub report: site_count " + std::to_string(r.site_count) + " (expected 1..8)");
  std::vector<std::uint8_t> out(hub::report_size(r.site_count));
  encode_hub_report(r, out.data(), out.size());
  return out;
}

/// Feature report 0x22: u32 LE report interval in microseconds (0 = keep), u8 power (1 streaming,
/// 0 sensors asleep), u8 reserved.
inline std::array<std::uint8_t, hub::kConfigBytes> encode_hub_config(std::uint32_t interval_us,
                                                                     bool power_on) noexcept {
  return {hub::kConfigReportId,
          static_cast<std::uint8_t>(interval_us & 0xFFU),
          static_cast<std::uint8_t>((interval_us >> 8U) & 0xFFU),
          static_cast<std::uint8_t>((interval_us >> 16U) & 0xFFU),
          static_cast<std::uint8_t>(interval_us >> 24U),
          static_cast<std::uint8_t>(power_on ? 1 : 0),
          0};
}

struct HubDecoderCounters {
  std::uint64_t reports = 0;            ///< accepted
  std::uint64_t length_errors = 0;      ///< length does not match 6 + 14 N + 2 (or below the header)
  std::uint64_t report_id_errors = 0;   ///< first byte is not 0x21
  std::uint64_t version_errors = 0;     ///< unknown version
  std::uint64_t site_count_errors = 0;  ///< N is 0 or above 8
  std::uint64_t crc_errors = 0;
  std::uint64_t lost_reports = 0;  ///< sum of sequence gaps between accepted reports
  [[nodiscard]] std::uint64_t rejected() const noexcept {
    return length_errors + report_id_errors + version_errors + site_count_errors + crc_errors;
  }
};

class HubDecoder {
 public:
  /// Decodes one report as hidraw delivers it (report id first). Returns false and counts the reason
  /// for anything that is not a valid v1 report; `out` is only written on success.
  bool decode(const std::uint8_t* data, std::size_t size, HubReport& out) noexcept {
    if (size < hub::kHeaderBytes + hub::kCrcBytes) {
      ++c_.length_errors;
      return false;
    }
    if (data[0] != hub::kReportId) {
      ++c_.report_id_errors;
      return false;
    }
    if (data[1] != hub::kVersion) {
      ++c_.version_errors;
      return false;
    }
    const std::size_t n = data[2];
    if (n == 0 || n > hub::kMaxSites) {
      ++c_.site_count_errors;
      return false;
    }
    if (size != hub::report_size(n)) {
      ++c_.length_errors;
      return false;
    }
    const std::size_t crc_at = size - hub::kCrcBytes;
    const auto stored = static_cast<std::uint16_t>(data[crc_at] | (data[crc_at + 1] << 8U));
    if (detail::crc16_ccitt_false(data, crc_at) != stored) {
      ++c_.crc_errors;
      return false;
    }
    auto get16 = [&](std::size_t at) { return static_cast<std::uint16_t>(data[at] | (data[at + 1] << 8U)); };
    out.version = data[1];
    out.site_count = static_cast<std::uint8_t>(n);
    out.flags = data[3];
    out.sequence = get16(4);
    for (std::size_t k = 0; k < n; ++k) {
      HubSite& s = out.sites[k];
      const std::size_t b = hub::kHeaderBytes + hub::kSiteBytes * k;
      s.timestamp_us = static_cast<std::uint32_t>(data[b]) | (static_cast<std::uint32_t>(data[b + 1]) << 8U) |
                       (static_cast<std::uint32_t>(data[b + 2]) << 16U) |
                       (static_cast<std::uint32_t>(data[b + 3]) << 24U);
      for (std::size_t i = 0; i < 4; ++i) s.q14[i] = static_cast<std::int16_t>(get16(b + 4 + 2 * i));
      s.status = data[b + 12];
    }
    for (std::size_t k = n; k < hub::kMaxSites; ++k) out.sites[k] = HubSite{};
    if (have_sequence_) c_.lost_reports += static_cast<std::uint16_t>(out.sequence - last_sequence_ - 1U);
    have_sequence_ = true;
    last_sequence_ = out.sequence;
    ++c_.reports;
    return true;
  }
  bool decode(const std::vector<std::uint8_t>& bytes, HubReport& out) noexcept {
    return decode(bytes.data(), bytes.size(), out);
  }
  /// Forget the last sequence number (after a reconnect the hub's sequence restarts).
  void reset_sequence() noexcept { have_sequence_ = false; }
  [[nodiscard]] const HubDecoderCounters& counters() const noexcept { return c_; }

 private:
  HubDecoderCounters c_;
  bool have_sequence_ = false;
  std::uint16_t last_sequence_ = 0;
};

/// Host receive time → per-site sample time. The firmware sends a report right after its newest sample,
/// so the newest present site's timestamp is taken as "now" (host receive time `host_us`) and every
/// other site is dated by its hub-clock difference to it (uint32 arithmetic, so clock wraps are harmless).
inline std::int64_t hub_site_utime(const HubReport& r, std::size_t site, std::int64_t host_us) noexcept {
  std::uint32_t newest = r.sites[site].timestamp_us;
  for (std::size_t k = 0; k < r.site_count; ++k) {
    if ((r.sites[k].status & hub::kSitePresent) == 0U) continue;
    const auto ahead = static_cast<std::int32_t>(r.sites[k].timestamp_us - newest);
    if (ahead > 0) newest = r.sites[k].timestamp_us;
  }
  const auto age = static_cast<std::int32_t>(newest - r.sites[site].timestamp_us);
  return host_us - age;
}

/// The HID report descriptor of a hub with `sites` (1..8) sites: vendor page 0xFF00, usage 0x01,
/// application collection; input report 0x21 (the samples, opaque bytes), feature report 0x22 (config).
inline std::vector<std::uint8_t> hub_report_descriptor(std::size_t sites = 4) {
  if (sites == 0 || sites > hub::kMaxSites)
    throw InvalidArgument("hub descriptor: sites " + std::to_string(sites) + " (expected 1..8)");
  const auto in_count = static_cast<std::uint8_t>(hub::report_size(sites) - 1U);  // bytes after the id
  return {0x06, 0x00,
          0xFF,                  // Usage Page (Vendor Defined 0xFF00)
          0x09, 0x01,            // Usage (0x01: body hub)
          0xA1, 0x01,            // Collection (Application)
          0x85, hub::kReportId,  //   Report ID (0x21)
          0x09, 0x02,            //   Usage (0x02: hub samples)
          0x15, 0x00,            //   Logical Minimum (0)
          0x26, 0xFF,
          0x00,                        //   Logical Maximum (255)
          0x75, 0x08,                  //   Report Size (8)
          0x95, in_count,              //   Report Count (bytes after the report id)
          0x81, 0x02,                  //   Input (Data, Variable, Absolute)
          0x85, hub::kConfigReportId,  //   Report ID (0x22)
          0x09, 0x03,                  //   Usage (0x03: hub configuration)
          0x95, static_cast<std::uint8_t>(hub::kConfigBytes - 1U),  //   Report Count (6)
          0xB1, 0x02,                                               //   Feature (Data, Variable, Absolute)
          0xC0};                                                    // End Collection
}

}  // namespace imupose
