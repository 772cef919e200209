// Which LCM URLs send poses beyond this host (the --check-config and start-up warning).
#include <gtest/gtest.h>

#include "server/lcm_reach.hpp"

namespace {

using imupose::server::lcm_multicast_ttl;
using imupose::server::lcm_reach_warning;

TEST(LcmReach, MulticastTtlFromTheUrl) {
  EXPECT_EQ(lcm_multicast_ttl("udpm://239.255.76.67:7667?ttl=0"), 0);
  EXPECT_EQ(lcm_multicast_ttl("udpm://239.255.76.67:7667?ttl=1"), 1);
  EXPECT_EQ(lcm_multicast_ttl("udpm://239.255.76.67:7667?recv_buf_size=2097152&ttl=32"), 32);
  EXPECT_EQ(lcm_multicast_ttl("udpm://239.255.76.67:7667"), 0);  // LCM's default
  EXPECT_EQ(lcm_multicast_ttl("udpm://239.255.76.67:7667?ttl=x"), -1);
  EXPECT_EQ(lcm_multicast_ttl("memq://"), -1);
  EXPECT_EQ(lcm_multicast_ttl("file:///tmp/x.lcmlog?mode=w"), -1);
}

TEST(LcmReach, WarnsOnlyWhenPosesLeaveTheHost) {
  EXPECT_EQ(lcm_reach_warning("udpm://239.255.76.67:7667?ttl=0"), "");
  EXPECT_EQ(lcm_reach_warning("udpm://239.255.76.67:7667"), "");
  EXPECT_EQ(lcm_reach_warning("memq://"), "");
  const std::string lan = lcm_reach_warning("udpm://239.255.76.67:7667?ttl=1");
  EXPECT_NE(lan.find("ttl=1"), std::string::npos);
  EXPECT_NE(lan.find("local network"), std::string::npos);
  EXPECT_NE(lan.find("Security and privacy"), std::string::npos);
  EXPECT_NE(lcm_reach_warning("udpm://239.255.76.67:7667?ttl=5").find("5 router hops"), std::string::npos);
}

}  // namespace
