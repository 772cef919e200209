#include <gtest/gtest.h>

#include "viewer/site_state.hpp"

namespace {

using namespace imupose::viewer;

SiteEvidence four_sites() {
  SiteEvidence e;
  e.num_sites = 4;
  e.pose_received_us = 1'000'000;
  e.sample_utime = {10, 20, 30, 40};
  return e;
}

TEST(SiteStates, NothingReceivedIsMissing) {
  SiteEvidence e;
  e.num_sites = 2;
  EXPECT_EQ(site_states(e, 5, 500'000), (std::vector<SiteState>{SiteState::kMissing, SiteState::kMissing}));
}

TEST(SiteStates, FlaggedSiteIsDegradedWhilePosesFlow) {
  SiteEvidence e = four_sites();
  e.pose_degraded_mask = 0b0100;
  EXPECT_EQ(site_states(e, 1'100'000, 500'000),
            (std::vector<SiteState>{SiteState::kOk, SiteState::kOk, SiteState::kDegraded, SiteState::kOk}));
}

TEST(SiteStates, FlaggedSiteIsMissingOnceThePosesStop) {
  SiteEvidence e = four_sites();
  e.pose_degraded_mask = 0b1000;
  const auto s = site_states(e, 1'000'000 + 500'001, 500'000);
  EXPECT_EQ(s, (std::vector<SiteState>{SiteState::kOk, SiteState::kOk, SiteState::kOk, SiteState::kMissing}));
  // exactly at the limit the stream has not stalled yet
  EXPECT_EQ(site_states(e, 1'500'000, 500'000)[3], SiteState::kDegraded);
}

TEST(SiteStates, NeverSampledOrSensorDownIsMissing) {
  SiteEvidence e = four_sites();
  e.sample_utime[1] = 0;
  e.sensor_down = {false, false, true, false};
  EXPECT_EQ(
      site_states(e, 1'000'000, 500'000),
      (std::vector<SiteState>{SiteState::kOk, SiteState::kMissing, SiteState::kMissing, SiteState::kOk}));
}

TEST(SplitSites, CommaSeparatedNames) {
  EXPECT_EQ(split_sites("left_wrist,right_wrist"), (std::vector<std::string>{"left_wrist", "right_wrist"}));
  EXPECT_EQ(split_sites("left_shin"), (std::vector<std::string>{"left_shin"}));
  EXPECT_TRUE(split_sites("").empty());
  EXPECT_EQ(split_sites("a,,b"), (std::vector<std::string>{"a", "b"}));
}

}  // namespace
