// poseview's per-event work, in-process: a snapshot of the shipped CMU body (forward kinematics and
// uncertainty of 38 points), its JSON, and the copy the LCM thread makes per pose. With
// tests/bench/bench_poseview.py (the daemon and the viewer as processes) this says where the viewer's
// CPU goes.
#include <benchmark/benchmark.h>

#include <cmath>

#include "io/body_skeleton_file.hpp"
#include "server/body_message.hpp"
#include "support/viewer_messages.hpp"
#include "viewer/message_router.hpp"
#include "viewer/skeleton_figure.hpp"
#include "viewer/snapshot_json.hpp"

namespace {

using namespace imupose;

struct Fixture {
  viewer::ViewModel model;
  viewer::MessageRouter router{model, {}, viewer::make_skeleton_figure};
  imupose::pose_t pose;
  std::vector<std::uint8_t> pose_bytes;

  Fixture() {
    const std::optional<BodySkeleton> body =
        io::default_body_skeleton("cmu_cgspeed", std::string(IMUPOSE_SOURCE_DIR) + "/models/body");
    imupose::skeleton_t sk = viewer::test::skeleton_message(body->num_dofs());
    server::set_body(sk, body);
    send("IMUPOSE_SKELETON", sk);
    send("IMUPOSE_SENSORS", viewer::test::sensor_frame_message(1, 1000));
    std::vector<double> angles(static_cast<std::size_t>(body->num_dofs()));
    for (std::size_t i = 0; i < angles.size(); ++i) angles[i] = 0.3 * std::sin(static_cast<double>(i));
    pose = viewer::test::pose_message(1, angles, 0.002);
    pose_bytes = viewer::test::encoded(pose);
    send("IMUPOSE_POSE", pose);
  }
  template <typename Msg>
  void send(const std::string& channel, const Msg& m) {
    const std::vector<std::uint8_t> b = viewer::test::encoded(m);
    router.route(channel, b.data(), static_cast<int>(b.size()), 1000);
  }
};

void BM_RoutePose(benchmark::State& state) {
  Fixture f;
  std::int64_t t = 1000;
  for (auto _ : state) {
    f.router.route("IMUPOSE_POSE", f.pose_bytes.data(), static_cast<int>(f.pose_bytes.size()), ++t);
  }
}
BENCHMARK(BM_RoutePose);

void BM_Snapshot(benchmark::State& state) {
  Fixture f;
  for (auto _ : state) benchmark::DoNotOptimize(f.model.snapshot(2000));
}
BENCHMARK(BM_Snapshot);

void BM_SnapshotJson(benchmark::State& state) {
  Fixture f;
  const viewer::Snapshot s = f.model.snapshot(2000);
  for (auto _ : state) benchmark::DoNotOptimize(viewer::snapshot_json(s));
  state.counters["bytes"] = static_cast<double>(viewer::snapshot_json(s).size());
}
BENCHMARK(BM_SnapshotJson);

}  // namespace

BENCHMARK_MAIN();
