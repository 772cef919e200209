#include "sensors/hid/hid_devices.hpp"

#include <dlfcn.h>
#include <hidapi.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "imupose/core/error.hpp"
#include "imupose/sensors/hub_report.hpp"

#ifdef IMUPOSE_HID_FAKE
extern "C" int imupose_fake_hid_report_descriptor(const char* path, unsigned char* buf, std::size_t size);
#endif

namespace imupose::sensors::hid {
namespace {

std::string utf8(const wchar_t* w) {
  std::string out;
  if (w == nullptr) return out;
  for (; *w != L'\0'; ++w) {
    const auto c = static_cast<std::uint32_t>(*w);
    if (c < 0x80U) {
      out.push_back(static_cast<char>(c));
    } else if (c < 0x800U) {
      out.push_back(static_cast<char>(0xC0U | (c >> 6U)));
      out.push_back(static_cast<char>(0x80U | (c & 0x3FU)));
    } else if (c < 0x10000U) {
      out.push_back(static_cast<char>(0xE0U | (c >> 12U)));
      out.push_back(static_cast<char>(0x80U | ((c >> 6U) & 0x3FU)));
      out.push_back(static_cast<char>(0x80U | (c & 0x3FU)));
    } else {
      out.push_back(static_cast<char>(0xF0U | (c >> 18U)));
      out.push_back(static_cast<char>(0x80U | ((c >> 12U) & 0x3FU)));
      out.push_back(static_cast<char>(0x80U | ((c >> 6U) & 0x3FU)));
      out.push_back(static_cast<char>(0x80U | (c & 0x3FU)));
    }
  }
  return out;
}

std::string hex4(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "%04x", v & 0xFFFFU);
  return b;
}

}  // namespace

bool HidSelector::matches(const HidDeviceEntry& d) const noexcept {
  if (vendor_id && *vendor_id != d.vendor_id) return false;
  if (product_id && *product_id != d.product_id) return false;
  if (serial_number && *serial_number != d.serial_number) return false;
  if (usage_page && *usage_page != d.usage_page) return false;
  if (usage && *usage != d.usage) return false;
  if (interface_number && *interface_number != d.interface_number) return false;
  if (path && *path != d.path) return false;
  return true;
}

bool HidSelector::empty() const noexcept {
  return !vendor_id && !product_id && !serial_number && !usage_page && !usage && !interface_number && !path;
}

std::string HidSelector::describe() const {
  std::string s;
  auto add = [&](const std::string& part) { s += (s.empty() ? "" : " ") + part; };
  if (vendor_id) add("vid=" + hex4(*vendor_id));
  if (product_id) add("pid=" + hex4(*product_id));
  if (serial_number) add("serial=" + *serial_number);
  if (usage_page) add("usage_page=" + hex4(*usage_page));
  if (usage) add("usage=" + hex4(*usage));
  if (interface_number) add("interface=" + std::to_string(*interface_number));
  if (path) add("path=" + *path);
  return s.empty() ? std::string("any") : s;
}

std::vector<HidDeviceEntry> enumerate_hid_devices() {
  static const int kInitResult = hid_init();  // once per process; hidapi is not re-entrant here
  (void)kInitResult;
  std::vector<HidDeviceEntry> out;
  hid_device_info* list = hid_enumerate(0, 0);
  for (const hid_device_info* d = list; d != nullptr; d = d->next) {
    HidDeviceEntry e;
    e.path = d->path != nullptr ? d->path : "";
    e.vendor_id = d->vendor_id;
    e.product_id = d->product_id;
    e.serial_number = utf8(d->serial_number);
    e.manufacturer = utf8(d->manufacturer_string);
    e.product = utf8(d->product_string);
    e.release_number = d->release_number;
    e.usage_page = d->usage_page;
    e.usage = d->usage;
    e.interface_number = d->interface_number;
    out.push_back(std::move(e));
  }
  hid_free_enumeration(list);
  return out;
}

std::vector<HidDeviceEntry> select_hid_devices(const HidSelector& s, const std::vector<HidDeviceEntry>& all) {
  std::vector<HidDeviceEntry> out;
  for (const auto& d : all)
    if (s.matches(d)) out.push_back(d);
  return out;
}

std::string format_hid_devices(const std::vector<HidDeviceEntry>& devices, const DescriptorReader& reader) {
  std::ostringstream o;
  if (devices.empty()) {
    o << "no HID devices found (is the device plugged in, and may this user read /dev/hidraw*?)\n";
    return o.str();
  }
  o << devices.size() << " HID interface" << (devices.size() == 1 ? "" : "s") << ":\n";
  for (const auto& d : devices) {
    std::string kind;
    if (d.usage_page == 0x20) kind = "  [HID sensor]";
    if (d.usage_page == 0xFF00 && d.usage == 0x01) kind = "  [imupose body hub?]";
    o << "  " << d.path << "  " << hex4(d.vendor_id) << ":" << hex4(d.product_id) << "  \"" << d.manufacturer
      << " " << d.product << "\"" << kind << "\n"
      << "      serial=\"" << d.serial_number << "\" interface=" << d.interface_number << " usage_page=0x"
      << hex4(d.usage_page) << " usage=0x" << hex4(d.usage) << " release=0x" << hex4(d.release_number)
      << "\n";
    // hidapi lists one entry per top-level collection of a node: describe the node's descriptor once.
    bool first_of_path = true;
    for (const auto& k : devices) {
      if (&k == &d) break;
      first_of_path = first_of_path && k.path != d.path;
    }
    if (reader && first_of_path) {
      try {
        for (const auto& line : describe_hid_descriptor(reader(d.path)))
          o << "      descriptor: " << line << "\n";
      } catch (const std::exception& e) {
        o << "      descriptor: cannot be used: " << e.what() << "\n";
      }
    }
    // The narrowest selector that identifies this interface among those enumerated.
    HidSelector s;
    s.vendor_id = d.vendor_id;
    s.product_id = d.product_id;
    if (select_hid_devices(s, devices).size() > 1 && !d.serial_number.empty())
      s.serial_number = d.serial_number;
    if (select_hid_devices(s, devices).size() > 1) s.interface_number = d.interface_number;
    if (select_hid_devices(s, devices).size() > 1) {
      s.usage_page = d.usage_page;
      s.usage = d.usage;
    }
    o << "      config: { type: hid, vid: 0x" << hex4(d.vendor_id) << ", pid: 0x" << hex4(d.product_id);
    if (s.serial_number) o << ", serial: \"" << d.serial_number << "\"";
    if (s.interface_number) o << ", interface: " << d.interface_number;
    if (s.usage_page) o << ", usage_page: 0x" << hex4(d.usage_page) << ", usage: 0x" << hex4(d.usage);
    if (select_hid_devices(s, devices).size() > 1)
      o << " }  (still ambiguous: identical devices without serial numbers)\n";
    else
      o << " }\n";
  }
  return o.str();
}

std::string list_hid_devices() {
  try {
    return format_hid_devices(enumerate_hid_devices(), default_descriptor_reader());
  } catch (const std::exception& e) {
    return std::string("cannot enumerate HID devices: ") + e.what() + "\n";
  }
}

std::vector<std::uint8_t> read_sysfs_report_descriptor(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string node = slash == std::string::npos ? path : path.substr(slash + 1);
  if (node.rfind("hidraw", 0) != 0)
    throw DeviceError("HID device " + path +
                      ": not a hidraw node, cannot locate its report descriptor in sysfs");
  const std::string file = "/sys/class/hidraw/" + node + "/device/report_descriptor";
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DeviceError("HID device " + path + ": cannot read " + file);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw DeviceError("HID device " + path + ": " + file + " is empty");
  return bytes;
}

bool is_hub_descriptor(const HidDescriptor& d) {
  return d.top_level_usage() == hid_usage(hub::kUsagePage, hub::kUsage) &&
         d.find_report(HidReportKind::kInput, hub::kReportId) != nullptr;
}

std::vector<std::string> describe_hid_descriptor(const std::vector<std::uint8_t>& bytes) {
  const HidDescriptor d = HidDescriptor::parse(bytes);
  std::vector<std::string> lines;
  const auto* hub_input = d.find_report(HidReportKind::kInput, hub::kReportId);
  if (hub_input != nullptr && is_hub_descriptor(d)) {
    const std::size_t size = hub_input->wire_size(d.uses_report_ids());
    const std::size_t sites = hub::sites_in_report(size);
    if (sites == 0)
      lines.push_back("imupose body hub, not usable: input report 0x21 of " + std::to_string(size) +
                      " bytes is not 6 + 14 N + 2");
    else
      lines.push_back("imupose body hub, " + std::to_string(sites) +
                      " sites (kind: hub; input report 0x21, " + std::to_string(size) + " bytes)");
  }
  const HidOrientationSearch search = search_hid_orientation_sensors(d);
  for (std::size_t i = 0; i < search.sensors.size(); ++i) {
    const HidSensorLayout& s = search.sensors[i];
    const std::uint32_t usage = d.collections()[static_cast<std::size_t>(s.collection)].usage;
    lines.push_back("sensor_index " + std::to_string(i) + ": " + to_string(s.kind) + " (" +
                    hid_usage_text(usage) + "), reads the " + to_string(s.representation) +
                    " (input report " + std::to_string(s.input_report_id) + ", " +
                    std::to_string(s.input_wire_size) + " bytes)");
  }
  for (const auto& r : search.refusals) lines.push_back("not usable: " + r);
  if (lines.empty()) lines.emplace_back("no orientation sensor collection");
  return lines;
}

std::vector<std::uint8_t> read_hidapi_report_descriptor(const std::string& path) {
  using GetDescriptor = int (*)(hid_device*, unsigned char*, size_t);
  // Not in hidapi 0.13.1's header, so resolved by name; a hidapi that has it (0.14+) or a library
  // preloaded in its place provides it.
  const auto get = reinterpret_cast<GetDescriptor>(dlsym(RTLD_DEFAULT, "hid_get_report_descriptor"));
  if (get == nullptr)
    throw DeviceError("HID device " + path + ": the loaded hidapi has no hid_get_report_descriptor");
  hid_device* dev = hid_open_path(path.c_str());
  if (dev == nullptr) throw DeviceError("HID device " + path + ": hid_open_path failed");
  std::vector<std::uint8_t> bytes(4096);  // HID_MAX_DESCRIPTOR_SIZE
  const int n = get(dev, bytes.data(), bytes.size());
  hid_close(dev);
  if (n <= 0) throw DeviceError("HID device " + path + ": hid_get_report_descriptor failed");
  bytes.resize(static_cast<std::size_t>(n));
  return bytes;
}

DescriptorReader default_descriptor_reader() {
#ifdef IMUPOSE_HID_FAKE
  return [](const std::string& path) {
    std::vector<std::uint8_t> buf(4096);
    const int n = imupose_fake_hid_report_descriptor(path.c_str(), buf.data(), buf.size());
    if (n < 0) throw DeviceError("HID device " + path + ": the fake hidapi has no report descriptor for it");
    buf.resize(static_cast<std::size_t>(n));
    return buf;
  };
#else
  if (dlsym(RTLD_DEFAULT, "hid_get_report_descriptor") != nullptr) return read_hidapi_report_descriptor;
  return read_sysfs_report_descriptor;
#endif
}

}  // namespace imupose::sensors::hid
