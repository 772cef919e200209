#include "eval/study_report.hpp"

#include "imupose/core/error.hpp"

#include <filesystem>
#include <sstream>

#include "io/atomic_file.hpp"
#include "report_sections.hpp"

namespace imupose::eval {

std::string study_markdown(const StudyResult& s) {
  namespace sec = report_sections;
  std::ostringstream md;
  md << sec::header(s);
  // Experiments not run (poseeval --sections) are absent from the result and from the report.
  if (s.known_activity && s.classification && s.combined)
    md << sec::known_activity(s) << sec::classification(s) << sec::combined(s);
  if (s.calibration && !s.calibration->variants.empty()) md << sec::calibration(s);
  if (s.sensors) md << sec::sensors(s);
  if (s.training_size) md << sec::training_size(s);
  if (s.chronological) md << sec::chronological(s);
  return md.str();
}

std::vector<ReportFile> study_report_files(const StudyResult& s, bool with_json) {
  namespace sec = report_sections;
  std::vector<ReportFile> files;
  const auto put = [&](const std::string& name, std::string content) {
    if (!content.empty()) files.push_back({name, std::move(content)});
  };
  if (with_json) put("report.json", nlohmann::json(s).dump(1) + "\n");
  if (s.known_activity && s.classification && s.combined) {
    put("known_activity.svg", sec::plot_known_activity(*s.known_activity));
    put("confusion.svg", sec::plot_confusion(*s.classification));
    put("window_weights.svg", sec::plot_window_weights(*s.combined, s.classification->activities));
    put("window_error.svg", sec::plot_window_error(*s.combined));
    put("traces.svg", sec::plot_traces(*s.combined));
    put("skeletons.svg", sec::plot_skeletons(*s.combined));
  }
  if (s.calibration) put("calibration.svg", sec::plot_calibration(*s.calibration));
  if (s.sensors) put("sensors.svg", sec::plot_sensors(*s.sensors));
  if (s.training_size) put("training_size.svg", sec::plot_training_size(*s.training_size));
  put("report.md", study_markdown(s));
  return files;
}

std::vector<std::string> write_study_report(const StudyResult& s, const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error("cannot create output folder '" + out_dir + "': " + ec.message());
  std::vector<std::string> written;
  for (const ReportFile& f : study_report_files(s)) {
    const std::string p = (fs::path(out_dir) / f.name).string();
    io::write_file_atomic(p, f.content);
    written.push_back(p);
  }
  return written;
}

}  // namespace imupose::eval
