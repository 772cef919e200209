#include "io/csv_table.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "imupose/core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/message_text.hpp"

namespace imupose::io {
namespace {

std::string where(const std::string& path, int line) {
  return path + ":" + std::to_string(line);
}

std::string trim(std::string s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> split_cells(const std::string& line, const std::string& path, int line_no) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell.push_back('"');
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell.push_back(c);
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.push_back(trim(cell));
      cell.clear();
    } else {
      cell.push_back(c);
    }
  }
  if (quoted) throw FormatError(where(path, line_no) + ": unterminated quoted cell");
  cells.push_back(trim(cell));
  return cells;
}

}  // namespace

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

CsvTable parse_csv(const std::string& text, const std::string& path) {
  CsvTable table;
  table.path = path;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    auto cells = split_cells(line, path, line_no);
    if (table.header.empty()) {
      std::set<std::string> seen;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        if (cells[c].empty())
          throw FormatError(where(path, line_no) + ": header column " + std::to_string(c + 1) + " is empty");
        if (!seen.insert(cells[c]).second)
          throw FormatError(where(path, line_no) + ": duplicate column name '" + excerpt(cells[c]) + "'");
      }
      table.header = std::move(cells);
      continue;
    }
    if (cells.size() != table.header.size())
      throw FormatError(where(path, line_no) + ": expected " + std::to_string(table.header.size()) +
                        " cells as in the header, found " + std::to_string(cells.size()));
    table.rows.push_back(std::move(cells));
    table.line_numbers.push_back(line_no);
  }
  if (table.header.empty()) throw FormatError(path + ": empty file, expected a header row");
  return table;
}

CsvTable read_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path + ": cannot open for reading: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_csv(text.str(), path);
}

TabularData to_tabular(const CsvTable& table, bool require_targets) {
  TabularData data;
  std::vector<int> x_cols;
  std::vector<int> y_cols;
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    const std::string& h = table.header[c];
    if (h.rfind("x:", 0) == 0) {
      x_cols.push_back(static_cast<int>(c));
      data.feature_names.push_back(h.substr(2));
    } else if (h.rfind("y:", 0) == 0) {
      y_cols.push_back(static_cast<int>(c));
      data.target_names.push_back(h.substr(2));
    }
  }
  if (x_cols.empty())
    throw FormatError(table.path + ":1: no feature columns (expected columns named x:<feature>)");
  if (require_targets && y_cols.empty())
    throw FormatError(table.path + ":1: no target columns (expected columns named y:<joint dof>)");
  if (table.rows.empty())
    throw FormatError(table.path + ": no data rows after the header line (the file has no frames)");
  const int act_col = table.column("activity");
  const int seq_col = table.column("sequence");
  data.has_activity = act_col >= 0;
  data.has_sequence = seq_col >= 0;
  const auto n = static_cast<Eigen::Index>(table.rows.size());
  data.x.resize(n, static_cast<Eigen::Index>(x_cols.size()));
  data.y.resize(n, static_cast<Eigen::Index>(y_cols.size()));
  data.activity.resize(table.rows.size());
  data.sequence.resize(table.rows.size());
  auto number = [&](std::size_t r, int c) {
    const std::string& cell = table.rows[r][static_cast<std::size_t>(c)];
    double v = 0;
    const char* first = cell.data();
    const char* last = cell.data() + cell.size();
    const auto res = std::from_chars(first, last, v);
    if (cell.empty() || res.ec != std::errc() || res.ptr != last || !std::isfinite(v))
      throw FormatError(where(table.path, table.line_numbers[r]) + ": column " + std::to_string(c + 1) +
                        " ('" + excerpt(table.header[static_cast<std::size_t>(c)]) +
                        "'): expected a finite number, found '" + excerpt(cell) + "'");
    return v;
  };
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto ri = static_cast<Eigen::Index>(r);
    for (std::size_t k = 0; k < x_cols.size(); ++k)
      data.x(ri, static_cast<Eigen::Index>(k)) = number(r, x_cols[k]);
    for (std::size_t k = 0; k < y_cols.size(); ++k)
      data.y(ri, static_cast<Eigen::Index>(k)) = number(r, y_cols[k]);
    if (act_col >= 0) {
      data.activity[r] = table.rows[r][static_cast<std::size_t>(act_col)];
      if (data.activity[r].empty())
        throw FormatError(where(table.path, table.line_numbers[r]) + ": column " +
                          std::to_string(act_col + 1) + " ('activity') is empty");
    }
    if (seq_col >= 0) data.sequence[r] = table.rows[r][static_cast<std::size_t>(seq_col)];
  }
  return data;
}

namespace {

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The sensor feature representation of a list of feature names ("gravity": <site>.gx/.gy/.gz,
// "pitch_roll": <site>.pitch/.roll), or "" when it is neither.
std::string representation_of(const std::vector<std::string>& names) {
  bool gravity = !names.empty(), pitch_roll = !names.empty();
  for (const auto& n : names) {
    gravity = gravity && (ends_with(n, ".gx") || ends_with(n, ".gy") || ends_with(n, ".gz"));
    pitch_roll = pitch_roll && (ends_with(n, ".pitch") || ends_with(n, ".roll"));
  }
  return gravity ? "gravity" : pitch_roll ? "pitch_roll" : "";
}

// When a file has the other sensor representation than the model, say which option makes a match.
std::string representation_hint(const std::vector<std::string>& wanted,
                                const std::vector<std::string>& present) {
  const std::string want = representation_of(wanted), have = representation_of(present);
  if (want.empty() || have.empty() || want == have) return "";
  return "; the model takes " + want + " features and the file has " + have +
         " features: make the file with posesynth --features " + want +
         " (or train the model with --features " + have + ")";
}

}  // namespace

Eigen::MatrixXd select_features(const TabularData& data, const std::vector<std::string>& names,
                                const std::string& path) {
  std::vector<Eigen::Index> index;
  std::string missing;
  for (const auto& name : names) {
    Eigen::Index found = -1;
    for (std::size_t k = 0; k < data.feature_names.size(); ++k)
      if (data.feature_names[k] == name) found = static_cast<Eigen::Index>(k);
    if (found < 0) missing += (missing.empty() ? "" : ", ") + std::string("x:") + name;
    index.push_back(found);
  }
  if (!missing.empty())
    throw FormatError(path + ":1: missing feature columns the model needs: " + missing +
                      representation_hint(names, data.feature_names));
  Eigen::MatrixXd x(data.x.rows(), static_cast<Eigen::Index>(names.size()));
  for (std::size_t k = 0; k < index.size(); ++k) x.col(static_cast<Eigen::Index>(k)) = data.x.col(index[k]);
  return x;
}

std::string format_double(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

void write_csv_atomic(const std::string& path, const std::vector<std::string>& header,
                      const std::vector<std::vector<std::string>>& rows) {
  std::string text;
  auto append_row = [&text](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c) text += ',';
      text += cells[c];
    }
    text += '\n';
  };
  append_row(header);
  for (const auto& row : rows) append_row(row);
  try {
    write_file_atomic(path, text);
  } catch (const FormatError&) {
    throw;
  } catch (const Error& e) {
    // The tabular API reports every file problem as a FormatError (see csv_table.hpp).
    throw FormatError(e.what());
  }
}

}  // namespace imupose::io
