// The raw sensor log: timestamped yaw/pitch/roll per body site, as posesynth writes it, the daemon
// records it and its replay input reads it; also how a real recording made alongside mocap comes in
// (time_alignment.hpp aligns it to the BVH).
//
// Format (CSV, one reading per line, in time order):
//     # optional comment lines (e.g. the tool and options that wrote the log)
//     utime,site,yaw_rad,pitch_rad,roll_rad
//     1000000,left_wrist,0.1234,-1.2001,0.0051
// - utime: int64 microseconds (any epoch), non-decreasing per site;
// - site: body-site name (virtual_sensor.hpp: left_wrist, right_wrist, left_shin, right_shin; any
//   name without commas/blanks is accepted so other sites can be logged);
// - angles: Z-Y'-X'' intrinsic yaw, pitch, roll of the sensor in the Z-up world. The unit is in the
//   column name: `_rad` (written by imupose), bare `yaw`/`pitch`/`roll` are radians too, `_deg` columns
//   (a hand-made log) are converted to radians on reading. Pitch must lie in [-90, 90] deg: a degree
//   log mislabelled as radians is caught there.
// Errors name file, line and column (FormatError); blank lines, '#' comments and CRLF are accepted.
#pragma once

#include "imupose/sensors/site_sample.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <fstream>
#include <istream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace imupose::io {

/// A whole log in memory. samples[i].site indexes `sites` (order of first appearance when read).
struct SensorLog {
  std::vector<std::string> sites;
  std::vector<SiteSample> samples;
  std::vector<std::string> comments;  ///< '#' lines without the '#', written back by write_sensor_log

  /// Index of `name` in sites, or -1.
  [[nodiscard]] int site_index(std::string_view name) const noexcept;
  /// Index of `name`, appending it when new.
  int add_site(const std::string& name);
  /// Times [s] (utime / 1e6) and yaw/pitch/roll (n x 3) of one site's samples, in file order.
  void site_track(int site, Eigen::VectorXd& t_seconds, Eigen::MatrixX3d& ypr) const;
};

/// Streaming reader (for long recordings); read_sensor_log() is built on it.
class SensorLogReader {
 public:
  /// Opens the file and reads the header. Throws Error (cannot open) or FormatError (bad header).
  explicit SensorLogReader(const std::string& path);
  /// Reads from a stream (`name` used in messages).
  SensorLogReader(std::istream& in, std::string name);

  /// Next reading; false at the end. `sample.site` indexes sites(), which grows as new names appear.
  /// Throws FormatError "file:line:column (name): ..." for a bad row.
  bool next(SiteSample& sample);
  [[nodiscard]] const std::vector<std::string>& sites() const noexcept { return sites_; }
  [[nodiscard]] const std::vector<std::string>& comments() const noexcept { return comments_; }
  [[nodiscard]] int line() const noexcept { return line_; }

 private:
  void read_header();
  bool next_line(std::string& trimmed);  ///< next non-blank, non-comment line (comments collected)
  std::unique_ptr<std::ifstream> file_;
  std::istream* in_ = nullptr;
  std::string name_;
  int line_ = 0;
  int columns_ = 0;
  int col_utime_ = -1, col_site_ = -1;
  int col_angle_[3] = {-1, -1, -1};
  double angle_scale_[3] = {1.0, 1.0, 1.0};
  std::vector<std::string> sites_;
  std::vector<std::int64_t> last_utime_;
  std::vector<std::string> comments_;
};

/// Reads a whole log. Throws as SensorLogReader.
[[nodiscard]] SensorLog read_sensor_log(const std::string& path);
[[nodiscard]] SensorLog parse_sensor_log(std::istream& in, const std::string& name);

/// Writes `log` (header utime,site,yaw_rad,pitch_rad,roll_rad; 17 significant digits so it reads
/// back bit-exactly) atomically: to a temporary file renamed over `path` only when complete. Throws
/// Error when the file cannot be written, InvalidArgument for a sample whose site is out of range.
void write_sensor_log(const std::string& path, const SensorLog& log);
/// Same to a stream.
void write_sensor_log(std::ostream& out, const SensorLog& log);

}  // namespace imupose::io
