// Fuzz target for the BVH reader: any input either parses or throws imupose::FormatError (never
// crashes, hangs, over-allocates or throws anything else). What parses must survive the clean-up,
// forward kinematics and a write/read round trip with the same shape.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "imupose/motion/bvh.hpp"
#include "imupose/motion/kinematics.hpp"
#include "imupose/motion/motion_cleanup.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  imupose::Motion m;
  try {
    m = imupose::read_bvh(text, "fuzz.bvh");
  } catch (const imupose::FormatError&) {
    return 0;
  }
  if (m.frames.cols() != m.skeleton.num_channels() || m.skeleton.num_joints() == 0) std::abort();
  if (m.num_frames() > 0) {
    const imupose::ForwardKinematics fk(m.skeleton);
    imupose::Pose p = fk.make_pose();
    fk.compute(m.frame(m.num_frames() - 1), p);
    (void)imupose::count_leading_non_motion_frames(m);
  }
  // Round trip (huge values may print as inf and fail to re-parse: those must be FormatErrors).
  try {
    const imupose::Motion r = imupose::read_bvh(imupose::write_bvh(m), "roundtrip.bvh");
    if (r.skeleton.num_joints() != m.skeleton.num_joints() || r.num_frames() != m.num_frames()) std::abort();
  } catch (const imupose::FormatError&) {
  }
  return 0;
}
