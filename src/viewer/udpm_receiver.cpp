#include "viewer/udpm_receiver.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "imupose/core/error.hpp"
#include "viewer/lcm_follower.hpp"

namespace imupose::viewer {

namespace {

constexpr std::size_t kBatch = 16;
constexpr std::size_t kDatagramBytes = 65536;
constexpr int kDefaultReceiveBuffer = 4 << 20;
constexpr const char* kLcmDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

std::string system_error(const std::string& what) {
  return "poseview: " + what + ": " + std::strerror(errno);
}

int to_int(const std::string& text, const std::string& url, const char* what, int lo, int hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0 || v < lo || v > hi)
    throw InvalidArgument("LCM URL '" + url + "': " + what + " must be an integer " + std::to_string(lo) +
                          ".." + std::to_string(hi) + ", not '" + text + "'");
  return static_cast<int>(v);
}

}  // namespace

std::optional<UdpmAddress> parse_udpm_url(const std::string& given) {
  std::string url = given;
  if (url.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    url = env != nullptr && *env != '\0' ? env : kLcmDefaultUrl;
  }
  const std::string scheme = "udpm://";
  if (url.rfind(scheme, 0) != 0) return std::nullopt;
  UdpmAddress a;
  const std::string rest = url.substr(scheme.size());
  const std::size_t q = rest.find('?');
  const std::string target = rest.substr(0, q);
  if (!target.empty()) {
    const std::size_t colon = target.rfind(':');
    a.group = target.substr(0, colon);
    if (colon != std::string::npos) a.port = to_int(target.substr(colon + 1), url, "the port", 1, 65535);
  }
  in_addr group{};
  if (inet_pton(AF_INET, a.group.c_str(), &group) != 1 || !IN_MULTICAST(ntohl(group.s_addr)))
    throw InvalidArgument("LCM URL '" + url + "': '" + a.group + "' is not an IPv4 multicast address");
  for (std::size_t at = q; at != std::string::npos && at < rest.size();) {
    const std::size_t next = rest.find('&', at + 1);
    const std::string option =
        rest.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1);
    const std::size_t eq = option.find('=');
    if (option.substr(0, eq) == "recv_buf_size" && eq != std::string::npos)
      a.recv_buf_size = to_int(option.substr(eq + 1), url, "recv_buf_size", 0, 1 << 30);
    at = next;  // ttl and transmit_only concern senders
  }
  return a;
}

UdpmReceiver::UdpmReceiver(const UdpmAddress& address)
    : buffers_(kBatch * kDatagramBytes), control_(kBatch * CMSG_SPACE(sizeof(timeval))) {
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw DeviceError(system_error("cannot open a UDP socket"));
  const int on = 1;
  // Every subscriber on this host binds the same port, as LCM's own do.
  bool ok = setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) == 0 &&
            setsockopt(fd_, SOL_SOCKET, SO_REUSEPORT, &on, sizeof on) == 0 &&
            setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) == 0;
  // The socket holds what arrives while the follower sleeps out a batch period: ask for room
  // (the kernel caps it at net.core.rmem_max) unless the URL says how much.
  const int buffer = address.recv_buf_size > 0 ? address.recv_buf_size : kDefaultReceiveBuffer;
  ok = ok && setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer) == 0;
  sockaddr_in bound{};
  bound.sin_family = AF_INET;
  bound.sin_addr.s_addr = htonl(INADDR_ANY);
  bound.sin_port = htons(static_cast<std::uint16_t>(address.port));
  ip_mreq join{};
  inet_pton(AF_INET, address.group.c_str(), &join.imr_multiaddr);
  join.imr_interface.s_addr = htonl(INADDR_ANY);
  if (!ok || bind(fd_, reinterpret_cast<const sockaddr*>(&bound), sizeof bound) != 0 ||
      setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &join, sizeof join) != 0) {
    const std::string why =
        system_error("cannot join the LCM group " + address.group + ":" + std::to_string(address.port));
    close(fd_);
    throw DeviceError(why);
  }
}

UdpmReceiver::~UdpmReceiver() {
  if (fd_ >= 0) close(fd_);
}

bool UdpmReceiver::wait(int timeout_ms) const {
  pollfd p{fd_, POLLIN, 0};
  return poll(&p, 1, timeout_ms) > 0 && (p.revents & POLLIN) != 0;
}

void UdpmReceiver::drain(const Deliver& deliver) {
  mmsghdr msgs[kBatch];
  iovec iov[kBatch];
  sockaddr_in from[kBatch];
  const std::size_t control_bytes = CMSG_SPACE(sizeof(timeval));
  for (;;) {
    for (std::size_t i = 0; i < kBatch; ++i) {
      iov[i] = {buffers_.data() + i * kDatagramBytes, kDatagramBytes};
      msgs[i] = {};
      msgs[i].msg_hdr.msg_name = &from[i];
      msgs[i].msg_hdr.msg_namelen = sizeof from[i];
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
      msgs[i].msg_hdr.msg_control = control_.data() + i * control_bytes;
      msgs[i].msg_hdr.msg_controllen = control_bytes;
    }
    const int n = recvmmsg(fd_, msgs, kBatch, MSG_DONTWAIT, nullptr);
    if (n <= 0) return;  // nothing queued (EAGAIN) or an error the next wait() reports again
    for (int i = 0; i < n; ++i) {
      msghdr& h = msgs[i].msg_hdr;
      std::int64_t received_us = 0;
      for (cmsghdr* c = CMSG_FIRSTHDR(&h); c != nullptr; c = CMSG_NXTHDR(&h, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMP) {
          timeval tv{};
          std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
          received_us = static_cast<std::int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
        }
      }
      if (received_us == 0) received_us = wall_clock_us();
      const std::uint64_t sender =
          (std::uint64_t{ntohl(from[i].sin_addr.s_addr)} << 16) | ntohs(from[i].sin_port);
      assembler_.add(sender, static_cast<const std::uint8_t*>(h.msg_iov->iov_base), msgs[i].msg_len,
                     [&](const std::string& channel, const std::uint8_t* payload, std::size_t size) {
                       deliver(channel, payload, size, received_us);
                     });
    }
    if (static_cast<std::size_t>(n) < kBatch) return;
  }
}

}  // namespace imupose::viewer
