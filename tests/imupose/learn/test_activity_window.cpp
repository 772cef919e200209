// ActivityWindow (Eq. 7 histogram): exact weights, start-of-stream normalisation, lag after a switch,
// time windows, probability-weighted accumulation, allocation-free updates, WindowSettings validation
// (its model-file codec is tested in model/test_model_file_sections.cpp).
#include "support/alloc_counter.hpp"  // first: replaces operator new, enables Eigen's malloc check

#include "imupose/learn/activity_window.hpp"

#include <gtest/gtest.h>

#include <random>

namespace imupose {
namespace {

WindowSettings frames(int w) {
  WindowSettings s;
  s.frames = w;
  return s;
}

TEST(ActivityWindow, WeightsAreCountsOverFramesSeen) {
  ActivityWindow win(3, frames(15));
  EXPECT_EQ(win.argmax(), -1);
  EXPECT_EQ(win.weights().sum(), 0.0);
  win.update(2);
  EXPECT_EQ(win.weights()(2), 1.0);  // first frame: normalised over the frames seen
  EXPECT_EQ(win.argmax(), 2);
  for (int i = 0; i < 9; ++i) win.update(0);
  EXPECT_DOUBLE_EQ(win.weights()(0), 9.0 / 10.0);
  EXPECT_DOUBLE_EQ(win.weights()(2), 1.0 / 10.0);
  for (int i = 0; i < 5; ++i) win.update(1);  // 15 frames: 9 x 0, 5 x 1, 1 x 2
  EXPECT_EQ(win.frames_in_window(), 15U);
  EXPECT_DOUBLE_EQ(win.weights()(0), 9.0 / 15.0);
  EXPECT_DOUBLE_EQ(win.weights()(1), 5.0 / 15.0);
  EXPECT_DOUBLE_EQ(win.weights()(2), 1.0 / 15.0);
  win.update(1);  // the class-2 frame leaves the window
  EXPECT_EQ(win.weights()(2), 0.0);
  EXPECT_DOUBLE_EQ(win.weights()(1), 6.0 / 15.0);
  EXPECT_NEAR(win.weights().sum(), 1.0, 1e-15);
  win.reset();
  EXPECT_EQ(win.frames_in_window(), 0U);
  EXPECT_EQ(win.argmax(), -1);
}

TEST(ActivityWindow, ArgmaxLagsASwitchByHalfAWindow) {
  for (int w : {5, 15, 31}) {
    ActivityWindow win(2, frames(w));
    for (int i = 0; i < 100; ++i) win.update(0);
    int lag = 0;
    win.update(1);
    while (win.argmax() != 1) {
      win.update(1);
      ++lag;
    }
    EXPECT_EQ(lag, w / 2) << "w = " << w;  // the window needs floor(w/2)+1 votes for the new class
  }
}

TEST(ActivityWindow, TieGoesToTheNewestFramesClass) {
  ActivityWindow win(3, frames(4));
  win.update(0);
  win.update(0);
  win.update(2);
  win.update(2);
  EXPECT_EQ(win.argmax(), 2);
  win.reset();
  win.update(2);
  win.update(2);
  win.update(0);
  win.update(0);
  EXPECT_EQ(win.argmax(), 0);
}

TEST(ActivityWindow, TimeWindowHoldsFramesOfTheLastSpan) {
  WindowSettings s;
  s.seconds = 0.1;
  s.max_rate_hz = 500;
  for (const auto& [rate, expected] : {std::pair{100, 10U}, std::pair{50, 5U}, std::pair{125, 13U}}) {
    ActivityWindow win(2, s);
    const std::int64_t dt = 1000000 / rate;
    for (int i = 0; i < 200; ++i) win.update(i % 2, i * dt);
    // (t_now - span, t_now]: 100 ms at 100 Hz is frames t_now-90ms .. t_now = 10 frames; at 125 Hz
    // (8 ms) frames t_now - 96 ms .. t_now = 13 frames.
    EXPECT_EQ(win.frames_in_window(), expected) << rate << " Hz";
    EXPECT_EQ(win.overflowed(), 0U);
  }
  // A rate above max_rate_hz fills the ring: the oldest frames are dropped and counted.
  s.max_rate_hz = 50;
  ActivityWindow fast(2, s);
  for (int i = 0; i < 100; ++i) fast.update(0, std::int64_t{5000} * i);  // 200 Hz
  EXPECT_EQ(fast.frames_in_window(), fast.capacity());
  EXPECT_GT(fast.overflowed(), 0U);
  // Backwards timestamps: no time passes, nothing expires early.
  s.max_rate_hz = 1000;
  ActivityWindow back(2, s);
  back.update(0, 1000000);
  back.update(1, 500000);  // stamped as 1.0 s
  back.update(1, 1050000);
  EXPECT_EQ(back.frames_in_window(), 3U);
  back.update(1, 1100000);  // 100 ms after 1.0 s: both frames stamped 1.0 s leave
  EXPECT_EQ(back.frames_in_window(), 2U);
  EXPECT_EQ(back.weights()(1), 1.0);
}

TEST(ActivityWindow, ProbabilityWeightedIsTheWindowMean) {
  WindowSettings s = frames(7);
  s.probability_weighted = true;
  ActivityWindow win(3, s);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.01, 1.0);
  std::vector<Eigen::Vector3d> history;
  for (int t = 0; t < 50; ++t) {
    Eigen::Vector3d p(u(rng), u(rng), u(rng));
    p /= p.sum();
    history.push_back(p);
    win.update_probabilities(p);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    const int first = std::max(0, t - 6);
    for (int i = first; i <= t; ++i) mean += history[static_cast<std::size_t>(i)];
    mean /= static_cast<double>(t - first + 1);
    ASSERT_LT((win.weights() - mean).cwiseAbs().maxCoeff(), 1e-14) << "frame " << t;
  }
  // Without the option, probabilities vote for their argmax.
  ActivityWindow votes(3, frames(7));
  votes.update_probabilities(Eigen::Vector3d(0.2, 0.5, 0.3));
  EXPECT_EQ(votes.weights()(1), 1.0);
}

TEST(ActivityWindow, UpdatesAreAllocationFree) {
  WindowSettings s;
  s.seconds = 0.05;
  s.probability_weighted = true;
  ActivityWindow win(4, s);
  ActivityWindow plain(4, frames(15));
  const Eigen::Vector4d p(0.1, 0.2, 0.3, 0.4);
  long allocations = 0;
  {
    test::AllocationScope scope;
    for (int i = 0; i < 500; ++i) {
      win.update_probabilities(p, std::int64_t{5000} * i);
      plain.update(i % 4);
    }
    allocations = scope.allocations();
  }
  EXPECT_EQ(allocations, 0);
}

TEST(ActivityWindow, BadClassIsIgnoredAndCounted) {
  ActivityWindow win(2, frames(3));
  win.update(0);
  win.update(5);
  win.update(-1);
  EXPECT_EQ(win.rejected(), 2U);
  EXPECT_EQ(win.frames_in_window(), 1U);
  EXPECT_THROW(ActivityWindow(0, frames(3)), InvalidArgument);
  EXPECT_THROW(ActivityWindow(2, frames(0)), InvalidArgument);
}

TEST(WindowSettings, ParseAndValidate) {
  EXPECT_EQ(parse_window_mode("hmm"), WindowMode::kHmm);
  EXPECT_STREQ(to_string(WindowMode::kHistogram), "histogram");
  EXPECT_THROW(parse_window_mode("median"), InvalidArgument);
  WindowSettings s;
  EXPECT_NO_THROW(s.validate());
  s.hmm_stay = 1.0;
  EXPECT_THROW(s.validate(), InvalidArgument);
  s = WindowSettings{};
  s.seconds = -1;
  EXPECT_THROW(s.validate(), InvalidArgument);
}

}  // namespace
}  // namespace imupose
