// Fake hidapi: the C API of <hidapi.h> over scripted in-memory devices (see fake_hidapi.hpp).
#include "fakes/fake_hidapi.hpp"

#include <hidapi.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <cwchar>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

struct hid_device_ {
  std::string path;
  int generation = 0;  // the device's connection generation when opened
  bool nonblocking = false;
};

namespace imupose::fake_hid {
namespace {

struct DeviceState {
  FakeDevice info;
  bool connected = true;
  int generation = 0;
  std::deque<std::vector<std::uint8_t>> inputs;
  std::map<std::uint8_t, std::vector<std::uint8_t>> features;
  std::vector<std::vector<std::uint8_t>> sent;
  bool fail_features = false;
  int opens = 0;
  int handles = 0;
  double rate = 0;  // scripted pacing (reports/s), 0 = immediately
  std::chrono::steady_clock::time_point paced_start{};
  std::uint64_t released = 0;
};

struct World {
  std::mutex mutex;
  std::map<std::string, DeviceState> devices;
  int unenumerated_opens = 0;
  int nonzero_timeout_reads = 0;
  bool script_loaded = false;
  std::wstring last_error = L"fake hidapi: no error";
};

World& world() {
  static World w;
  return w;
}

std::vector<std::uint8_t> parse_hex(const std::string& hex) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
    out.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  return out;
}

// Called with the mutex held.
void load_script_locked(World& w) {
  if (w.script_loaded) return;
  w.script_loaded = true;
  const char* file = std::getenv("IMUPOSE_FAKE_HID_SCRIPT");
  if (file == nullptr || *file == '\0') return;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string cmd, path;
    if (!(ss >> cmd >> path) || cmd[0] == '#') continue;
    if (cmd == "device") {
      std::string vid, pid, serial, page, usage, desc;
      int iface = 0;
      ss >> vid >> pid >> serial >> page >> usage >> iface >> desc;
      DeviceState d;
      d.info.path = path;
      d.info.vendor_id = static_cast<std::uint16_t>(std::stoul(vid, nullptr, 16));
      d.info.product_id = static_cast<std::uint16_t>(std::stoul(pid, nullptr, 16));
      d.info.serial_number = std::wstring(serial.begin(), serial.end());
      d.info.usage_page = static_cast<std::uint16_t>(std::stoul(page, nullptr, 16));
      d.info.usage = static_cast<std::uint16_t>(std::stoul(usage, nullptr, 16));
      d.info.interface_number = iface;
      d.info.report_descriptor = parse_hex(desc);
      w.devices[path] = std::move(d);
    } else if (cmd == "input") {
      std::string hex;
      ss >> hex;
      auto it = w.devices.find(path);
      if (it != w.devices.end()) it->second.inputs.push_back(parse_hex(hex));
    } else if (cmd == "rate") {
      double r = 0;
      ss >> r;
      auto it = w.devices.find(path);
      if (it != w.devices.end()) it->second.rate = r;
    }
  }
}

wchar_t* wdup(const std::wstring& s) {
  auto* p = static_cast<wchar_t*>(std::malloc((s.size() + 1) * sizeof(wchar_t)));
  if (p != nullptr) std::wmemcpy(p, s.c_str(), s.size() + 1);
  return p;
}

int copy_wstring(const std::wstring& s, wchar_t* out, std::size_t maxlen) {
  if (out == nullptr || maxlen == 0) return -1;
  const std::size_t n = std::min(s.size(), maxlen - 1);
  std::wmemcpy(out, s.c_str(), n);
  out[n] = L'\0';
  return 0;
}

DeviceState* live(World& w, hid_device* dev) {
  if (dev == nullptr) return nullptr;
  auto it = w.devices.find(dev->path);
  if (it == w.devices.end()) return nullptr;
  DeviceState& d = it->second;
  if (!d.connected || d.generation != dev->generation) return nullptr;
  return &d;
}

}  // namespace

void reset() {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  w.devices.clear();
  w.unenumerated_opens = 0;
  w.nonzero_timeout_reads = 0;
  w.script_loaded = true;  // tests that reset script in-process
}

void add_device(const FakeDevice& device) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  DeviceState d;
  d.info = device;
  w.devices[device.path] = std::move(d);
}

void disconnect(const std::string& path) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto it = w.devices.find(path);
  if (it == w.devices.end()) return;
  it->second.connected = false;
  it->second.inputs.clear();
}

void reconnect(const std::string& path) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto it = w.devices.find(path);
  if (it == w.devices.end() || it->second.connected) return;
  it->second.connected = true;
  ++it->second.generation;  // old handles stay dead
}

void queue_input(const std::string& path, std::vector<std::uint8_t> report) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto it = w.devices.find(path);
  if (it != w.devices.end() && it->second.connected) it->second.inputs.push_back(std::move(report));
}

std::size_t queued_inputs(const std::string& path) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto it = w.devices.find(path);
  return it == w.devices.end() ? 0 : it->second.inputs.size();
}

void set_feature_report(const std::string& path, std::vector<std::uint8_t> report) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto it = w.devices.find(path);
  if (it != w.devices.end() && !report.empty()) it->second.features[report[0]] = std::move(report);
}

std::vector<std::vector<std::uint8_t>> sent_feature_reports(const std::string& path) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto it = w.devices.find(path);
  return it == w.devices.end() ? std::vector<std::vector<std::uint8_t>>{} : it->second.sent;
}

void fail_feature_reports(const std::string& path, bool fail) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto it = w.devices.find(path);
  if (it != w.devices.end()) it->second.fail_features = fail;
}

int open_count(const std::string& path) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto it = w.devices.find(path);
  return it == w.devices.end() ? 0 : it->second.opens;
}

int open_handles(const std::string& path) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto it = w.devices.find(path);
  return it == w.devices.end() ? 0 : it->second.handles;
}

int unenumerated_opens() {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  return w.unenumerated_opens;
}

int nonzero_timeout_reads() {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  return w.nonzero_timeout_reads;
}

std::vector<std::uint8_t> report_descriptor(const std::string& path) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  load_script_locked(w);
  auto it = w.devices.find(path);
  if (it == w.devices.end() || !it->second.connected) return {};
  return it->second.info.report_descriptor;
}

}  // namespace imupose::fake_hid

using imupose::fake_hid::World;
using imupose::fake_hid::world;

extern "C" int imupose_fake_hid_report_descriptor(const char* path, unsigned char* buf, std::size_t size) {
  if (path == nullptr) return -1;
  const auto d = imupose::fake_hid::report_descriptor(path);
  if (d.empty() || d.size() > size) return -1;
  std::memcpy(buf, d.data(), d.size());
  return static_cast<int>(d.size());
}

extern "C" {

int hid_init(void) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  imupose::fake_hid::load_script_locked(w);
  return 0;
}

int hid_exit(void) {
  return 0;
}

struct hid_device_info* hid_enumerate(unsigned short vendor_id, unsigned short product_id) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  imupose::fake_hid::load_script_locked(w);
  hid_device_info* head = nullptr;
  hid_device_info** tail = &head;
  for (const auto& [path, d] : w.devices) {
    if (!d.connected) continue;
    if (vendor_id != 0 && d.info.vendor_id != vendor_id) continue;
    if (product_id != 0 && d.info.product_id != product_id) continue;
    std::vector<std::pair<std::uint16_t, std::uint16_t>> usages{{d.info.usage_page, d.info.usage}};
    usages.insert(usages.end(), d.info.more_usages.begin(), d.info.more_usages.end());
    for (const auto& [page, usage] : usages) {
      auto* info = static_cast<hid_device_info*>(std::calloc(1, sizeof(hid_device_info)));
      if (info == nullptr) break;
      info->path = strdup(path.c_str());
      info->vendor_id = d.info.vendor_id;
      info->product_id = d.info.product_id;
      info->serial_number = imupose::fake_hid::wdup(d.info.serial_number);
      info->release_number = d.info.release_number;
      info->manufacturer_string = imupose::fake_hid::wdup(d.info.manufacturer);
      info->product_string = imupose::fake_hid::wdup(d.info.product);
      info->usage_page = page;
      info->usage = usage;
      info->interface_number = d.info.interface_number;
      info->bus_type = HID_API_BUS_USB;
      info->next = nullptr;
      *tail = info;
      tail = &info->next;
    }
  }
  return head;
}

void hid_free_enumeration(struct hid_device_info* devs) {
  while (devs != nullptr) {
    hid_device_info* next = devs->next;
    std::free(devs->path);
    std::free(devs->serial_number);
    std::free(devs->manufacturer_string);
    std::free(devs->product_string);
    std::free(devs);
    devs = next;
  }
}

hid_device* hid_open_path(const char* path) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto it = path == nullptr ? w.devices.end() : w.devices.find(path);
  if (it == w.devices.end() || !it->second.connected) {
    ++w.unenumerated_opens;
    w.last_error = L"fake hidapi: hid_open_path on a path that is not enumerated";
    return nullptr;
  }
  auto* dev = new hid_device_;
  dev->path = it->first;
  dev->generation = it->second.generation;
  ++it->second.opens;
  ++it->second.handles;
  if (it->second.rate > 0) {
    it->second.paced_start = std::chrono::steady_clock::now();
    it->second.released = 0;
  }
  return dev;
}

// hidapi 0.14's call (0.13.1, whose header the fake compiles against, lacks it): what a production
// binary resolves at run time when this fake is preloaded in place of libhidapi-hidraw.
int hid_get_report_descriptor(hid_device* dev, unsigned char* buf, size_t buf_size) {
  if (dev == nullptr) return -1;
  return imupose_fake_hid_report_descriptor(dev->path.c_str(), buf, buf_size);
}

hid_device* hid_open(unsigned short vendor_id, unsigned short product_id, const wchar_t* serial_number) {
  std::string path;
  {
    World& w = world();
    std::lock_guard<std::mutex> lock(w.mutex);
    for (const auto& [p, d] : w.devices) {
      if (!d.connected || d.info.vendor_id != vendor_id || d.info.product_id != product_id) continue;
      if (serial_number != nullptr && d.info.serial_number != serial_number) continue;
      path = p;
      break;
    }
  }
  if (path.empty()) return nullptr;
  return hid_open_path(path.c_str());
}

void hid_close(hid_device* dev) {
  if (dev == nullptr) return;
  World& w = world();
  {
    std::lock_guard<std::mutex> lock(w.mutex);
    auto it = w.devices.find(dev->path);
    if (it != w.devices.end() && it->second.handles > 0) --it->second.handles;
  }
  delete dev;
}

int hid_read_timeout(hid_device* dev, unsigned char* data, size_t length, int milliseconds) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  if (milliseconds != 0) ++w.nonzero_timeout_reads;
  auto* d = imupose::fake_hid::live(w, dev);
  if (d == nullptr) {
    w.last_error = L"fake hidapi: device disconnected";
    return -1;
  }
  if (d->inputs.empty()) return 0;
  if (d->rate > 0) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - d->paced_start).count();
    if (static_cast<double>(d->released) >= elapsed * d->rate) return 0;
  }
  std::vector<std::uint8_t> r = std::move(d->inputs.front());
  d->inputs.pop_front();
  ++d->released;
  const std::size_t n = std::min(length, r.size());
  std::memcpy(data, r.data(), n);
  return static_cast<int>(n);
}

int hid_read(hid_device* dev, unsigned char* data, size_t length) {
  return hid_read_timeout(dev, data, length, dev != nullptr && dev->nonblocking ? 0 : -1);
}

int hid_set_nonblocking(hid_device* dev, int nonblock) {
  if (dev == nullptr) return -1;
  dev->nonblocking = nonblock != 0;
  return 0;
}

int hid_write(hid_device* dev, const unsigned char* data, size_t length) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  if (imupose::fake_hid::live(w, dev) == nullptr || data == nullptr) return -1;
  return static_cast<int>(length);
}

int hid_send_feature_report(hid_device* dev, const unsigned char* data, size_t length) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto* d = imupose::fake_hid::live(w, dev);
  if (d == nullptr || data == nullptr || length == 0) return -1;
  if (d->fail_features) {
    w.last_error = L"fake hidapi: feature report rejected";
    return -1;
  }
  std::vector<std::uint8_t> r(data, data + length);
  d->sent.push_back(r);
  d->features[data[0]] = std::move(r);
  return static_cast<int>(length);
}

int hid_get_feature_report(hid_device* dev, unsigned char* data, size_t length) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto* d = imupose::fake_hid::live(w, dev);
  if (d == nullptr || data == nullptr || length == 0) return -1;
  auto it = d->features.find(data[0]);
  if (it == d->features.end()) {
    w.last_error = L"fake hidapi: no such feature report";
    return -1;
  }
  const std::size_t n = std::min(length, it->second.size());
  std::memcpy(data, it->second.data(), n);
  return static_cast<int>(n);
}

int hid_get_manufacturer_string(hid_device* dev, wchar_t* string, size_t maxlen) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto* d = imupose::fake_hid::live(w, dev);
  return d == nullptr ? -1 : imupose::fake_hid::copy_wstring(d->info.manufacturer, string, maxlen);
}

int hid_get_product_string(hid_device* dev, wchar_t* string, size_t maxlen) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto* d = imupose::fake_hid::live(w, dev);
  return d == nullptr ? -1 : imupose::fake_hid::copy_wstring(d->info.product, string, maxlen);
}

int hid_get_serial_number_string(hid_device* dev, wchar_t* string, size_t maxlen) {
  World& w = world();
  std::lock_guard<std::mutex> lock(w.mutex);
  auto* d = imupose::fake_hid::live(w, dev);
  return d == nullptr ? -1 : imupose::fake_hid::copy_wstring(d->info.serial_number, string, maxlen);
}

const wchar_t* hid_error(hid_device* /*dev*/) {
  // hidapi returns a pointer valid until the next call; the world's string lives for the process.
  return world().last_error.c_str();
}

}  // extern "C"
