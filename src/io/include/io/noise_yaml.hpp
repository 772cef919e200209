// Sensor noise parameters from a YAML file (io/yaml_reader.hpp), and the --noise option's parser.
//
//   %YAML:1.0
//   ---
//   white_sd_deg: 0.7          # white noise on each of yaw, pitch, roll
//   bias_sd_deg: 1.0           # stationary s.d. of the drifting pitch/roll bias
//   bias_tau_s: 30             # its correlation time
//   yaw_walk_deg_per_sqrt_s: 0.065
//   quantum_deg: 0.01          # output resolution (BNO08x: 0.01 deg)
//   dropout_rate_hz: 0.2       # dropouts started per second
//   dropout_mean_s: 0.03       # mean dropout length (the last reading is held)
//
// Missing keys take the value of `base:` (none | default, default: none); unknown keys are errors
// (a typo must not silently mean "no noise"). Degrees in the file, radians in NoiseParams.
#pragma once

#include "imupose/motion/sensor_noise.hpp"

#include <string>

namespace imupose::io {

/// Reads a noise YAML file. Throws Error (cannot open), FormatError (not YAML, unknown key, non-number;
/// all problems listed) or InvalidArgument (a value out of range, naming the key).
[[nodiscard]] NoiseParams load_noise_params(const std::string& path);

/// The --noise option: "none", "default", "white:DEG", or a YAML file path.
[[nodiscard]] NoiseParams noise_from_spec(const std::string& spec);

}  // namespace imupose::io
