// The loop's wake-up: requests posted from another thread make the eventfd readable and are taken
// once; without signal handling there is no signalfd.
#include "server/loop_wakeup.hpp"

#include <gtest/gtest.h>
#include <poll.h>

#include <thread>

namespace {

using namespace imupose::server;

bool readable(int fd) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, 0) == 1 && (p.revents & POLLIN) != 0;
}

TEST(LoopWakeup, RequestsWakeTheLoopAndAreTakenOnce) {
  LoopWakeup w(false);
  EXPECT_EQ(w.signal_fd(), -1);
  EXPECT_EQ(w.next_signal(), 0);
  EXPECT_FALSE(readable(w.request_fd()));
  std::thread other([&w] {
    w.request_reload();
    w.request_calibration(2.5);
  });
  other.join();
  EXPECT_TRUE(readable(w.request_fd()));
  const LoopRequests r = w.take_requests();
  EXPECT_FALSE(r.stop);
  EXPECT_TRUE(r.reload);
  EXPECT_TRUE(r.calibrate);
  EXPECT_DOUBLE_EQ(r.calibration_s, 2.5);
  EXPECT_FALSE(readable(w.request_fd()));
  const LoopRequests none = w.take_requests();
  EXPECT_FALSE(none.stop || none.reload || none.calibrate);
  w.request_stop();
  EXPECT_TRUE(w.take_requests().stop);
}

}  // namespace
