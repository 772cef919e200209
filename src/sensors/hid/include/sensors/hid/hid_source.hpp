// HID orientation input for poseserver through hidapi (hidraw backend), for two device kinds:
//
//  (a) HID Sensor Usage Tables devices (usage page 0x20): an Inclinometer 3D or a Device Orientation
//      collection (quaternion, rotation matrix or tilt X/Y/Z), located by parsing the report
//      descriptor; one body site.
//  (b) the imupose body hub (hub_report.hpp, docs/hid-hub-report.md): all sites in one report; hub
//      channel k feeds the k-th configured site; a report's samples are appended oldest first.
//
// open(): enumerate, select exactly one device (DeviceError when none or several match), read and
// parse its report descriptor (sysfs; injectable), open the ENUMERATED path, configure it through
// feature reports (sensor: report interval, power state D0, reporting state "all events"; hub: config
// report 0x22). read_available(): hid_read_timeout(…, 0) until empty or a per-call cap, so it never
// blocks the daemon's loop. hidapi exposes no file descriptor, so the source opens the enumerated
// hidraw node a second time, read-only and non-blocking, only as the loop's wake-up: hidraw hands every
// report to every open file, so this fd turns readable with each report; read_available() drains it,
// then reads the reports through hidapi (a report racing the drain is read by one of the two next
// rounds, never lost). Without such a node (other backends, the tests' fake) fd() is -1 and the loop
// polls every poll_timeout_ms() instead. A report whose id the
// descriptor does not declare or whose length differs from the declared one is counted in
// corrupt_packets and skipped; a read error closes the handle and sets kLost (the daemon re-opens with
// backoff; counters.reconnects counts successful re-opens).
//
// Angles → SiteSample.ypr (Z-Y'-X'' intrinsic, radians): read_hid_orientation() (imupose/sensors/
// hid_orientation.hpp) from the representation the descriptor offers, quaternion before rotation matrix
// before tilt; `quaternion_order: wxyz` and `tilt_axes: windows` adapt it to firmware conventions.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "imupose/sensors/hid_descriptor.hpp"
#include "imupose/sensors/hid_orientation.hpp"
#include "imupose/sensors/hub_report.hpp"
#include "sensors/clock.hpp"
#include "sensors/hid/hid_devices.hpp"
#include "sensors/sensor_source.hpp"

struct hid_device_;

namespace imupose::sensors::hid {

enum class HidDeviceKind { kAuto, kSensor, kHub };

struct HidSourceConfig {
  HidSelector selector;
  HidDeviceKind kind = HidDeviceKind::kAuto;  ///< auto: hub when the top-level usage is 0xFF00:0x01
  /// Sensor: sites[0] is the body site. Hub: hub channel k → site index sites[k] (-1: ignore channel).
  std::vector<int> sites;
  double report_interval_ms = 10.0;  ///< written to the device; 0 leaves the device's setting
  bool power_on = true;              ///< sensor: power state D0 + reporting all events; hub: streaming
  bool quaternion_wxyz = false;      ///< the device sends W first (not the HID order X, Y, Z, W)
  bool tilt_windows_axes = false;    ///< tilt X = pitch, tilt Y = roll (see the header comment)
  int sensor_index = 0;              ///< which orientation collection when the descriptor has several
  int poll_timeout_ms = 2;           ///< polling interval when there is no wake-up fd
  int max_reports_per_call = 64;
  /// Opens the wake-up fd for an enumerated device path (-1: none, poll instead). Empty: the default,
  /// which opens /dev/hidraw* paths O_RDONLY | O_NONBLOCK and gives -1 for anything else.
  std::function<int(const std::string& path)> wakeup_fd_opener;
  const Clock* clock = nullptr;        ///< receive timestamps; nullptr: SystemClock
  DescriptorReader descriptor_reader;  ///< empty: default_descriptor_reader()
};

/// What open() found (for logs and tests).
struct HidOpenInfo {
  HidDeviceEntry device;
  HidDeviceKind kind = HidDeviceKind::kSensor;
  HidSensorLayout sensor;           ///< kind == kSensor
  std::size_t hub_report_size = 0;  ///< kind == kHub: input report bytes incl. id
  std::size_t hub_sites = 0;
  bool configured = false;  ///< the configuration feature report was accepted
};

class HidSource final : public SensorSource {
 public:
  explicit HidSource(HidSourceConfig config);
  ~HidSource() override;

  [[nodiscard]] std::string name() const override;
  void open() override;
  void close() noexcept override;
  [[nodiscard]] SourceState state() const noexcept override { return state_; }
  [[nodiscard]] int fd() const noexcept override { return wake_fd_; }
  [[nodiscard]] int poll_timeout_ms() const noexcept override {
    return wake_fd_ >= 0 ? -1 : config_.poll_timeout_ms;
  }
  void read_available(std::vector<SiteSample>& out) noexcept override;
  [[nodiscard]] SourceCounters counters() const noexcept override { return counters_; }

  [[nodiscard]] const HidOpenInfo& open_info() const noexcept { return info_; }
  [[nodiscard]] const HubDecoderCounters& hub_counters() const noexcept { return hub_decoder_.counters(); }
  [[nodiscard]] const HidSourceConfig& config() const noexcept { return config_; }

 private:
  void configure_sensor();
  void configure_hub();
  void handle_sensor_report(const std::uint8_t* data, std::size_t n, std::int64_t now,
                            std::vector<SiteSample>& out) noexcept;
  void handle_hub_report(const std::uint8_t* data, std::size_t n, std::int64_t now,
                         std::vector<SiteSample>& out) noexcept;
  [[nodiscard]] std::int64_t now_us() const noexcept;

  HidSourceConfig config_;
  hid_device_* dev_ = nullptr;
  int wake_fd_ = -1;  // readable when the device has sent a report (see the header comment)
  SourceState state_ = SourceState::kClosed;
  bool was_lost_ = false;
  HidOpenInfo info_;
  HidDescriptor descriptor_;
  HidOrientationOptions orientation_options_;
  HubDecoder hub_decoder_;
  HubReport hub_report_;
  SourceCounters counters_;
  std::array<std::uint8_t, 4096> buf_{};
};

/// Parses a HID sensor entry of poseserver's config (keys flattened to text, as SourceSpec::params
/// holds them; `site_indices` are the entry's sites resolved to model site indices, -1 for a skipped
/// hub channel; `key` is SourceSpec::origin). Throws FormatError "<key>.<name>: ..." on bad values.
/// Keys: kind (auto|sensor|hub), vid, pid, usage_page, usage (hex: 0x045e, or decimal as the YAML reader
/// gives unquoted 0x numbers), serial, interface, path, report_interval_ms, power (on|off),
/// quaternion_order (xyzw|wxyz), tilt_axes (xyz|windows), sensor_index, poll_timeout_ms.
HidSourceConfig hid_config_from_params(const std::map<std::string, std::string>& params,
                                       std::vector<int> site_indices, const std::string& key);

}  // namespace imupose::sensors::hid
