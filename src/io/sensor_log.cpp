#include "io/sensor_log.hpp"

#include "imupose/core/angles.hpp"
#include "imupose/core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/message_text.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>

namespace imupose::io {
namespace {

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.push_back(trim(std::string_view(line).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string format_double17(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace

int SensorLog::site_index(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < sites.size(); ++i)
    if (sites[i] == name) return static_cast<int>(i);
  return -1;
}

int SensorLog::add_site(const std::string& name) {
  const int i = site_index(name);
  if (i >= 0) return i;
  sites.push_back(name);
  return static_cast<int>(sites.size()) - 1;
}

void SensorLog::site_track(int site, Eigen::VectorXd& t_seconds, Eigen::MatrixX3d& ypr) const {
  Eigen::Index n = 0;
  for (const SiteSample& s : samples) n += s.site == site ? 1 : 0;
  t_seconds.resize(n);
  ypr.resize(n, 3);
  Eigen::Index k = 0;
  for (const SiteSample& s : samples) {
    if (s.site != site) continue;
    t_seconds(k) = static_cast<double>(s.utime) * 1e-6;
    ypr.row(k) = s.ypr.transpose();
    ++k;
  }
}

SensorLogReader::SensorLogReader(const std::string& path)
    : file_(std::make_unique<std::ifstream>(path)), name_(path) {
  if (!*file_) throw Error(path + ": cannot open sensor log for reading: " + std::strerror(errno));
  in_ = file_.get();
  read_header();
}

SensorLogReader::SensorLogReader(std::istream& in, std::string name) : in_(&in), name_(std::move(name)) {
  read_header();
}

bool SensorLogReader::next_line(std::string& t) {
  std::string line;
  while (std::getline(*in_, line)) {
    ++line_;
    t = trim(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      comments_.push_back(trim(std::string_view(t).substr(1)));
      continue;
    }
    return true;
  }
  return false;
}

void SensorLogReader::read_header() {
  std::string t;
  if (next_line(t)) {
    const auto cells = split(t);
    columns_ = static_cast<int>(cells.size());
    const char* angle_names[3] = {"yaw", "pitch", "roll"};
    for (int c = 0; c < columns_; ++c) {
      const std::string& h = cells[static_cast<std::size_t>(c)];
      auto dup = [&](int& col) {
        if (col >= 0)
          throw FormatError(name_ + ":" + std::to_string(line_) + ":" + std::to_string(c + 1) +
                            ": duplicate column '" + excerpt(h) + "'");
        col = c;
      };
      if (h == "utime") {
        dup(col_utime_);
        continue;
      }
      if (h == "site") {
        dup(col_site_);
        continue;
      }
      for (int a = 0; a < 3; ++a) {
        const std::string base = angle_names[a];
        if (h == base || h == base + "_rad") {
          dup(col_angle_[a]);
          angle_scale_[a] = 1.0;
        } else if (h == base + "_deg") {
          dup(col_angle_[a]);
          angle_scale_[a] = kPi / 180.0;
        }
      }
    }
    std::string missing;
    if (col_utime_ < 0) missing += " utime";
    if (col_site_ < 0) missing += " site";
    for (int a = 0; a < 3; ++a)
      if (col_angle_[a] < 0) missing += std::string(" ") + angle_names[a] + "_rad";
    if (!missing.empty())
      throw FormatError(name_ + ":" + std::to_string(line_) + ": sensor log header lacks column(s)" +
                        missing + " (expected utime,site,yaw_rad,pitch_rad,roll_rad; found '" + excerpt(t) +
                        "')");
    return;
  }
  throw FormatError(name_ + ": empty sensor log (expected a header utime,site,yaw_rad,pitch_rad,roll_rad)");
}

bool SensorLogReader::next(SiteSample& sample) {
  std::string t;
  if (next_line(t)) {
    const auto cells = split(t);
    const std::string where = name_ + ":" + std::to_string(line_);
    if (static_cast<int>(cells.size()) != columns_)
      throw FormatError(where + ": expected " + std::to_string(columns_) +
                        " comma-separated cells as in the header, found " + std::to_string(cells.size()));
    auto at = [&](int c, const char* what) -> std::string {
      return where + ":" + std::to_string(c + 1) + " (" + what + ")";
    };
    // utime
    const std::string& u = cells[static_cast<std::size_t>(col_utime_)];
    std::int64_t utime = 0;
    const auto ru = std::from_chars(u.data(), u.data() + u.size(), utime);
    if (u.empty() || ru.ec != std::errc() || ru.ptr != u.data() + u.size())
      throw FormatError(at(col_utime_, "utime") + ": expected an integer number of microseconds, found '" +
                        excerpt(u) + "'");
    // site
    const std::string& name = cells[static_cast<std::size_t>(col_site_)];
    if (name.empty() || name.find_first_of(" \t") != std::string::npos)
      throw FormatError(at(col_site_, "site") + ": expected a site name without blanks, found '" +
                        excerpt(name) + "'");
    int site = -1;
    for (std::size_t i = 0; i < sites_.size(); ++i)
      if (sites_[i] == name) site = static_cast<int>(i);
    if (site < 0) {
      sites_.push_back(name);
      last_utime_.push_back(utime);
      site = static_cast<int>(sites_.size()) - 1;
    }
    auto& last = last_utime_[static_cast<std::size_t>(site)];
    if (utime < last)
      throw FormatError(at(col_utime_, "utime") + ": time goes backwards for site '" + excerpt(name) + "' (" +
                        std::to_string(utime) + " after " + std::to_string(last) + ")");
    last = utime;
    // angles
    Eigen::Vector3d ypr;
    const char* names[3] = {"yaw", "pitch", "roll"};
    for (int a = 0; a < 3; ++a) {
      const std::string& cell = cells[static_cast<std::size_t>(col_angle_[a])];
      double v = 0;
      const auto rv = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      if (cell.empty() || rv.ec != std::errc() || rv.ptr != cell.data() + cell.size() || !std::isfinite(v))
        throw FormatError(at(col_angle_[a], names[a]) + ": expected a finite number, found '" +
                          excerpt(cell) + "'");
      ypr(a) = v * angle_scale_[a];
    }
    if (std::abs(ypr(1)) > 0.5 * kPi + 1e-6)
      throw FormatError(at(col_angle_[1], "pitch") + ": pitch " +
                        cells[static_cast<std::size_t>(col_angle_[1])] +
                        " is outside [-pi/2, pi/2] (Z-Y'-X'' pitch; degrees in a column without _deg?)");
    sample.utime = utime;
    sample.site = site;
    sample.ypr = ypr;
    return true;
  }
  return false;
}

namespace {
SensorLog read_all(SensorLogReader& reader) {
  SensorLog log;
  SiteSample s;
  while (reader.next(s)) log.samples.push_back(s);
  log.sites = reader.sites();
  log.comments = reader.comments();
  return log;
}
}  // namespace

SensorLog parse_sensor_log(std::istream& in, const std::string& name) {
  SensorLogReader reader(in, name);
  return read_all(reader);
}

SensorLog read_sensor_log(const std::string& path) {
  SensorLogReader reader(path);
  return read_all(reader);
}

void write_sensor_log(std::ostream& out, const SensorLog& log) {
  for (const std::string& c : log.comments) out << "# " << c << '\n';
  out << "utime,site,yaw_rad,pitch_rad,roll_rad\n";
  for (const SiteSample& s : log.samples) {
    if (s.site < 0 || s.site >= static_cast<int>(log.sites.size()))
      throw InvalidArgument("write_sensor_log: sample site index " + std::to_string(s.site) +
                            " out of range (" + std::to_string(log.sites.size()) + " sites)");
    out << s.utime << ',' << log.sites[static_cast<std::size_t>(s.site)] << ',' << format_double17(s.ypr.x())
        << ',' << format_double17(s.ypr.y()) << ',' << format_double17(s.ypr.z()) << '\n';
  }
}

void write_sensor_log(const std::string& path, const SensorLog& log) {
  std::ostringstream text;
  write_sensor_log(text, log);
  write_file_atomic(path, text.str());
}

}  // namespace imupose::io
