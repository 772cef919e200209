// The view model through the message router: bytes by channel in, snapshot out.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/chain_figure.hpp"
#include "support/viewer_messages.hpp"
#include "viewer/message_router.hpp"
#include "viewer/snapshot_json.hpp"
#include "viewer/view_model.hpp"

namespace {

using namespace imupose::viewer;
using namespace imupose::viewer::test;

FigureFactory chain_figures(int* built = nullptr) {
  return [built](const imupose::skeleton_t& s, std::string&) -> std::shared_ptr<const FigureModel> {
    if (built != nullptr) ++*built;
    return std::make_shared<ChainFigure>(s.num_joints);
  };
}

template <typename Msg>
void send(MessageRouter& r, const std::string& channel, const Msg& m, std::int64_t t) {
  const std::vector<std::uint8_t> b = encoded(m);
  r.route(channel, b.data(), static_cast<int>(b.size()), t);
}

TEST(ViewModel, PoseBecomesPositionsActivitiesAndSites) {
  ViewModel model;
  MessageRouter router(model, {}, chain_figures());
  const ViewerChannels ch;
  send(router, ch.skeleton, skeleton_message(2), 100);
  send(router, ch.sensors, sensor_frame_message(7, 900), 1000);
  send(router, ch.pose, pose_message(7, {0.5 * M_PI, 0.0}, 0.04, 0b0010), 1000);
  const Snapshot s = model.snapshot(1500);
  ASSERT_TRUE(s.has_pose);
  EXPECT_EQ(s.seq, 7);
  EXPECT_EQ(s.model_id, "test.imp:1234");
  ASSERT_EQ(s.points.size(), 3u);
  EXPECT_NEAR(s.points[2].y(), 2.0, 1e-12);
  EXPECT_NEAR(s.points[2].x(), 0.0, 1e-12);
  EXPECT_NEAR(s.point_sigma_m[2], std::sqrt(0.04 * 4 + 0.04 * 1), 1e-12);
  EXPECT_EQ(s.point_parents, (std::vector<int>{-1, 0, 1}));
  EXPECT_EQ(s.site_states,
            (std::vector<SiteState>{SiteState::kOk, SiteState::kDegraded, SiteState::kOk, SiteState::kOk}));
  EXPECT_DOUBLE_EQ(s.site_age_s[0], 500e-6);
  EXPECT_DOUBLE_EQ(s.pose_age_s, 500e-6);
  EXPECT_EQ(s.pose_rate_hz, 1.0);

  const nlohmann::json j = nlohmann::json::parse(snapshot_json(s));
  EXPECT_EQ(j["window_class"], "walk");
  EXPECT_EQ(j["frame_class"], "run");
  EXPECT_EQ(j["activities"][0]["weight"], 0.75);
  EXPECT_EQ(j["sites"][1]["state"], "degraded");
  EXPECT_EQ(j["status"], nlohmann::json::array({"degraded"}));
  EXPECT_EQ(j["latency_us"], 42);
  EXPECT_NEAR(j["points"][2]["p"][1].get<double>(), 2.0, 1e-12);
  EXPECT_EQ(j["points"][1]["parent"], 0);
}

// pose_t with one variance per joint (num_variance == num_joints): each joint's own variance moves the
// points below it; the low-confidence bit is one of the snapshot's status flags.
TEST(ViewModel, PerJointVarianceAndLowConfidence) {
  ViewModel model;
  MessageRouter router(model, {}, chain_figures());
  const ViewerChannels ch;
  send(router, ch.skeleton, skeleton_message(2), 100);
  imupose::pose_t p = pose_message(3, {0.5 * M_PI, 0.0});
  p.num_variance = 2;
  p.variance = {0.04, 0.01};
  p.status = imupose::pose_t::STATUS_LOW_CONFIDENCE;
  send(router, ch.pose, p, 1000);
  const Snapshot s = model.snapshot(1500);
  ASSERT_EQ(s.point_sigma_m.size(), 3u);
  EXPECT_NEAR(s.point_sigma_m[1], std::sqrt(0.04 * 1), 1e-12);
  EXPECT_NEAR(s.point_sigma_m[2], std::sqrt(0.04 * 4 + 0.01 * 1), 1e-12);
  const nlohmann::json j = nlohmann::json::parse(snapshot_json(s));
  EXPECT_EQ(j["status"], nlohmann::json::array({"low_confidence"}));
}

TEST(ViewModel, SiteStatesFollowTheDaemonsStatus) {
  ViewModel model(500'000);
  MessageRouter router(model, {}, chain_figures());
  const ViewerChannels ch;
  send(router, ch.skeleton, skeleton_message(2), 100);
  send(router, ch.pose, pose_message(1, {0, 0}, 0.0, 0b1000), 1'000'000);
  EXPECT_EQ(model.snapshot(1'010'000).site_states[3], SiteState::kDegraded);  // the pose flags it
  // The poses stop; the daemon says why, site by site (body_sites in another order than the skeleton's).
  imupose::status_t st = status_message({2, 0, 1, 0});
  st.body_sites = {"right_shin", "left_wrist", "right_wrist", "left_shin"};
  send(router, ch.status, st, 1'020'000);
  EXPECT_EQ(
      model.snapshot(1'030'000).site_states,
      (std::vector<SiteState>{SiteState::kOk, SiteState::kDegraded, SiteState::kOk, SiteState::kMissing}));
  // A pose that still flags the missing site (its held value) does not bring it back; one that no
  // longer flags it does.
  send(router, ch.pose, pose_message(2, {0, 0}, 0.0, 0b1000), 1'040'000);
  EXPECT_EQ(model.snapshot(1'040'000).site_states[3], SiteState::kMissing);
  send(router, ch.pose, pose_message(3, {0, 0}), 1'050'000);
  EXPECT_EQ(model.snapshot(1'050'000).site_states, (std::vector<SiteState>(4, SiteState::kOk)));
}

TEST(ViewModel, QuietDaemonLeavesEverySiteMissing) {
  ViewModel model(500'000);
  MessageRouter router(model, {}, chain_figures());
  const ViewerChannels ch;
  send(router, ch.skeleton, skeleton_message(2), 100);
  send(router, ch.pose, pose_message(1, {0, 0}), 1'000'000);
  send(router, ch.status, status_message({0, 0, 0, 0}), 1'000'000);
  EXPECT_EQ(model.snapshot(1'000'000 + kStatusSilenceUs).site_states[0], SiteState::kOk);  // status current
  EXPECT_EQ(model.snapshot(1'000'001 + kStatusSilenceUs).site_states,
            (std::vector<SiteState>(4, SiteState::kMissing)));
}

TEST(MessageRouter, StatusOfAnotherTypeVersionIsSkippedWithOneWarning) {
  ViewModel model;
  std::vector<std::string> warnings;
  MessageRouter router(model, {}, chain_figures(), [&](const std::string& w) { warnings.push_back(w); });
  // A status_t as an older poseserver encoded it: another fingerprint in the first 8 bytes.
  std::vector<std::uint8_t> old = encoded(status_message({0, 0, 0, 0}));
  old[0] ^= 0x5a;
  for (int k = 0; k < 3; ++k) router.route("IMUPOSE_STATUS", old.data(), static_cast<int>(old.size()), k);
  EXPECT_EQ(router.undecodable(), 3);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0],
            "poseview: skipping messages on IMUPOSE_STATUS that do not decode as imupose.status_t (another "
            "version of the type, e.g. a recording of an older poseserver; said once per channel)");
  // the pose channel warns on its own
  router.route("IMUPOSE_POSE", old.data(), static_cast<int>(old.size()), 4);
  EXPECT_EQ(warnings.size(), 2u);
}

TEST(ViewModel, FigureRebuiltOnlyWhenTheSkeletonChanges) {
  int built = 0;
  ViewModel model;
  MessageRouter router(model, {}, chain_figures(&built));
  const ViewerChannels ch;
  imupose::skeleton_t s = skeleton_message(2);
  for (int t = 0; t < 3; ++t) {
    s.utime = t;  // the 1 Hz repetition differs only in its time stamp
    send(router, ch.skeleton, s, t);
  }
  EXPECT_EQ(built, 1);
  send(router, ch.skeleton, skeleton_message(3, "other.imp:99"), 5);
  EXPECT_EQ(built, 2);
  EXPECT_EQ(model.snapshot(5).point_names.size(), 4u);
}

TEST(ViewModel, WrongAngleCountIsAProblemNotAFigure) {
  ViewModel model;
  MessageRouter router(model, {}, chain_figures());
  const ViewerChannels ch;
  send(router, ch.skeleton, skeleton_message(2), 100);
  send(router, ch.pose, pose_message(1, {0, 0, 0}), 1000);
  const Snapshot s = model.snapshot(1000);
  EXPECT_TRUE(s.points.empty());
  EXPECT_EQ(s.problem, "pose has 3 joint angles; the skeleton expects 2");
}

TEST(MessageRouter, UndecodableBytesAreCounted) {
  ViewModel model;
  MessageRouter router(model, {}, chain_figures());
  const std::uint8_t junk[5] = {1, 2, 3, 4, 5};
  router.route("IMUPOSE_POSE", junk, 5, 1);
  router.route("IMUPOSE_SKELETON", junk, 5, 1);
  router.route("SOMETHING_ELSE", junk, 5, 1);
  EXPECT_EQ(router.undecodable(), 2);
  EXPECT_FALSE(model.snapshot(1).has_pose);
}

TEST(ViewModel, ClearStreamForgetsPoses) {
  ViewModel model;
  MessageRouter router(model, {}, chain_figures());
  send(router, "IMUPOSE_SKELETON", skeleton_message(2), 100);
  send(router, "IMUPOSE_POSE", pose_message(1, {0, 0}), 1000);
  const std::uint64_t v = model.changes().version();
  model.clear_stream();
  EXPECT_GT(model.changes().version(), v);
  const Snapshot s = model.snapshot(1000);
  EXPECT_FALSE(s.has_pose);
  EXPECT_EQ(s.point_names.size(), 3u);  // the skeleton stays
}

}  // namespace

namespace {

TEST(SnapshotJson, EscapesTextAndWritesNoNonFiniteNumbers) {
  imupose::viewer::Snapshot s;
  s.model_id = "a \"quoted\"\\name\n";
  s.point_names = {"p"};
  s.point_parents = {-1};
  s.points = {Eigen::Vector3d(0.125, -1.5, 1e-7)};
  s.point_sigma_m = {std::nan("")};
  const nlohmann::json j = nlohmann::json::parse(imupose::viewer::snapshot_json(s));
  EXPECT_EQ(j["model_id"], "a \"quoted\"\\name\n");
  EXPECT_EQ(j["points"][0]["p"], nlohmann::json::array({0.125, -1.5, 1e-7}));
  EXPECT_TRUE(j["points"][0]["sigma_m"].is_null());
  EXPECT_EQ(j["status"], nlohmann::json::array());
  EXPECT_EQ(j["seq"], -1);
}

}  // namespace
