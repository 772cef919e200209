// Byte-stream transports: termios tty over an openpty pair (what the daemon uses on any path), a FIFO,
// and libserialport's error paths (a missing port → DeviceError). No hardware needed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/sensors/rvc_parser.hpp"
#include "sensors/rvc_source.hpp"
#include "sensors/serial_port_stream.hpp"
#include "sensors/tty_stream.hpp"

namespace {

using namespace imupose;
using namespace imupose::sensors;

struct Pty {
  int master = -1;
  std::string slave_path;
  Pty() {
    int slave = -1;
    char name[256] = {0};
    if (openpty(&master, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    slave_path = name;
    ::close(slave);  // the stream under test opens it by path
  }
  ~Pty() { close_master(); }
  void close_master() {
    if (master >= 0) ::close(master);
    master = -1;
  }
  void write_all(const std::vector<std::uint8_t>& b) const {
    std::size_t off = 0;
    while (off < b.size()) {
      const ssize_t n = ::write(master, b.data() + off, b.size() - off);
      ASSERT_GT(n, 0);
      off += static_cast<std::size_t>(n);
    }
  }
};

std::vector<std::uint8_t> packets(int first, int count) {
  std::vector<std::uint8_t> v;
  for (int i = first; i < first + count; ++i) {
    const auto p =
        encode_rvc(make_rvc_packet(static_cast<std::uint8_t>(i), Eigen::Vector3d(0.01 * i, 0.2, -0.3)));
    v.insert(v.end(), p.begin(), p.end());
  }
  return v;
}

// Reads until `want` samples arrived or ~2 s of polling passed (a bound against hangs, not a timing check).
void read_until(RvcSource& src, std::vector<SiteSample>& out, std::size_t want) {
  for (int i = 0; i < 2000 && out.size() < want && src.state() == SourceState::kOpen; ++i) {
    src.read_available(out);
    if (out.size() < want) usleep(1000);
  }
}

TEST(TtyStream, ReadsRvcPacketsOverPty) {
  Pty pty;
  ManualClock clock(1000);
  RvcSource src(std::make_unique<TtyStream>(pty.slave_path), 2, clock);
  src.open();
  EXPECT_EQ(src.state(), SourceState::kOpen);
  EXPECT_GE(src.fd(), 0);
  pty.write_all(packets(0, 10));
  std::vector<SiteSample> out;
  read_until(src, out, 10);
  ASSERT_EQ(out.size(), 10u);
  EXPECT_EQ(out[3].site, 2);
  EXPECT_EQ(out[3].utime, 1000);
  EXPECT_NEAR(out[3].ypr[0], 0.03, 0.5 * EIGEN_PI / 18000);  // quantised to 0.01 deg
  EXPECT_NEAR(out[3].ypr[1], 0.2, 0.5 * EIGEN_PI / 18000);
  EXPECT_EQ(src.counters().packets, 10u);
  EXPECT_EQ(src.counters().corrupt_packets, 0u);
}

TEST(TtyStream, RawModeKeepsEveryByteValue) {
  // 0x0D, 0x11, 0x13, 0x03 and 0x7F would be translated or eaten by a cooked tty (ICRNL, IXON, ISIG).
  Pty pty;
  TtyStream s(pty.slave_path);
  s.open();
  std::vector<std::uint8_t> b = {0x0D, 0x0A, 0x11, 0x13, 0x03, 0x7F, 0x00, 0xFF, 0xAA};
  pty.write_all(b);
  std::vector<std::uint8_t> got(64);
  std::size_t n = 0;
  for (int i = 0; i < 2000 && n < b.size(); ++i) {
    const auto r = s.read_some(got.data() + n, got.size() - n);
    ASSERT_GE(r, 0);
    n += static_cast<std::size_t>(r);
    if (n < b.size()) usleep(1000);
  }
  got.resize(n);
  EXPECT_EQ(got, b);
}

TEST(TtyStream, MasterClosedMakesSourceLostThenReopenWorks) {
  auto pty = std::make_unique<Pty>();
  const std::string link = testing::TempDir() + "imupose_tty_link_" + std::to_string(getpid());
  ::unlink(link.c_str());
  ASSERT_EQ(::symlink(pty->slave_path.c_str(), link.c_str()), 0);
  RvcSource src(std::make_unique<TtyStream>(link), 0);
  src.open();
  pty->write_all(packets(0, 3));
  std::vector<SiteSample> out;
  read_until(src, out, 3);
  ASSERT_EQ(out.size(), 3u);
  pty->close_master();
  for (int i = 0; i < 2000 && src.state() == SourceState::kOpen; ++i) {
    src.read_available(out);
    usleep(1000);
  }
  EXPECT_EQ(src.state(), SourceState::kLost);
  EXPECT_EQ(src.counters().read_errors, 1u);
  EXPECT_TRUE(src.last_errno() == EIO || src.last_errno() == EPIPE)
      << src.last_errno();  // EIO, or EOF after hang-up
  // "Replug": a new pty behind the same path.
  auto pty2 = std::make_unique<Pty>();
  ::unlink(link.c_str());
  ASSERT_EQ(::symlink(pty2->slave_path.c_str(), link.c_str()), 0);
  src.close();
  src.open();
  EXPECT_EQ(src.counters().reconnects, 1u);
  pty2->write_all(packets(10, 4));
  out.clear();
  read_until(src, out, 4);
  EXPECT_EQ(out.size(), 4u);
  EXPECT_EQ(src.parser_counters().lost_packets, 0u);  // the index gap across a reconnect is not a loss
  ::unlink(link.c_str());
}

TEST(TtyStream, MissingPathThrowsDeviceErrorNamingIt) {
  TtyStream s("/nonexistent/imupose-tty");
  try {
    s.open();
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/imupose-tty"), std::string::npos);
  }
  EXPECT_FALSE(s.is_open());
  EXPECT_EQ(s.read_some(nullptr, 0), -1);
}

TEST(TtyStream, UnsupportedBaudRejectedAtConstruction) {
  EXPECT_THROW(TtyStream("/dev/null", 12345), DeviceError);
}

TEST(TtyStream, FifoWriterGoneIsEndOfStream) {
  const std::string fifo = testing::TempDir() + "imupose_fifo_" + std::to_string(getpid());
  ::unlink(fifo.c_str());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  TtyStream s(fifo);
  s.open();  // O_NONBLOCK: opens without a writer
  const int w = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
  ASSERT_GE(w, 0);
  const auto b = packets(0, 2);
  ASSERT_EQ(::write(w, b.data(), b.size()), static_cast<ssize_t>(b.size()));
  std::vector<std::uint8_t> got(100);
  EXPECT_EQ(s.read_some(got.data(), got.size()), static_cast<std::ptrdiff_t>(b.size()));
  EXPECT_EQ(s.read_some(got.data(), got.size()), 0);  // writer still there, nothing queued
  ::close(w);
  EXPECT_EQ(s.read_some(got.data(), got.size()), -1);  // writer gone: end of stream
  ::unlink(fifo.c_str());
}

TEST(SerialPortStream, MissingPortNameThrowsDeviceError) {
  SerialPortStream s(SerialPortStream::Selector{"/dev/ttyIMUPOSE_DOES_NOT_EXIST", ""});
  try {
    s.open();
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("ttyIMUPOSE_DOES_NOT_EXIST"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(s.is_open());
  EXPECT_EQ(s.fd(), -1);
  std::uint8_t b[4];
  EXPECT_EQ(s.read_some(b, sizeof b), -1);
}

TEST(SerialPortStream, UnknownUsbSerialThrowsDeviceError) {
  SerialPortStream s(SerialPortStream::Selector{"", "IMUPOSE-NO-SUCH-SERIAL"});
  try {
    s.open();
    FAIL() << "expected DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("IMUPOSE-NO-SUCH-SERIAL"), std::string::npos) << e.what();
  }
}

TEST(SerialPortStream, PtyIsRefusedByLibserialportWithDeviceError) {
  // libserialport 0.1.1 needs /sys/class/tty/NAME: a pty is not a serial port to it. The error must be
  // a DeviceError (the daemon retries), never a crash.
  Pty pty;
  SerialPortStream s(SerialPortStream::Selector{pty.slave_path, ""});
  EXPECT_THROW(s.open(), DeviceError);
}

TEST(SerialPortStream, NoSelectorIsInvalid) {
  EXPECT_THROW(SerialPortStream(SerialPortStream::Selector{"", ""}), InvalidArgument);
}

TEST(RvcSource, GarbageOnTheWireIsCountedPerSensor) {
  Pty pty;
  RvcSource src(std::make_unique<TtyStream>(pty.slave_path), 0);
  src.open();
  std::vector<std::uint8_t> b = {0x01, 0x02, 0x03};
  const auto good = packets(0, 2);
  b.insert(b.end(), good.begin(), good.end());
  pty.write_all(b);
  std::vector<SiteSample> out;
  read_until(src, out, 2);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(src.counters().skipped_bytes, 3u);
  EXPECT_EQ(src.counters().bytes, b.size());
}

}  // namespace
