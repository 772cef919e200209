// The unit every sensor input produces and the sensor log stores: one orientation reading of one body
// site. Parsers (RVC, HID reports), the daemon's transports, replay and the log reader all speak it.
#pragma once

#include <Eigen/Core>

#include <cstdint>

namespace imupose {

/// One orientation reading of one body site, as the device reported it.
struct SiteSample {
  int site = -1;                 ///< index into the configured site list (e.g. 0..3 for the 4 sites)
  std::int64_t utime = 0;        ///< host receive time (or device time mapped to host), microseconds
  Eigen::Vector3d ypr{0, 0, 0};  ///< yaw, pitch, roll, radians, Z-Y'-X'' intrinsic (sensor frame in world)
};

}  // namespace imupose
