// Fuzz target for the sensor log reader: any input either parses or throws an imupose::Error (never
// crashes or throws anything else). What parses has valid site indices, finite angles and pitch in
// [-pi/2, pi/2], and survives a write/read round trip bit-exactly.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "io/sensor_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  imupose::io::SensorLog log;
  try {
    log = imupose::io::parse_sensor_log(in, "fuzz.csv");
  } catch (const imupose::Error&) {
    return 0;
  }
  for (const auto& s : log.samples) {
    if (s.site < 0 || s.site >= static_cast<int>(log.sites.size())) std::abort();
    if (!s.ypr.allFinite() || std::abs(s.ypr.y()) > 0.5 * imupose::kPi + 1e-6) std::abort();
  }
  std::ostringstream out;
  imupose::io::write_sensor_log(out, log);
  std::istringstream back_in(out.str());
  const imupose::io::SensorLog back = imupose::io::parse_sensor_log(back_in, "roundtrip.csv");
  if (back.samples.size() != log.samples.size() || back.sites != log.sites) std::abort();
  for (std::size_t i = 0; i < log.samples.size(); ++i)
    if (back.samples[i].ypr != log.samples[i].ypr || back.samples[i].utime != log.samples[i].utime)
      std::abort();
  return 0;
}
