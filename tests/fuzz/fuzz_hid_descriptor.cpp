// Fuzz target: HID report descriptor parser and HID Sensor locator. Any input either parses or throws
// FormatError (nothing else, no crash); on success every located value is read from a report built
// from the same bytes (bounds checks of the bit extraction), every located sensor's orientation is
// decoded from it (quaternion, rotation matrix or tilt, with either option), and every refused
// orientation collection has a message.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "imupose/sensors/hid_descriptor.hpp"
#include "imupose/sensors/hid_orientation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imupose::HidDescriptor d;
  try {
    d = imupose::HidDescriptor::parse(data, size);
  } catch (const imupose::FormatError&) {
    return 0;
  }
  for (const auto& r : d.reports()) {
    if (r.bit_size > imupose::detail::kHidMaxReportBits) std::abort();
    const std::size_t bytes = r.wire_size(d.uses_report_ids());
    std::vector<std::uint8_t> report(bytes);
    for (std::size_t i = 0; i < bytes; ++i) report[i] = size > 0 ? data[i % size] : 0;
    const std::size_t skip = d.uses_report_ids() ? 1 : 0;
    for (std::size_t fi : r.fields) {
      const auto& f = d.fields()[fi];
      if (f.bit_offset + f.total_bits() > r.bit_size) std::abort();  // fields stay inside their report
      for (std::uint32_t e = 0; e < f.count && e < 64; ++e) {
        std::int64_t v = 0;
        const auto loc = imupose::HidDescriptor::locator(f, e);
        if (f.bit_size > 0 && !loc.read_raw(report.data() + skip, report.size() - skip, v)) std::abort();
        if (f.bit_size > 0 && (v < -2147483648LL || v > 4294967295LL)) std::abort();
      }
      (void)f.usage_at(f.count);
      (void)f.usage_count();
    }
  }
  const auto search = imupose::search_hid_orientation_sensors(d);
  for (const auto& r : search.refusals)
    if (r.empty()) std::abort();
  for (const auto& s : search.sensors) {
    double v = 0;
    std::vector<std::uint8_t> report(s.input_wire_size + 1, 0x5A);
    for (std::size_t i = 0; i < report.size(); ++i) report[i] = size > 0 ? data[(i * 7) % size] : 0;
    for (const auto& t : s.tilt) (void)t.read(report.data(), report.size(), v);
    for (const auto& q : s.quaternion) (void)q.read(report.data(), report.size(), v);
    for (const auto& m : s.rotation_matrix) (void)m.read(report.data(), report.size(), v);
    for (const bool flip : {false, true}) {
      Eigen::Vector3d ypr = Eigen::Vector3d::Zero();
      // The report as hidraw delivers it: the data starts after the id byte when ids are used.
      const std::size_t skip = d.uses_report_ids() ? 1 : 0;
      if (imupose::read_hid_orientation(s, report.data() + skip, s.input_wire_size - skip, {flip, flip},
                                        ypr) &&
          !ypr.allFinite())
        std::abort();
    }
    std::vector<std::uint8_t> feature(s.feature_wire_size + 1, 0);
    (void)s.power_full.where.write_raw(feature.data(), feature.size(), s.power_full.value);
    (void)s.report_interval.write_raw(feature.data(), feature.size(), 10);
  }
  return 0;
}
