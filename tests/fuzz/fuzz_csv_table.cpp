// Fuzz target for the tabular CSV reader (posetrain / posepredict input): any input either parses into
// a table whose numeric part is finite and consistently sized, or throws an imupose::Error whose
// message is short and printable (never a crash, another exception type, or the whole offending
// input echoed back).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "imupose/core/error.hpp"
#include "io/csv_table.hpp"

namespace {

/// A message may quote some input, not all of it: the file name, a line:column and about 80 bytes.
void check_message(const char* what, std::size_t input_size) {
  const std::string msg(what);
  if (msg.size() > 400 && msg.size() > input_size / 2) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  imupose::io::CsvTable table;
  try {
    table = imupose::io::parse_csv(text, "fuzz.csv");
  } catch (const imupose::Error& e) {
    check_message(e.what(), size);
    return 0;
  }
  for (const auto& row : table.rows)
    if (row.size() != table.header.size()) std::abort();
  if (table.line_numbers.size() != table.rows.size()) std::abort();
  for (const bool require_targets : {false, true}) {
    try {
      const imupose::io::TabularData d = imupose::io::to_tabular(table, require_targets);
      const auto n = static_cast<Eigen::Index>(table.rows.size());
      if (d.x.rows() != n || d.y.rows() != n || n == 0) std::abort();
      if (d.x.cols() != static_cast<Eigen::Index>(d.feature_names.size()) || d.x.cols() == 0) std::abort();
      if (!d.x.allFinite() || !d.y.allFinite()) std::abort();
      if (require_targets && d.y.cols() == 0) std::abort();
    } catch (const imupose::Error& e) {
      check_message(e.what(), size);
    }
  }
  return 0;
}
