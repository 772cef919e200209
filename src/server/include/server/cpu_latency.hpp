// A Linux PM QoS CPU latency request (Documentation/power/pm_qos_interface.rst): while the file
// descriptor on /dev/cpu_dma_latency stays open with a 32-bit value written to it, no CPU enters an idle
// state whose exit takes longer than that many microseconds. Closing it withdraws the request.
// poseserver holds one when `latency.cpu_dma_latency_us` is set: a packet's wake-up then skips the deep
// idle exit (measured on this project's KVM machines: pty delivery p50 43 -> 11 µs with 0 µs), at the
// price of power.
#pragma once

#include <string>

namespace imupose::server {

class CpuLatencyRequest {
 public:
  CpuLatencyRequest() = default;
  ~CpuLatencyRequest() { release(); }
  CpuLatencyRequest(const CpuLatencyRequest&) = delete;
  CpuLatencyRequest& operator=(const CpuLatencyRequest&) = delete;

  /// Holds a request of `max_us` (>= 0) on `path` (normally /dev/cpu_dma_latency), replacing any held
  /// one. Returns false with a reason (open/write error text) and holds nothing on failure.
  bool acquire(const std::string& path, int max_us, std::string& error);
  /// Withdraws the request (idempotent).
  void release() noexcept;
  [[nodiscard]] bool held() const noexcept { return fd_ >= 0; }
  [[nodiscard]] int value_us() const noexcept { return value_us_; }

 private:
  int fd_ = -1;
  int value_us_ = -1;
};

}  // namespace imupose::server
