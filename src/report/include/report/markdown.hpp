// Markdown helpers for poseeval's report.md: GitHub-flavoured pipe tables and number formatting.
#pragma once

#include <string>
#include <vector>

namespace imupose::report {

enum class Align { kLeft, kRight, kCenter };

/// A pipe table. Cells are escaped (| and newlines) so any label is safe; columns are padded so the
/// raw markdown is readable too.
class MarkdownTable {
 public:
  explicit MarkdownTable(std::vector<std::string> headers, std::vector<Align> align = {});
  /// Adds a row; a row with fewer cells is padded with empty cells, more cells throw InvalidArgument.
  MarkdownTable& add_row(std::vector<std::string> cells);
  std::size_t rows() const { return rows_.size(); }
  std::string str() const;

 private:
  std::vector<std::string> headers_;
  std::vector<Align> align_;
  std::vector<std::vector<std::string>> rows_;
};

/// Escapes a cell: '|' → '\|', newlines → spaces.
std::string markdown_escape_cell(const std::string& cell);
/// Fixed-point number ("–" for NaN/Inf).
std::string fmt(double v, int decimals = 2);
/// "m ± s" with fixed decimals ("–" for NaN).
std::string fmt_mean_sd(double mean, double sd, int decimals = 2);
/// Percent of a fraction, e.g. 0.9412 → "94.1%".
std::string fmt_percent(double fraction, int decimals = 1);

}  // namespace imupose::report
