#include "cli/stage_progress.hpp"

#include <cstdio>

namespace imupose::cli {

StageProgress::StageProgress(std::string tool, bool terminal, std::ostream& out)
    : tool_(std::move(tool)), terminal_(terminal), out_(out) {}

StageProgress::~StageProgress() {
  finish();
}

void StageProgress::update(const std::string& stage, const std::string& item, int done, int total) {
  if (stage != stage_) {
    finish();
    stage_ = stage;
    stage_start_ = Clock::now();
  }
  last_item_ = item;
  done_ = done;
  total_ = total;
  if (!terminal_) return;
  out_ << "\r\033[K" << tool_ << ": " << stage;
  if (total > 0) out_ << " " << done << "/" << total;
  if (!item.empty()) out_ << " " << item;
  out_ << std::flush;
}

void StageProgress::finish() {
  if (stage_.empty()) return;
  if (terminal_) {
    out_ << "\n";
  } else {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.1f",
                  std::chrono::duration<double>(Clock::now() - stage_start_).count());
    out_ << tool_ << ": " << stage_ << " finished in " << seconds << " s";
    if (total_ > 0) out_ << " (" << done_ << "/" << total_ << ")";
    if (!last_item_.empty()) out_ << ": " << last_item_;
    out_ << "\n";
  }
  out_ << std::flush;
  stage_.clear();
}

}  // namespace imupose::cli
