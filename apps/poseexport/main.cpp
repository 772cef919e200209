// poseexport: turns a recorded poseserver session (an lcm-logger file of IMUPOSE_POSE and
// IMUPOSE_SKELETON) into files other tools open: BVH of the person's skeleton with the estimated
// angles (Blender, MotionBuilder) and a CSV of the angles. The skeleton comes from the log's
// skeleton_t messages, the frame time from the poses' times (their median interval).
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"
#include "io/body_skeleton_file.hpp"
#include "io/csv_table.hpp"
#include "server/session_log.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;

void write_session_csv(const std::string& path, const imupose::server::SessionLog& s) {
  std::vector<std::string> header = {"utime", "seq", "activity"};
  for (const auto& n : s.joint_names) header.push_back("y:" + n);
  std::vector<std::vector<std::string>> rows;
  for (Eigen::Index r = 0; r < s.angles.rows(); ++r) {
    const auto ri = static_cast<std::size_t>(r);
    const int w = s.window_class[ri];
    std::vector<std::string> row = {std::to_string(s.utime[ri]), std::to_string(s.seq[ri]),
                                    w >= 0 && w < static_cast<int>(s.activity_names.size())
                                        ? s.activity_names[static_cast<std::size_t>(w)]
                                        : ""};
    for (Eigen::Index j = 0; j < s.angles.cols(); ++j)
      row.push_back(imupose::io::format_double(s.angles(r, j)));
    rows.push_back(std::move(row));
  }
  imupose::io::write_csv_atomic(path, header, rows);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "poseexport: export a recorded poseserver session (lcm-logger file) as BVH and/or CSV.\n"
      "BVH: the skeleton of the log's skeleton_t messages, the estimated angles, one frame per pose_t.\n"
      "CSV: utime, seq, activity (the window's class), y:<joint> angles in radians."};
  std::string log_path;
  std::string bvh_path;
  std::string csv_path;
  std::string pose_channel = "IMUPOSE_POSE";
  std::string skeleton_channel = "IMUPOSE_SKELETON";
  double frame_time = 0.0;
  app.add_option("--lcm-log", log_path, "LCM log file (lcm-logger) of a poseserver session")
      ->required()
      ->check(CLI::ExistingFile);
  auto* bvh = app.add_option("--bvh", bvh_path, "write the session as BVH (written atomically)");
  auto* csv = app.add_option("--csv", csv_path, "write the session's angles as CSV (written atomically)");
  app.add_option("--pose-channel", pose_channel, "channel of the pose_t messages")->capture_default_str();
  app.add_option("--skeleton-channel", skeleton_channel, "channel of the skeleton_t messages")
      ->capture_default_str();
  app.add_option("--frame-time", frame_time, "BVH seconds per frame; 0 = the median interval of the poses")
      ->default_val(0.0)
      ->check(CLI::NonNegativeNumber);
  app.set_version_flag("--version", std::string("poseexport ") + IMUPOSE_VERSION);
  try {
    app.parse(argc, argv);
    if (bvh->count() == 0 && csv->count() == 0) throw CLI::RequiredError("--bvh or --csv");
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }

  try {
    const imupose::server::SessionLog s =
        imupose::server::read_session_log(log_path, pose_channel, skeleton_channel);
    if (s.angles.rows() == 0) throw imupose::FormatError(log_path + ": no pose_t on " + pose_channel);
    if (!csv_path.empty()) {
      write_session_csv(csv_path, s);
      std::cerr << "poseexport: " << s.angles.rows() << " poses written to " << csv_path << "\n";
    }
    if (!bvh_path.empty()) {
      if (!s.body)
        throw imupose::FormatError(log_path + ": the skeleton_t messages carry no body skeleton (model '" +
                                   s.model_id + "'): no BVH possible");
      if (frame_time == 0.0) frame_time = s.median_frame_time();
      if (!(frame_time > 0.0))
        throw imupose::FormatError(log_path +
                                   ": cannot tell the frame time from the poses: give --frame-time");
      imupose::io::write_body_bvh(bvh_path, *s.body, s.angles, frame_time);
      std::cerr << "poseexport: " << s.angles.rows() << " BVH frames (" << frame_time
                << " s each) written to " << bvh_path << "\n";
    }
    return kExitOk;
  } catch (const imupose::Error& e) {
    std::cerr << "poseexport: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "poseexport: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}
