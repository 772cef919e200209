// poseview's own multicast receiver against LCM's publisher, through a real socket inside the private
// network namespace (scripts/netns-run): short and fragmented messages arrive whole and in order, each
// with a receive time, and a batch takes everything that queued meanwhile.
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <string>
#include <vector>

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

}  // namespace
