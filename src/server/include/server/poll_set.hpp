// The descriptors one loop round waits on, each tagged with what it belongs to, so that the round
// dispatches poll()'s answer by target instead of by sentinel values. Sized once; clear() and add()
// do not allocate after reserve().
#pragma once

#include <poll.h>

#include <cstddef>
#include <vector>

namespace imupose::server {

enum class PollTarget { kSource, kSignals, kRequests, kLcm };

class PollSet {
 public:
  struct Ready {
    PollTarget target;
    std::size_t slot;  ///< kSource: the source slot's index
  };

  void reserve(std::size_t n) {
    fds_.reserve(n);
    targets_.reserve(n);
  }
  void clear() noexcept {
    fds_.clear();
    targets_.clear();
  }
  void add(int fd, PollTarget target, std::size_t slot = 0) {
    fds_.push_back({fd, POLLIN, 0});
    targets_.push_back({target, slot});
  }
  /// poll(): the number of ready descriptors, 0 on timeout, -1 on error (errno set).
  int wait(int timeout_ms) noexcept { return ::poll(fds_.data(), fds_.size(), timeout_ms); }
  /// Calls on_ready(Ready) for each descriptor poll() reported (data, hang-up or error).
  template <typename OnReady>
  void for_each_ready(OnReady&& on_ready) const {
    for (std::size_t k = 0; k < fds_.size(); ++k)
      if (fds_[k].revents != 0) on_ready(targets_[k]);
  }

 private:
  std::vector<pollfd> fds_;
  std::vector<Ready> targets_;
};

}  // namespace imupose::server
