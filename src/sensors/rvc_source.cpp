#include "sensors/rvc_source.hpp"

#include <cerrno>
#include <utility>

#include "imupose/core/error.hpp"

namespace imupose::sensors {

RvcSource::RvcSource(std::unique_ptr<ByteStream> stream, int site, const Clock& clock)
    : stream_(std::move(stream)), site_(site), clock_(&clock) {
  if (!stream_) throw InvalidArgument("RvcSource: no byte stream");
  if (site_ < 0) throw InvalidArgument("RvcSource: site index must be >= 0, got " + std::to_string(site_));
}

RvcSource::~RvcSource() {
  close();
}

void RvcSource::open() {
  stream_->open();  // throws DeviceError
  parser_.reset();  // a partial packet from before a loss belongs to no packet of the new stream
  if (was_open_) ++reconnects_;
  was_open_ = true;
  last_errno_ = 0;
  state_ = SourceState::kOpen;
}

void RvcSource::close() noexcept {
  stream_->close();
  state_ = SourceState::kClosed;
}

void RvcSource::read_available(std::vector<SiteSample>& out) noexcept {
  if (state_ != SourceState::kOpen) return;
  // Bounded: a few buffers per call, so one chatty source cannot starve the others in the loop.
  for (int round = 0; round < 8; ++round) {
    const std::ptrdiff_t n = stream_->read_some(buf_.data(), buf_.size());
    if (n < 0) {
      last_errno_ = errno;
      ++read_errors_;
      stream_->close();
      state_ = SourceState::kLost;
      return;
    }
    if (n == 0) return;
    const std::int64_t t = clock_->now_us();
    parser_.feed(buf_.data(), static_cast<std::size_t>(n), [&](const RvcPacket& p) {
      SiteSample s;
      s.site = site_;
      s.utime = t;
      s.ypr = p.ypr_rad();
      out.push_back(s);  // `out` is reserved by the daemon: no allocation in steady state
      last_packet_utime_ = t;
    });
    if (static_cast<std::size_t>(n) < buf_.size()) return;
  }
}

SourceCounters RvcSource::counters() const noexcept {
  const auto& c = parser_.counters();
  SourceCounters s;
  s.bytes = c.bytes;
  s.packets = c.packets;
  s.corrupt_packets = c.corrupt_packets;
  s.skipped_bytes = c.skipped_bytes;
  s.read_errors = read_errors_;
  s.reconnects = reconnects_;
  s.lost_packets = c.lost_packets;
  return s;
}

}  // namespace imupose::sensors
