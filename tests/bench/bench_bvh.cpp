// BVH parsing and forward kinematics speed on the largest CMU walking clip (05_01, 599 frames x 96
// channels) read from $IMUPOSE_DATA_ROOT; falls back to a synthetic file of the same shape.
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>

#include "imupose/motion/bvh.hpp"
#include "imupose/motion/kinematics.hpp"

namespace {

std::string load_text() {
  const char* root = std::getenv("IMUPOSE_DATA_ROOT");
  if (root) {
    std::ifstream in(std::string(root) + "/cmu-mb/walking/05_01.bvh", std::ios::binary);
    if (in) {
      std::ostringstream ss;
      ss << in.rdbuf();
      return ss.str();
    }
  }
  // Synthetic: a 31-joint chain, 96 channels, 600 frames of 8-character values.
  std::ostringstream s;
  s << "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation "
       "Xrotation\n";
  for (int j = 1; j < 31; ++j)
    s << "JOINT j" << j << "\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n";
  for (int j = 0; j < 31; ++j) s << "}\n";
  s << "MOTION\nFrames: 600\nFrame Time: 0.0083333\n";
  for (int f = 0; f < 600; ++f) {
    for (int c = 0; c < 96; ++c) s << (c ? " " : "") << -12.3456 + 0.01 * (f + c);
    s << "\n";
  }
  return s.str();
}

const std::string& text() {
  static const std::string t = load_text();
  return t;
}

void BM_ReadBvh600Frames(benchmark::State& state) {
  for (auto _ : state) {
    imupose::Motion m = imupose::read_bvh(std::string_view(text()), "bench");
    benchmark::DoNotOptimize(m.frames.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text().size()));
}
BENCHMARK(BM_ReadBvh600Frames)->Unit(benchmark::kMillisecond);

void BM_ForwardKinematicsPerFrame(benchmark::State& state) {
  const imupose::Motion m = imupose::read_bvh(std::string_view(text()), "bench");
  const imupose::ForwardKinematics fk(m.skeleton);
  imupose::Pose pose = fk.make_pose();
  int f = 0;
  for (auto _ : state) {
    fk.compute(m.frame(f), pose);
    benchmark::DoNotOptimize(pose.global_position.data());
    f = (f + 1) % m.num_frames();
  }
}
BENCHMARK(BM_ForwardKinematicsPerFrame)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
