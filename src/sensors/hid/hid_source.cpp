#include "sensors/hid/hid_source.hpp"

#include <hidapi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include "imupose/core/error.hpp"
#include "imupose/sensors/hid_orientation.hpp"

namespace imupose::sensors::hid {
namespace {

std::string utf8_error(hid_device* dev) {
  const wchar_t* w = hid_error(dev);
  std::string out;
  if (w == nullptr) return "unknown hidapi error";
  for (; *w != L'\0'; ++w) out.push_back(static_cast<unsigned>(*w) < 0x80U ? static_cast<char>(*w) : '?');
  return out;
}

}  // namespace

HidSource::HidSource(HidSourceConfig config) : config_(std::move(config)) {
  orientation_options_.quaternion_wxyz = config_.quaternion_wxyz;
  orientation_options_.tilt_windows_axes = config_.tilt_windows_axes;
  if (config_.sites.empty())
    throw InvalidArgument("HID source " + config_.selector.describe() + ": no site configured");
  if (config_.kind == HidDeviceKind::kSensor && config_.sites.size() != 1)
    throw InvalidArgument("HID sensor source " + config_.selector.describe() +
                          ": a HID sensor serves exactly one site");
  if (config_.sites.size() > hub::kMaxSites)
    throw InvalidArgument("HID source " + config_.selector.describe() + ": at most 8 sites");
  if (!config_.descriptor_reader) config_.descriptor_reader = default_descriptor_reader();
  if (config_.max_reports_per_call < 1) config_.max_reports_per_call = 1;
}

HidSource::~HidSource() {
  close();
}

std::string HidSource::name() const {
  std::string n = "hid:" + config_.selector.describe();
  if (!info_.device.path.empty()) n += "@" + info_.device.path;
  return n;
}

std::int64_t HidSource::now_us() const noexcept {
  return config_.clock != nullptr ? config_.clock->now_us() : SystemClock::instance().now_us();
}

namespace {
int default_wakeup_fd(const std::string& path) {
  if (path.rfind("/dev/hidraw", 0) != 0) return -1;
  return ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
}
}  // namespace

void HidSource::open() {
  close();
  const auto all = enumerate_hid_devices();
  // hidapi 0.13 lists one entry per top-level collection, all with the same hidraw path: one device.
  std::vector<HidDeviceEntry> matches;
  for (const auto& m : select_hid_devices(config_.selector, all)) {
    bool seen = false;
    for (const auto& k : matches) seen = seen || k.path == m.path;
    if (!seen) matches.push_back(m);
  }
  if (matches.empty())
    throw DeviceError("HID source " + config_.selector.describe() + ": no enumerated device matches (" +
                      std::to_string(all.size()) + " HID interfaces present; see poseserver --list-devices)");
  if (matches.size() > 1) {
    std::string paths;
    for (const auto& m : matches) paths += (paths.empty() ? "" : ", ") + m.path;
    throw DeviceError("HID source " + config_.selector.describe() + ": " + std::to_string(matches.size()) +
                      " devices match (" + paths + "); add serial, interface or usage to the selector");
  }
  HidOpenInfo info;
  info.device = matches.front();
  const std::string where = "HID device " + info.device.path + " (" + config_.selector.describe() + ")";
  try {
    descriptor_ = HidDescriptor::parse(config_.descriptor_reader(info.device.path));
  } catch (const FormatError& e) {
    throw DeviceError(where + ": " + e.what());
  }
  const bool hub = is_hub_descriptor(descriptor_);
  if (config_.kind == HidDeviceKind::kHub && !hub)
    throw DeviceError(
        where + ": not an imupose body hub (expected top-level usage 0xff00:0x0001 with input report 0x21)");
  if (hub && config_.kind != HidDeviceKind::kSensor) {
    info.kind = HidDeviceKind::kHub;
    const auto* r = descriptor_.find_report(HidReportKind::kInput, hub::kReportId);
    info.hub_report_size = r != nullptr ? r->wire_size(descriptor_.uses_report_ids()) : 0;
    info.hub_sites = hub::sites_in_report(info.hub_report_size);
    if (info.hub_sites == 0)
      throw DeviceError(where + ": hub input report of " + std::to_string(info.hub_report_size) +
                        " bytes is not 6 + 14 N + 2");
    if (config_.sites.size() > info.hub_sites)
      throw DeviceError(where + ": hub reports " + std::to_string(info.hub_sites) + " sites, config maps " +
                        std::to_string(config_.sites.size()));
  } else {
    if (config_.sites.size() != 1)
      throw DeviceError(where + ": a HID sensor serves exactly one site, config gives " +
                        std::to_string(config_.sites.size()));
    const HidOrientationSearch search = search_hid_orientation_sensors(descriptor_);
    const auto& sensors = search.sensors;
    if (sensors.empty()) {
      std::string why;
      for (const auto& r : search.refusals) why += "; " + r;
      throw DeviceError(where + ": its report descriptor has no usable Inclinometer 3D (0x20:0x0086) or " +
                        "Device Orientation (0x20:0x008A) collection" +
                        (why.empty() ? std::string(" (it declares neither)") : why));
    }
    if (config_.sensor_index < 0 || static_cast<std::size_t>(config_.sensor_index) >= sensors.size())
      throw DeviceError(where + ": sensor_index " + std::to_string(config_.sensor_index) +
                        " but the descriptor has " + std::to_string(sensors.size()) + " orientation sensors");
    info.kind = HidDeviceKind::kSensor;
    info.sensor = sensors[static_cast<std::size_t>(config_.sensor_index)];
  }
  // Only the path just enumerated (hidapi 0.13.1 crashes on anything else).
  dev_ = hid_open_path(info.device.path.c_str());
  if (dev_ == nullptr) throw DeviceError(where + ": hid_open_path failed: " + utf8_error(nullptr));
  info_ = info;
  try {
    if (info_.kind == HidDeviceKind::kHub) {
      configure_hub();
    } else {
      configure_sensor();
    }
  } catch (...) {
    close();
    throw;
  }
  hub_decoder_.reset_sequence();
  wake_fd_ = config_.wakeup_fd_opener ? config_.wakeup_fd_opener(info_.device.path)
                                      : default_wakeup_fd(info_.device.path);
  state_ = SourceState::kOpen;
  if (was_lost_) {
    ++counters_.reconnects;
    was_lost_ = false;
  }
}

void HidSource::configure_sensor() {
  const HidSensorLayout& s = info_.sensor;
  if (s.feature_wire_size == 0) return;  // the device declares no properties to set
  // hidapi's feature-report buffers always start with the report id (0 when the descriptor uses none),
  // whereas hidraw's wire size counts that byte only when ids are used.
  const std::size_t data_bytes = s.feature_wire_size - (descriptor_.uses_report_ids() ? 1U : 0U);
  std::vector<std::uint8_t> rep{s.feature_report_id};
  rep.resize(1 + data_bytes, 0);
  // Read-modify-write: keep properties we do not touch (sensitivity, connection type) as the device has them.
  std::vector<std::uint8_t> cur{s.feature_report_id};
  cur.resize(rep.size() + 1, 0);
  const int got = hid_get_feature_report(dev_, cur.data(), cur.size());
  if (got == static_cast<int>(rep.size()) && cur[0] == rep[0])
    std::memcpy(rep.data(), cur.data(), rep.size());
  std::uint8_t* data = rep.data() + 1;
  const std::size_t size = data_bytes;
  if (s.report_interval.valid() && config_.report_interval_ms > 0) {
    const double raw = std::round(config_.report_interval_ms / s.report_interval.scale());
    const auto clamped =
        static_cast<std::int64_t>(std::clamp(raw, static_cast<double>(s.report_interval.logical_min),
                                             static_cast<double>(s.report_interval.logical_max)));
    s.report_interval.write_raw(data, size, clamped);
  }
  if (config_.power_on) {
    if (s.power_full.valid()) s.power_full.where.write_raw(data, size, s.power_full.value);
    if (s.report_all.valid()) s.report_all.where.write_raw(data, size, s.report_all.value);
  }
  if (hid_send_feature_report(dev_, rep.data(), rep.size()) < 0)
    throw DeviceError("HID device " + info_.device.path +
                      ": setting report interval/power state (feature report " +
                      std::to_string(s.feature_report_id) + ") failed: " + utf8_error(dev_));
  info_.configured = true;
}

void HidSource::configure_hub() {
  if (descriptor_.find_report(HidReportKind::kFeature, hub::kConfigReportId) == nullptr) return;
  const auto interval_us =
      static_cast<std::uint32_t>(std::clamp(config_.report_interval_ms * 1000.0, 0.0, 4.0e9));
  const auto rep = encode_hub_config(interval_us, config_.power_on);
  if (hid_send_feature_report(dev_, rep.data(), rep.size()) < 0)
    throw DeviceError("HID hub " + info_.device.path +
                      ": config feature report 0x22 failed: " + utf8_error(dev_));
  info_.configured = true;
}

void HidSource::close() noexcept {
  if (dev_ != nullptr) {
    hid_close(dev_);
    dev_ = nullptr;
  }
  if (wake_fd_ >= 0) ::close(wake_fd_);
  wake_fd_ = -1;
  // Also after a loss: the daemon closes a lost source and re-opens it once its state is kClosed.
  state_ = SourceState::kClosed;
}

void HidSource::read_available(std::vector<SiteSample>& out) noexcept {
  if (dev_ == nullptr || state_ != SourceState::kOpen) return;
  // Drain the wake-up fd first, then read through hidapi: a report arriving in between is in both queues
  // and is read now or in the next round. A wake-up fd that fails (not EAGAIN) is dropped: poll instead.
  while (wake_fd_ >= 0) {
    const ssize_t w = ::read(wake_fd_, buf_.data(), buf_.size());
    if (w > 0) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    if (w < 0 && errno == EINTR) continue;
    ::close(wake_fd_);
    wake_fd_ = -1;
  }
  for (int i = 0; i < config_.max_reports_per_call; ++i) {
    const int n = hid_read_timeout(dev_, buf_.data(), buf_.size(), 0);
    if (n == 0) return;
    if (n < 0) {
      ++counters_.read_errors;
      hid_close(dev_);
      dev_ = nullptr;
      state_ = SourceState::kLost;
      was_lost_ = true;
      return;
    }
    counters_.bytes += static_cast<std::uint64_t>(n);
    const std::int64_t now = now_us();
    if (info_.kind == HidDeviceKind::kHub) {
      handle_hub_report(buf_.data(), static_cast<std::size_t>(n), now, out);
    } else {
      handle_sensor_report(buf_.data(), static_cast<std::size_t>(n), now, out);
    }
  }
}

void HidSource::handle_sensor_report(const std::uint8_t* data, std::size_t n, std::int64_t now,
                                     std::vector<SiteSample>& out) noexcept {
  const HidSensorLayout& s = info_.sensor;
  const bool ids = descriptor_.uses_report_ids();
  const std::uint8_t id = ids ? data[0] : 0;
  if (id != s.input_report_id) {
    // Another sensor of the same hub interface reports here too: declared reports are not errors.
    if (descriptor_.find_report(HidReportKind::kInput, id) == nullptr) {
      ++counters_.corrupt_packets;
    } else {
      counters_.skipped_bytes += n;
    }
    return;
  }
  if (n != s.input_wire_size) {
    ++counters_.corrupt_packets;
    return;
  }
  const std::uint8_t* payload = data + (ids ? 1 : 0);
  const std::size_t size = n - (ids ? 1 : 0);
  SiteSample sample;
  sample.site = config_.sites[0];
  sample.utime = now;
  if (!read_hid_orientation(s, payload, size, orientation_options_, sample.ypr)) {
    ++counters_.corrupt_packets;
    return;
  }
  ++counters_.packets;
  out.push_back(sample);
}

void HidSource::handle_hub_report(const std::uint8_t* data, std::size_t n, std::int64_t now,
                                  std::vector<SiteSample>& out) noexcept {
  if (n >= 1 && data[0] != hub::kReportId &&
      descriptor_.find_report(HidReportKind::kInput, data[0]) != nullptr) {
    counters_.skipped_bytes += n;  // a declared report we do not use
    return;
  }
  if (!hub_decoder_.decode(data, n, hub_report_) || hub_report_.site_count != info_.hub_sites) {
    ++counters_.corrupt_packets;
    return;
  }
  ++counters_.packets;
  // Samples go out oldest first, so that a frame triggered by one of them (poseserver's master-site
  // trigger) already holds every older sample of the same report.
  std::array<std::size_t, hub::kMaxSites> order{};
  std::size_t count = 0;
  for (std::size_t k = 0; k < config_.sites.size() && k < hub_report_.site_count; ++k) {
    if (config_.sites[k] < 0 || !hub_report_.sites[k].usable()) continue;
    std::size_t j = count++;
    const std::int64_t t = hub_site_utime(hub_report_, k, now);
    for (; j > 0 && hub_site_utime(hub_report_, order[j - 1], now) > t; --j) order[j] = order[j - 1];
    order[j] = k;
  }
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t k = order[i];
    SiteSample sample;
    sample.site = config_.sites[k];
    sample.utime = hub_site_utime(hub_report_, k, now);
    if (!hub_report_.sites[k].ypr(sample.ypr)) continue;
    out.push_back(sample);
  }
}

// ---------------------------------------------------------------------------------------------------
namespace {

[[noreturn]] void config_fail(const std::string& key, const std::string& name, const std::string& what) {
  throw FormatError(key + "." + name + ": " + what);
}

// "0x045e" → hex; digits only → decimal (what the YAML reader makes of an unquoted 0x045e); other
// text with hex letters ("045e") → hex.
std::uint32_t parse_id(const std::string& key, const std::string& name, const std::string& v,
                       std::uint32_t max) {
  std::string t = v;
  int base = 16;
  if (t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X')) {
    t = t.substr(2);
  } else if (!t.empty() && t.find_first_not_of("0123456789") == std::string::npos) {
    base = 10;
  }
  if (t.empty() ||
      t.find_first_not_of(base == 16 ? "0123456789abcdefABCDEF" : "0123456789") != std::string::npos)
    config_fail(key, name, "'" + v + "' is not a number (expected hex like 0x045e)");
  const unsigned long x = std::strtoul(t.c_str(), nullptr, base);
  if (x > max)
    config_fail(
        key, name, "'" + v + "' is out of range (max 0x" + [&] {
          char b[16];
          std::snprintf(b, sizeof b, "%x", max);
          return std::string(b);
        }() + ")");
  return static_cast<std::uint32_t>(x);
}

double parse_number(const std::string& key, const std::string& name, const std::string& v, double lo,
                    double hi) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || end == nullptr || *end != '\0' || !std::isfinite(x))
    config_fail(key, name, "'" + v + "' is not a number");
  if (x < lo || x > hi)
    config_fail(key, name,
                "'" + v + "' is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

}  // namespace

HidSourceConfig hid_config_from_params(const std::map<std::string, std::string>& params,
                                       std::vector<int> site_indices, const std::string& key) {
  HidSourceConfig c;
  static const char* const kKeys[] = {"kind",
                                      "vid",
                                      "pid",
                                      "usage_page",
                                      "usage",
                                      "serial",
                                      "interface",
                                      "path",
                                      "report_interval_ms",
                                      "power",
                                      "quaternion_order",
                                      "tilt_axes",
                                      "sensor_index",
                                      "poll_timeout_ms"};
  for (const auto& [name, value] : params) {
    bool known = false;
    for (const char* k : kKeys) known = known || name == k;
    if (!known) {
      std::string list;
      for (const char* k : kKeys) list += (list.empty() ? "" : ", ") + std::string(k);
      config_fail(key, name, "unknown key for type 'hid' (expected: type, site/sites, " + list + ")");
    }
    if (name == "kind") {
      if (value == "auto")
        c.kind = HidDeviceKind::kAuto;
      else if (value == "sensor")
        c.kind = HidDeviceKind::kSensor;
      else if (value == "hub")
        c.kind = HidDeviceKind::kHub;
      else
        config_fail(key, name, "'" + value + "' (expected auto, sensor or hub)");
    } else if (name == "vid") {
      c.selector.vendor_id = static_cast<std::uint16_t>(parse_id(key, name, value, 0xFFFF));
    } else if (name == "pid") {
      c.selector.product_id = static_cast<std::uint16_t>(parse_id(key, name, value, 0xFFFF));
    } else if (name == "usage_page") {
      c.selector.usage_page = static_cast<std::uint16_t>(parse_id(key, name, value, 0xFFFF));
    } else if (name == "usage") {
      c.selector.usage = static_cast<std::uint16_t>(parse_id(key, name, value, 0xFFFF));
    } else if (name == "serial") {
      c.selector.serial_number = value;
    } else if (name == "interface") {
      c.selector.interface_number = static_cast<int>(parse_number(key, name, value, -1, 255));
    } else if (name == "path") {
      c.selector.path = value;
    } else if (name == "report_interval_ms") {
      c.report_interval_ms = parse_number(key, name, value, 0, 60000);
    } else if (name == "power") {
      if (value != "on" && value != "off") config_fail(key, name, "'" + value + "' (expected on or off)");
      c.power_on = value == "on";
    } else if (name == "quaternion_order") {
      if (value != "xyzw" && value != "wxyz")
        config_fail(key, name, "'" + value + "' (expected xyzw or wxyz)");
      c.quaternion_wxyz = value == "wxyz";
    } else if (name == "tilt_axes") {
      if (value != "xyz" && value != "windows")
        config_fail(key, name, "'" + value + "' (expected xyz or windows)");
      c.tilt_windows_axes = value == "windows";
    } else if (name == "sensor_index") {
      c.sensor_index = static_cast<int>(parse_number(key, name, value, 0, 63));
    } else if (name == "poll_timeout_ms") {
      c.poll_timeout_ms = static_cast<int>(parse_number(key, name, value, 1, 1000));
    }
  }
  if (c.selector.empty())
    config_fail(key, "vid",
                "missing device selector (give vid/pid, serial, usage_page/usage, interface or path)");
  if (site_indices.empty())
    config_fail(key, "site", "missing (a HID sensor serves one site, a hub lists 'sites')");
  if (c.kind == HidDeviceKind::kSensor && site_indices.size() != 1)
    config_fail(key, "sites", "kind 'sensor' serves exactly one site (use 'site:')");
  if (site_indices.size() > hub::kMaxSites) config_fail(key, "sites", "a hub serves at most 8 sites");
  c.sites = std::move(site_indices);
  return c;
}

}  // namespace imupose::sensors::hid
