// Sensor noise parameters from a YAML file (io/yaml_reader.hpp), and the --noise option's parser.
//
//   white_sd_deg: 0.7          # white noise on each of yaw, pitch, roll          [0, 180]
//   bias_sd_deg: 1.0           # stationary s.d. of the drifting pitch/roll bias  [0, 180]
//   bias_tau_s: 30             # its correlation time                             [0.001, 1e6]
//   yaw_walk_deg_per_sqrt_s: 0.065                                              # [0, 180]
//   quantum_deg: 0.01          # output resolution (BNO08x: 0.01 deg)             [0, 90]
//   dropout_rate_hz: 0.2       # dropouts started per second                      [0, 1000]
//   dropout_mean_s: 0.03       # mean dropout length (the last reading is held)   [0, 3600]
//
// The "%YAML:1.0" line is optional (as for every YAML file the tools read). A value outside its range
// is a FormatError naming the key as written and the value in the file's unit.
// Missing keys take the value of `base:` (none | default, default: none); unknown keys are errors
// (a typo must not silently mean "no noise"). Degrees in the file, radians in NoiseParams.
#pragma once

#include "imupose/motion/sensor_noise.hpp"

#include <string>

namespace imupose::io {

/// Reads a noise YAML file. Throws Error (no such file), FormatError (not YAML, unknown key, non-number,
/// out of range; all problems listed) or InvalidArgument (an inconsistent combination).
[[nodiscard]] NoiseParams load_noise_params(const std::string& path);

/// The --noise option: "none", "default", "white:DEG", or a YAML file path.
[[nodiscard]] NoiseParams noise_from_spec(const std::string& spec);

}  // namespace imupose::io
