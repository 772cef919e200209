// poseview's own multicast receiver against LCM's publisher, through a real socket inside the private
// network namespace (scripts/netns-run): short and fragmented messages arrive whole and in order, each
// with a receive time; the live source delivers them in batches on its own thread.
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "support/viewer_messages.hpp"
#include "viewer/lcm_follower.hpp"
#include "viewer/udpm_receiver.hpp"

namespace {

using namespace imupose::viewer;

TEST(UdpmReceiver, ReceivesWhatLcmPublishes) {
  const std::string url = "udpm://239.255.76.67:7671?ttl=0";
  UdpmReceiver receiver(*parse_udpm_url(url));
  lcm::LCM publisher(url);
  ASSERT_TRUE(publisher.good());
  // 10 bytes (one datagram), 1400 (the largest short message), 5000 and 100000 (fragmented; within
  // any default socket buffer, since nothing reads until all are sent)
  const std::vector<std::size_t> sizes = {10, 1400, 5000, 100000};
  const std::int64_t before = wall_clock_us();
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    std::vector<std::uint8_t> payload(sizes[k]);
    for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<std::uint8_t>(i * 13 + k);
    ASSERT_EQ(
        publisher.publish("CH" + std::to_string(k), payload.data(), static_cast<unsigned>(payload.size())),
        0);
  }
  std::vector<std::string> channels;
  std::vector<std::size_t> got_sizes;
  bool contents_ok = true;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (channels.size() < sizes.size() && std::chrono::steady_clock::now() < deadline) {
    if (!receiver.wait(100)) continue;
    receiver.drain(
        [&](const std::string& channel, const std::uint8_t* data, std::size_t size, std::int64_t t) {
          const std::size_t k = channels.size();
          channels.push_back(channel);
          got_sizes.push_back(size);
          for (std::size_t i = 0; i < size; ++i)
            contents_ok = contents_ok && data[i] == static_cast<std::uint8_t>(i * 13 + k);
          EXPECT_GE(t, before - 1000);
          EXPECT_LE(t, wall_clock_us() + 1000);
        });
  }
  EXPECT_EQ(channels, (std::vector<std::string>{"CH0", "CH1", "CH2", "CH3"}));
  EXPECT_EQ(got_sizes, sizes);
  EXPECT_TRUE(contents_ok);
  EXPECT_EQ(receiver.dropped(), 0);
}

bool wait_until(const std::function<bool()>& done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

TEST(LcmFollower, DeliversInBatchesWithReceiveTimes) {
  const std::string url = "udpm://239.255.76.67:7672?ttl=0";
  ViewModel model;
  MessageRouter router(model, {}, [](const imupose::skeleton_t&, std::string&) { return nullptr; });
  LcmFollower follower(url, router, model.changes());
  lcm::LCM publisher(url);
  ASSERT_TRUE(publisher.good());
  const std::uint64_t before = model.changes().version();
  for (int k = 1; k <= 20; ++k) {
    const imupose::pose_t pose = test::pose_message(k, {0.0, 0.0});
    ASSERT_EQ(publisher.publish("IMUPOSE_POSE", &pose), 0);
  }
  ASSERT_TRUE(wait_until([&] { return model.snapshot(wall_clock_us()).seq == 20; }));
  // 20 poses published at once arrive in fewer batches than poses: fewer versions than messages
  EXPECT_LT(model.changes().version() - before, 20u);
  const Snapshot s = model.snapshot(wall_clock_us());
  EXPECT_EQ(s.pose_rate_hz, 20.0);  // every pose's receive time counts, not one per batch
  EXPECT_GE(s.pose_age_s, 0.0);
  EXPECT_LT(s.pose_age_s, 10.0);
}

}  // namespace
