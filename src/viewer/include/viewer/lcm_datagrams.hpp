// LCM's UDP multicast wire format, receive side: the datagrams of one sender in, whole messages
// (channel, payload) out. A message of up to 1400 bytes is one datagram, magic "LC02": sequence number,
// channel name (NUL-terminated), payload. A longer one is split into fragments, magic "LC03":
// sequence number, payload size, this fragment's offset in the payload, its number and the number of
// fragments; fragment 0 carries the channel name before its part of the payload. All integers are
// big-endian. Corrupt, truncated or foreign datagrams are counted and dropped, never thrown.
//
// The viewer reads the multicast group itself (udpm_receiver.hpp) because LCM 1.3.1's receive path
// costs five system calls and two thread hand-offs per message; reading the group in batches costs
// two system calls per batch.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace imupose::viewer {

class LcmDatagramAssembler {
 public:
  /// Messages larger than this (payload bytes) are dropped: no poseserver message comes near it.
  static constexpr std::uint32_t kMaxMessageBytes = 16u << 20;

  using Deliver =
      std::function<void(const std::string& channel, const std::uint8_t* payload, std::size_t size)>;

  /// Takes one datagram of `sender` (any key that tells senders apart, e.g. address and port) and
  /// calls `deliver` when it completes a message.
  void add(std::uint64_t sender, const std::uint8_t* data, std::size_t size, const Deliver& deliver);

  /// Datagrams that were not LCM's or did not fit their message.
  [[nodiscard]] std::int64_t dropped() const noexcept { return dropped_; }

 private:
  struct Partial {
    std::uint32_t seqno = 0;
    std::string channel;
    std::vector<std::uint8_t> payload;
    std::vector<bool> have;  ///< per fragment
    std::uint16_t missing = 0;
  };
  void add_fragment(std::uint64_t sender, const std::uint8_t* data, std::size_t size, const Deliver& deliver);

  std::map<std::uint64_t, Partial> partial_;  ///< the message in progress of each sender
  std::int64_t dropped_ = 0;
};

}  // namespace imupose::viewer
