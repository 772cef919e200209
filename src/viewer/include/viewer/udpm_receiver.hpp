// The receive side of an LCM udpm:// URL, read in batches: one socket joined to the multicast group
// (shared with other subscribers on the port, as LCM does), every queued datagram taken with one
// recvmmsg() and its kernel receive time (SO_TIMESTAMP), the messages reassembled by
// LcmDatagramAssembler. Other providers (memq://, file://, ...) are left to LCM itself.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "viewer/lcm_datagrams.hpp"

namespace imupose::viewer {

struct UdpmAddress {
  std::string group = "239.255.76.67";  ///< LCM's default
  int port = 7667;
  int recv_buf_size = 0;  ///< SO_RCVBUF; 0: 4 MiB (as far as net.core.rmem_max allows)
};

/// The group of a udpm:// URL ("" means LCM_DEFAULT_URL, else LCM's default URL); nullopt for any
/// other provider. Throws InvalidArgument for a udpm URL it cannot read.
std::optional<UdpmAddress> parse_udpm_url(const std::string& url);

class UdpmReceiver {
 public:
  using Deliver = std::function<void(const std::string& channel, const std::uint8_t* payload,
                                     std::size_t size, std::int64_t received_us)>;

  /// Throws DeviceError when the socket cannot be set up.
  explicit UdpmReceiver(const UdpmAddress& address);
  ~UdpmReceiver();
  UdpmReceiver(const UdpmReceiver&) = delete;
  UdpmReceiver& operator=(const UdpmReceiver&) = delete;

  /// Waits up to `timeout_ms` for a datagram; true when one is queued.
  bool wait(int timeout_ms) const;
  /// Takes every datagram queued now without blocking and delivers the whole messages with their
  /// receive times (wall clock, µs).
  void drain(const Deliver& deliver);

  [[nodiscard]] std::int64_t dropped() const noexcept { return assembler_.dropped(); }

 private:
  int fd_ = -1;
  LcmDatagramAssembler assembler_;
  std::vector<std::uint8_t> buffers_;  ///< kBatch datagrams of up to 64 KiB
  std::vector<std::uint8_t> control_;  ///< their SO_TIMESTAMP control messages
};

}  // namespace imupose::viewer
