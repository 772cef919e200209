#include <gtest/gtest.h>

#include "viewer/site_state.hpp"

namespace {

using namespace imupose::viewer;

constexpr SiteState kOk = SiteState::kOk;
constexpr SiteState kDegraded = SiteState::kDegraded;
constexpr SiteState kMissing = SiteState::kMissing;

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
  EXPECT_EQ(site_states(e, 5, 500'000), (std::vector<SiteState>{kMissing, kMissing}));
}

TEST(SiteStates, FlaggedSiteIsDegradedWhilePosesFlow) {
  SiteEvidence e = four_sites();
  e.pose_degraded_mask = 0b0100;
  EXPECT_EQ(site_states(e, 1'100'000, 500'000), (std::vector<SiteState>{kOk, kOk, kDegraded, kOk}));
}

TEST(SiteStates, NeverSampledIsMissing) {
  SiteEvidence e = four_sites();
  e.sample_utime[1] = 0;
  EXPECT_EQ(site_states(e, 1'000'000, 500'000), (std::vector<SiteState>{kOk, kMissing, kOk, kOk}));
}

TEST(SiteStates, ANewerStatusDecides) {
  SiteEvidence e = four_sites();
  e.pose_degraded_mask = 0b1000;
  e.status_state = {0, 1, 0, 2};
  e.status_received_us = 1'000'001;
  EXPECT_EQ(site_states(e, 1'000'001, 500'000), (std::vector<SiteState>{kOk, kDegraded, kOk, kMissing}));
}

TEST(SiteStates, ANewerPoseDecidesButDoesNotReviveAMissingSiteItStillFlags) {
  SiteEvidence e = four_sites();
  e.status_state = {2, 1, 0, 2};
  e.status_received_us = 999'999;
  e.pose_degraded_mask = 0b1000;  // site 3 still flagged (held value), site 0 fresh again
  EXPECT_EQ(site_states(e, 1'000'000, 500'000), (std::vector<SiteState>{kOk, kOk, kOk, kMissing}));
}

TEST(SiteStates, AStatusThatDoesNotNameASiteLeavesItToThePose) {
  SiteEvidence e = four_sites();
  e.pose_received_us = 1'000'000;
  e.status_state = {-1, -1, -1, 2};
  e.status_received_us = 1'200'000;
  e.pose_degraded_mask = 0b0001;
  EXPECT_EQ(site_states(e, 1'200'000, 500'000), (std::vector<SiteState>{kDegraded, kOk, kOk, kMissing}));
}

TEST(SiteStates, StoppedPosesAndAQuietStatusLeaveNothingKnown) {
  SiteEvidence e = four_sites();
  e.status_state = {0, 0, 0, 0};
  e.status_received_us = 1'000'000;
  // the poses stalled, but the status is current: it decides
  EXPECT_EQ(site_states(e, 1'600'000, 500'000), (std::vector<SiteState>(4, kOk)));
  // exactly at the limits both still count
  EXPECT_EQ(site_states(e, 1'000'000 + kStatusSilenceUs, 500'000), (std::vector<SiteState>(4, kOk)));
  EXPECT_EQ(site_states(e, 1'000'001 + kStatusSilenceUs, 500'000), (std::vector<SiteState>(4, kMissing)));
  // without any status, the pose alone counts until it stalls
  SiteEvidence p = four_sites();
  EXPECT_EQ(site_states(p, 1'500'000, 500'000), (std::vector<SiteState>(4, kOk)));
  EXPECT_EQ(site_states(p, 1'500'001, 500'000), (std::vector<SiteState>(4, kMissing)));
}

}  // namespace
