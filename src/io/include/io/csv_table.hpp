// The tabular training/prediction format (CSV) shared by posetrain, posepredict and posesynth.
//
// A header row names the columns: optional `sequence` and `activity` columns, feature columns
// `x:<name>` and target columns `y:<name>` (joint angles in radians); other columns are kept as extra
// text columns. Cells are separated by commas; no quoting is needed for these numeric files, but
// double-quoted cells are accepted. Errors name the file, the 1-based line and column.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace imupose::io {

/// A CSV file as text cells, after structural checks (no ragged rows).
struct CsvTable {
  std::string path;                 ///< for error messages
  std::vector<std::string> header;  ///< column names
  std::vector<std::vector<std::string>> rows;
  std::vector<int> line_numbers;  ///< 1-based source line of each row
  /// Index of column `name`, or -1.
  [[nodiscard]] int column(const std::string& name) const;
};

/// Reads a CSV file. Throws FormatError (file:line) on an empty file, duplicate column names or a row
/// whose cell count differs from the header's. Blank lines are skipped; CRLF is accepted.
CsvTable read_csv(const std::string& path);
/// Same from text (path used in messages only).
CsvTable parse_csv(const std::string& text, const std::string& path);

/// The numeric content of a tabular file: rows are frames in time order.
struct TabularData {
  std::vector<std::string> feature_names;  ///< without the "x:" prefix
  std::vector<std::string> target_names;   ///< without the "y:" prefix
  Eigen::MatrixXd x;                       ///< frames × features
  Eigen::MatrixXd y;                       ///< frames × targets (0 columns if none)
  std::vector<std::string> activity;       ///< per frame; empty strings when the column is absent
  std::vector<std::string> sequence;       ///< per frame; empty strings when the column is absent
  bool has_activity = false;
  bool has_sequence = false;
};

/// Extracts x:/y: columns. `require_targets`: at least one y: column must exist. Throws FormatError
/// naming file, line and column for a non-numeric or non-finite cell, for missing x: columns and for a
/// table without data rows.
TabularData to_tabular(const CsvTable& table, bool require_targets);

/// Picks the named feature columns (in that order) from a tabular file, so a model's feature order
/// wins over the file's; a missing column → FormatError listing every missing name.
Eigen::MatrixXd select_features(const TabularData& data, const std::vector<std::string>& names,
                                const std::string& path);

/// Writes a CSV atomically (io::write_file_atomic: a temporary file renamed over `path` when complete),
/// so a failure never leaves a half-written file; failures are FormatErrors naming the path.
void write_csv_atomic(const std::string& path, const std::vector<std::string>& header,
                      const std::vector<std::vector<std::string>>& rows);

/// Formats a double so that it parses back to the same value.
std::string format_double(double v);

}  // namespace imupose::io
