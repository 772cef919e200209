// HID input latency per report (target: parse + frame ≤ 5 µs per HID report):
//  - SensorReport*: read_hid_orientation(), the hot path of a HID Sensor report (bit fields → unit
//    exponent → ypr), per representation: tilt, quaternion, rotation matrix
//  - HubReport: CRC check + decode + 4 × quaternion → ypr
//  - HidSource*: a whole HidSource::read_available() over the fake hidapi (includes the fake's mutex
//    and queue, so it is an upper bound of what the real hidraw path adds besides the read syscall)
//  - DescriptorParse: once per device open (not on the real-time path), for scale.
#include <benchmark/benchmark.h>

#include <vector>

#include "fakes/fake_hidapi.hpp"
#include "fakes/hid_descriptor_builder.hpp"
#include "imupose/core/angles.hpp"
#include "imupose/sensors/hid_descriptor.hpp"
#include "imupose/sensors/hid_orientation.hpp"
#include "imupose/sensors/hub_report.hpp"
#include "sensors/hid/hid_source.hpp"
#include "support/hid_sensor_examples.hpp"

namespace {

using namespace imupose;

void BM_DescriptorParseInclinometer(benchmark::State& state) {
  const auto desc = fake_hid::inclinometer_3d_descriptor(1, -2);
  for (auto _ : state) {
    auto d = HidDescriptor::parse(desc);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_DescriptorParseInclinometer);

void BM_SensorReportInclinometer(benchmark::State& state) {
  const auto sensors =
      locate_hid_orientation_sensors(HidDescriptor::parse(fake_hid::inclinometer_3d_descriptor(1, -2)));
  const HidSensorLayout& s = sensors.at(0);
  const std::uint8_t report[] = {1, 2, 1, 0xE8, 0x03, 0x30, 0xF8, 0xB8, 0x0B};
  Eigen::Vector3d ypr;
  for (auto _ : state) {
    benchmark::DoNotOptimize(read_hid_orientation(s, report + 1, sizeof report - 1, {}, ypr));
    benchmark::DoNotOptimize(ypr);
  }
}
BENCHMARK(BM_SensorReportInclinometer);

void BM_SensorReportQuaternion(benchmark::State& state) {
  const auto sensors =
      locate_hid_orientation_sensors(HidDescriptor::parse(fake_hid::device_orientation_descriptor(2, -4)));
  const HidSensorLayout& s = sensors.at(0);
  const std::uint8_t report[] = {2, 2, 1, 0x10, 0x05, 0x20, 0xF0, 0x30, 0x02, 0x00, 0x20};
  Eigen::Vector3d ypr;
  for (auto _ : state) {
    benchmark::DoNotOptimize(read_hid_orientation(s, report + 1, sizeof report - 1, {}, ypr));
    benchmark::DoNotOptimize(ypr);
  }
}
BENCHMARK(BM_SensorReportQuaternion);

void BM_SensorReportRotationMatrix(benchmark::State& state) {
  namespace ex = test::hid_examples;
  const auto sensors =
      locate_hid_orientation_sensors(HidDescriptor::parse(ex::device_orientation_matrix_only(2, ex::kArray)));
  const HidSensorLayout& s = sensors.at(0);
  const auto report = ex::sample_input_report(2, {80, -60, 0, 60, 80, 0, 0, 0, 100});
  Eigen::Vector3d ypr;
  for (auto _ : state) {
    benchmark::DoNotOptimize(read_hid_orientation(s, report.data() + 1, report.size() - 1, {}, ypr));
    benchmark::DoNotOptimize(ypr);
  }
}
BENCHMARK(BM_SensorReportRotationMatrix);

void BM_HubReport4Sites(benchmark::State& state) {
  HubReport r;
  r.site_count = 4;
  for (std::size_t k = 0; k < 4; ++k) {
    const auto q = ypr_to_quaternion(0.1 * static_cast<double>(k), 0.2, -0.3);
    r.sites[k].set_quaternion(q.w(), q.x(), q.y(), q.z());
    r.sites[k].status = hub::kSitePresent | hub::kSiteFresh;
  }
  const auto bytes = encode_hub_report(r);
  HubDecoder dec;
  HubReport out;
  for (auto _ : state) {
    dec.decode(bytes.data(), bytes.size(), out);
    for (std::size_t k = 0; k < 4; ++k) {
      Eigen::Vector3d ypr;
      out.sites[k].ypr(ypr);
      benchmark::DoNotOptimize(ypr);
      benchmark::DoNotOptimize(hub_site_utime(out, k, 1000));
    }
  }
}
BENCHMARK(BM_HubReport4Sites);

void source_bench(benchmark::State& state, bool hub_device) {
  fake_hid::reset();
  fake_hid::FakeDevice d;
  d.path = "/dev/hidraw0";
  d.vendor_id = 0x1209;
  d.product_id = 1;
  d.report_descriptor =
      hub_device ? hub_report_descriptor(4) : fake_hid::device_orientation_descriptor(2, -4);
  fake_hid::add_device(d);
  sensors::hid::HidSourceConfig c;
  c.selector.vendor_id = 0x1209;
  c.sites = hub_device ? std::vector<int>{0, 1, 2, 3} : std::vector<int>{0};
  sensors::hid::HidSource src(c);
  src.open();
  std::vector<std::uint8_t> report;
  if (hub_device) {
    HubReport r;
    r.site_count = 4;
    for (auto& s : r.sites) s.status = hub::kSitePresent | hub::kSiteFresh;
    report = encode_hub_report(r);
  } else {
    report = {2, 2, 1, 0x10, 0x05, 0x20, 0xF0, 0x30, 0x02, 0x00, 0x20};
  }
  std::vector<SiteSample> out;
  out.reserve(64);
  for (auto _ : state) {
    state.PauseTiming();
    fake_hid::queue_input(d.path, report);
    out.clear();
    state.ResumeTiming();
    src.read_available(out);
    benchmark::DoNotOptimize(out.data());
  }
  if (src.counters().corrupt_packets != 0) state.SkipWithError("reports rejected");
}
void BM_HidSourceOrientationReport(benchmark::State& state) {
  source_bench(state, false);
}
void BM_HidSourceHubReport(benchmark::State& state) {
  source_bench(state, true);
}
BENCHMARK(BM_HidSourceOrientationReport);
BENCHMARK(BM_HidSourceHubReport);

}  // namespace

BENCHMARK_MAIN();
