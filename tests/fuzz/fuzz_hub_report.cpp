// Fuzz target: body-hub report decoder. Never throws or crashes; a report it accepts re-encodes to
// exactly the same bytes (the decoder keeps nothing back and invents nothing), and its angles are finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "imupose/sensors/hub_report.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imupose::HubDecoder dec;
  imupose::HubReport r;
  if (!dec.decode(data, size, r)) {
    if (dec.counters().rejected() != 1) std::abort();
    return 0;
  }
  std::vector<std::uint8_t> again(imupose::hub::report_size(r.site_count));
  if (imupose::encode_hub_report(r, again.data(), again.size()) != size) std::abort();
  // Byte 13 of every site block is reserved: the decoder ignores it and the encoder writes 0, so it
  // (and then the CRC) may differ; everything else must be identical.
  bool reserved_zero = true;
  for (std::size_t i = 0; i < size; ++i) {
    const bool reserved = i >= imupose::hub::kHeaderBytes && i < size - imupose::hub::kCrcBytes &&
                          (i - imupose::hub::kHeaderBytes) % imupose::hub::kSiteBytes == 13;
    const bool crc = i >= size - imupose::hub::kCrcBytes;
    if (reserved && data[i] != 0) reserved_zero = false;
    if (!reserved && !crc && again[i] != data[i]) std::abort();
  }
  if (reserved_zero && std::memcmp(again.data(), data, size) != 0) std::abort();
  for (std::size_t k = 0; k < r.site_count; ++k) {
    Eigen::Vector3d ypr;
    if (r.sites[k].ypr(ypr) && !ypr.allFinite()) std::abort();
    (void)imupose::hub_site_utime(r, k, 1000000);
  }
  return 0;
}
