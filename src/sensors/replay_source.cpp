#include "sensors/replay_source.hpp"

#include <lcm/lcm-cpp.hpp>

#include "imupose/sensor_frame_t.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

#include "imupose/core/error.hpp"
#include "io/sensor_log.hpp"

namespace imupose::sensors {

namespace {
int find_site(const std::vector<std::string>& sites, const std::string& name) {
  for (std::size_t i = 0; i < sites.size(); ++i)
    if (sites[i] == name) return static_cast<int>(i);
  return -1;
}

/// Every named site must have records: a configured site that a log never serves leaves the daemon
/// without frames forever (only `missing_mask` in the log would say why).
void require_every_site(const std::string& path, const std::vector<std::string>& sites,
                        const std::vector<ReplayRecord>& records, const std::string& found) {
  std::vector<bool> seen(sites.size(), false);
  for (const ReplayRecord& r : records) seen[static_cast<std::size_t>(r.site)] = true;
  for (std::size_t i = 0; i < sites.size(); ++i)
    if (!sites[i].empty() && !seen[i])
      throw FormatError(path + ": no rows for site '" + sites[i] + "' (the log has " + found + ")");
}

std::string list_or_none(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  if (out.size() > 80) out = out.substr(0, 80) + "...";
  return out.empty() ? "no sites" : "sites " + out;
}

}  // namespace

std::vector<ReplayRecord> load_sensor_log_csv(const std::string& path,
                                              const std::vector<std::string>& sites) {
  // One reader for the sensor-log format (io/sensor_log.hpp: utime,site,yaw_rad,pitch_rad,roll_rad, bare
  // or *_deg columns too, line:column errors), so what posesynth writes is what the daemon replays.
  const io::SensorLog log = io::read_sensor_log(path);
  std::vector<int> to_configured(log.sites.size(), -1);
  for (std::size_t k = 0; k < log.sites.size(); ++k) to_configured[k] = find_site(sites, log.sites[k]);
  std::vector<ReplayRecord> out;
  out.reserve(log.samples.size());
  for (const SiteSample& s : log.samples) {
    const int site = to_configured[static_cast<std::size_t>(s.site)];
    if (site < 0) continue;
    ReplayRecord r;
    r.utime = s.utime;
    r.site = site;
    r.ypr = s.ypr;
    out.push_back(r);
  }
  require_every_site(path, sites, out, list_or_none(log.sites));
  // Times increase per site (checked by the reader); sites logged in blocks are merged into one clock.
  std::stable_sort(out.begin(), out.end(),
                   [](const ReplayRecord& a, const ReplayRecord& b) { return a.utime < b.utime; });
  return out;
}

std::vector<ReplayRecord> load_sensor_frames_lcm_log(const std::string& path, const std::string& channel,
                                                     const std::vector<std::string>& sites) {
  lcm::LogFile log(path, "r");
  if (!log.good()) throw FormatError(path + ": cannot open the LCM log");
  std::vector<ReplayRecord> out;
  std::vector<std::int64_t> last(sites.size(), 0);
  long events = 0;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    ++events;
    if (ev->channel != channel) continue;
    imupose::sensor_frame_t m;
    if (m.decode(ev->data, 0, static_cast<int>(ev->datalen)) < 0)
      throw FormatError(path + ": event " + std::to_string(events) + " on " + channel +
                        " is not an imupose.sensor_frame_t");
    for (int s = 0; s < m.num_sites; ++s) {
      const int site = find_site(sites, m.site_names[static_cast<std::size_t>(s)]);
      if (site < 0) continue;
      const std::int64_t t = m.sample_utime[static_cast<std::size_t>(s)];
      if (t == 0 || t == last[static_cast<std::size_t>(site)]) continue;
      last[static_cast<std::size_t>(site)] = t;
      ReplayRecord r;
      r.utime = t;
      r.site = site;
      r.ypr = Eigen::Vector3d(m.yaw[static_cast<std::size_t>(s)], m.pitch[static_cast<std::size_t>(s)],
                              m.roll[static_cast<std::size_t>(s)]);
      out.push_back(r);
    }
  }
  if (out.empty())
    throw FormatError(path + ": no imupose.sensor_frame_t samples for the configured sites on channel " +
                      channel);
  require_every_site(path, sites, out, "samples of other sites on channel " + channel);
  std::stable_sort(out.begin(), out.end(),
                   [](const ReplayRecord& a, const ReplayRecord& b) { return a.utime < b.utime; });
  return out;
}

ReplaySource::ReplaySource(std::string name, std::vector<ReplayRecord> records, double speed, bool loop,
                           const Clock& clock)
    : name_(std::move(name)), records_(std::move(records)), speed_(speed), loop_(loop), clock_(&clock) {
  if (records_.empty()) throw InvalidArgument(name_ + ": no records to replay");
  if (!(speed_ >= 0.0) || !std::isfinite(speed_))
    throw InvalidArgument(name_ + ": speed must be >= 0 (0 = as fast as possible)");
  if (loop_ && speed_ == 0.0)
    throw InvalidArgument(name_ + ": loop needs speed > 0 (as fast as possible, forever, never idles)");
  for (std::size_t i = 1; i < records_.size(); ++i)
    if (records_[i].utime < records_[i - 1].utime)
      throw InvalidArgument(name_ + ": record times decrease at " + std::to_string(i));
  const std::int64_t dur = records_.back().utime - records_.front().utime;
  const std::int64_t period =
      records_.size() > 1 ? std::max<std::int64_t>(1, dur / static_cast<std::int64_t>(records_.size() - 1))
                          : 1;
  span_ = dur + period;
  if (loop_) span_ = std::max(span_, static_cast<std::int64_t>(std::ceil(kMinLoopPassUs * speed_)));
}

void ReplaySource::open() {
  next_ = 0;
  pass_offset_ = 0;
  finished_ = false;
  t_start_ = clock_->now_us();
  state_ = SourceState::kOpen;
}

std::int64_t ReplaySource::next_due() const noexcept {
  if (next_ >= records_.size()) return INT64_MAX;
  const double rel = static_cast<double>(records_[next_].utime - records_.front().utime + pass_offset_) /
                     (speed_ > 0 ? speed_ : 1.0);
  return t_start_ + static_cast<std::int64_t>(std::llround(rel));
}

int ReplaySource::poll_timeout_ms() const noexcept {
  if (state_ != SourceState::kOpen || finished_) return -1;
  if (speed_ == 0.0) return 0;
  const std::int64_t dt = next_due() - clock_->now_us();
  if (dt <= 0) return 0;
  return static_cast<int>(std::min<std::int64_t>((dt + 999) / 1000, 1000));
}

void ReplaySource::read_available(std::vector<SiteSample>& out) noexcept {
  if (state_ != SourceState::kOpen || finished_) return;
  const std::int64_t now = clock_->now_us();
  std::size_t emitted = 0;
  while (!finished_) {
    if (next_ >= records_.size()) {
      if (!loop_) {
        finished_ = true;
        break;
      }
      next_ = 0;
      pass_offset_ += span_;
    }
    const ReplayRecord& r = records_[next_];
    SiteSample s;
    s.site = r.site;
    s.ypr = r.ypr;
    if (speed_ == 0.0) {
      if (emitted == kBatch) break;
      s.utime = r.utime + pass_offset_;
    } else {
      const std::int64_t due = next_due();
      if (due > now) break;
      s.utime = due;
    }
    out.push_back(s);
    ++next_;
    ++emitted;
    ++counters_.packets;
    ++counters_.bytes;
  }
}

}  // namespace imupose::sensors
