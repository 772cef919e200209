// Defaults the tools must agree on, so that the output of one is the input of the next without
// options: posesynth writes the features posetrain trains on and poseserver computes.
#pragma once

namespace imupose::cli {

/// The sensor feature representation (--features) of posesynth, posetrain --manifest and poseeval:
/// gravity vectors in the sensor frame have no singularity at ±90° pitch, unlike pitch and roll.
inline constexpr const char* kDefaultFeatures = "gravity";

}  // namespace imupose::cli
