// Defaults and limits the tools must agree on, so that the output of one is the input of the next
// without options (posesynth writes the features posetrain trains on and poseserver computes) and
// posetrain and poseeval accept the same training sizes.
#pragma once

#include <cstdint>

namespace imupose::cli {

/// The sensor feature representation (--features) of posesynth, posetrain --manifest and poseeval:
/// gravity vectors in the sensor frame have no singularity at ±90° pitch, unlike pitch and roll.
inline constexpr const char* kDefaultFeatures = "gravity";

/// GP training frames per activity: a GP on M frames holds an M x M kernel matrix and factorises it
/// in O(M^3); 20000 frames are 3.2 GB and hours of CPU, the most a person-specific model can take.
inline constexpr std::int64_t kMaxGpFramesPerActivity = 20'000;
/// The activity window (Eq. 7) length: 1000 frames are half a minute at 30 Hz, far beyond any
/// activity transition, and keep the estimator's per-frame buffers small.
inline constexpr std::int64_t kMaxWindowFrames = 1000;
/// SVM training frames per activity: the SMO solver makes O(n^2) kernel evaluations per pass.
inline constexpr std::int64_t kMaxSvmFramesPerActivity = 100'000;

}  // namespace imupose::cli
