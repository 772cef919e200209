// Progress of a long run on stderr. On a terminal one line is rewritten in place with the stage, its
// count and the current item; in a log (not a terminal) only one line per finished stage is written,
// with its wall time, so a log holds no counters that mean nothing there ("0/0") and no line per task.
#pragma once

#include <chrono>
#include <ostream>
#include <string>

namespace imupose::cli {

class StageProgress {
 public:
  /// `tool` prefixes every line; `terminal`: stderr is a terminal (isatty).
  StageProgress(std::string tool, bool terminal, std::ostream& out);
  StageProgress(const StageProgress&) = delete;
  StageProgress& operator=(const StageProgress&) = delete;
  ~StageProgress();

  /// An event of `stage`: `done` of `total` (total 0: no count known) and what is being done.
  void update(const std::string& stage, const std::string& item, int done = 0, int total = 0);
  /// Ends the current stage (its line in a log; a line break on a terminal).
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  std::string tool_;
  bool terminal_;
  std::ostream& out_;
  std::string stage_, last_item_;
  int done_ = 0, total_ = 0;
  Clock::time_point stage_start_{};
};

}  // namespace imupose::cli
