#include "sensors/hid/hid_devices.hpp"

#include <hidapi.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "imupose/core/error.hpp"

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

std::string format_hid_devices(const std::vector<HidDeviceEntry>& devices) {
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
    return format_hid_devices(enumerate_hid_devices());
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
  return read_sysfs_report_descriptor;
#endif
}

}  // namespace imupose::sensors::hid
