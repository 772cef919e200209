// The low-latency request of the serial transports: what reaches the driver (through a fake ioctl, as
// no USB-serial adapter is attached here) and what a pty, which has no serial settings, answers.
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <string>

#include "sensors/serial_low_latency.hpp"
#include "sensors/tty_stream.hpp"

namespace {

using namespace imupose::sensors;

/// A driver with serial settings: flags as the port has them; TIOCSSERIAL fails with `set_errno`
/// when non-zero. Counts the calls and keeps the flags last written.
struct FakeDriver {
  int flags = 0;
  int set_errno = 0;
  int get_errno = 0;
  int gets = 0;
  int sets = 0;
  int written_flags = -1;
};
FakeDriver g_driver;

int fake_serial_ioctl(int, unsigned long request, serial_struct* info) {
  if (request == TIOCGSERIAL) {
    ++g_driver.gets;
    if (g_driver.get_errno != 0) {
      errno = g_driver.get_errno;
      return -1;
    }
    *info = serial_struct{};
    info->flags = g_driver.flags;
    info->baud_base = 24000000;
    return 0;
  }
  if (request == TIOCSSERIAL) {
    ++g_driver.sets;
    if (g_driver.set_errno != 0) {
      errno = g_driver.set_errno;
      return -1;
    }
    g_driver.written_flags = info->flags;
    EXPECT_EQ(info->baud_base, 24000000);  // the driver's other settings are handed back unchanged
    return 0;
  }
  ADD_FAILURE() << "unexpected request " << request;
  return -1;
}

TEST(SerialLowLatency, SetsTheFlagAndKeepsTheOthers) {
  g_driver = FakeDriver{};
  g_driver.flags = ASYNC_SKIP_TEST;
  EXPECT_EQ(request_low_latency(3, &fake_serial_ioctl), LowLatency::kSet);
  EXPECT_EQ(g_driver.sets, 1);
  EXPECT_EQ(g_driver.written_flags, ASYNC_SKIP_TEST | ASYNC_LOW_LATENCY);
}

TEST(SerialLowLatency, APortAlreadyInLowLatencyModeIsLeftAlone) {
  g_driver = FakeDriver{};
  g_driver.flags = ASYNC_LOW_LATENCY;
  EXPECT_EQ(request_low_latency(3, &fake_serial_ioctl), LowLatency::kAlreadySet);
  EXPECT_EQ(g_driver.sets, 0);
}

TEST(SerialLowLatency, DriversWithoutSerialSettingsAreUnsupportedNotErrors) {
  for (const int e : {ENOTTY, EINVAL}) {
    g_driver = FakeDriver{};
    g_driver.get_errno = e;
    errno = 0;
    EXPECT_EQ(request_low_latency(3, &fake_serial_ioctl), LowLatency::kUnsupported);
    EXPECT_EQ(errno, 0);  // best effort: the caller's errno is as before
    EXPECT_EQ(g_driver.sets, 0);
  }
}

TEST(SerialLowLatency, ARefusedChangeIsReportedAsRefused) {
  g_driver = FakeDriver{};
  g_driver.set_errno = EPERM;
  EXPECT_EQ(request_low_latency(3, &fake_serial_ioctl), LowLatency::kRefused);
  g_driver = FakeDriver{};
  g_driver.set_errno = EINVAL;
  EXPECT_EQ(request_low_latency(3, &fake_serial_ioctl), LowLatency::kUnsupported);
}

TEST(SerialLowLatency, NamesForLogLines) {
  EXPECT_STREQ(low_latency_name(LowLatency::kSet), "set");
  EXPECT_STREQ(low_latency_name(LowLatency::kAlreadySet), "already_set");
  EXPECT_STREQ(low_latency_name(LowLatency::kUnsupported), "unsupported");
  EXPECT_STREQ(low_latency_name(LowLatency::kRefused), "refused");
}

// The real ioctl on a pty: it has no serial settings, so the request changes nothing and the stream
// opens and reads as before.
TEST(SerialLowLatency, APtyHasNoSerialSettingsAndStillOpens) {
  int master = -1;
  int slave = -1;
  char name[256] = {0};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  EXPECT_EQ(request_low_latency(slave), LowLatency::kUnsupported);
  ::close(slave);
  TtyStream s(name);
  s.open();
  EXPECT_TRUE(s.is_open());
  EXPECT_EQ(s.low_latency(), LowLatency::kUnsupported);
  const unsigned char byte = 0x5a;
  ASSERT_EQ(::write(master, &byte, 1), 1);
  std::uint8_t got = 0;
  std::ptrdiff_t n = 0;
  for (int i = 0; i < 2000 && n == 0; ++i) {
    n = s.read_some(&got, 1);
    if (n == 0) usleep(1000);
  }
  EXPECT_EQ(n, 1);
  EXPECT_EQ(got, 0x5a);
  ::close(master);
}

}  // namespace
