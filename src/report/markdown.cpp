#include "report/markdown.hpp"

#include "imupose/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

namespace imupose::report {

namespace {
std::size_t display_width(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80 ? 1 : 0;
  return n;
}
}  // namespace

MarkdownTable::MarkdownTable(std::vector<std::string> headers, std::vector<Align> align)
    : headers_(std::move(headers)), align_(std::move(align)) {
  if (headers_.empty()) throw InvalidArgument("MarkdownTable: at least one column header is required");
  align_.resize(headers_.size(), Align::kLeft);
}

MarkdownTable& MarkdownTable::add_row(std::vector<std::string> cells) {
  if (cells.size() > headers_.size()) {
    throw InvalidArgument("MarkdownTable: row " + std::to_string(rows_.size() + 1) + " has " +
                          std::to_string(cells.size()) + " cells, the table has " +
                          std::to_string(headers_.size()) + " columns");
  }
  cells.resize(headers_.size());
  rows_.push_back(std::move(cells));
  return *this;
}

std::string markdown_escape_cell(const std::string& cell) {
  std::string out;
  for (char c : cell) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string MarkdownTable::str() const {
  const std::size_t n = headers_.size();
  std::vector<std::vector<std::string>> all;
  all.reserve(rows_.size() + 1);
  std::vector<std::string> h;
  for (const auto& s : headers_) h.push_back(markdown_escape_cell(s));
  all.push_back(h);
  for (const auto& r : rows_) {
    std::vector<std::string> e;
    for (const auto& s : r) e.push_back(markdown_escape_cell(s));
    all.push_back(std::move(e));
  }
  std::vector<std::size_t> w(n, 3);
  for (const auto& r : all)
    for (std::size_t c = 0; c < n; ++c) w[c] = std::max(w[c], display_width(r[c]));
  auto pad = [&](const std::string& s, std::size_t c) {
    const std::size_t fill = w[c] - display_width(s);
    if (align_[c] == Align::kRight) return std::string(fill, ' ') + s;
    if (align_[c] == Align::kCenter)
      return std::string(fill / 2, ' ') + s + std::string(fill - fill / 2, ' ');
    return s + std::string(fill, ' ');
  };
  std::ostringstream out;
  auto row = [&](const std::vector<std::string>& r) {
    out << '|';
    for (std::size_t c = 0; c < n; ++c) out << ' ' << pad(r[c], c) << " |";
    out << '\n';
  };
  row(all[0]);
  out << '|';
  for (std::size_t c = 0; c < n; ++c) {
    std::string dash(w[c], '-');
    if (align_[c] == Align::kRight) dash.back() = ':';
    if (align_[c] == Align::kCenter) dash.front() = dash.back() = ':';
    out << ' ' << dash << " |";
  }
  out << '\n';
  for (std::size_t i = 1; i < all.size(); ++i) row(all[i]);
  return out.str();
}

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string fmt_mean_sd(double mean, double sd, int decimals) {
  if (!std::isfinite(mean)) return "–";
  if (!std::isfinite(sd)) return fmt(mean, decimals);
  return fmt(mean, decimals) + " ± " + fmt(sd, decimals);
}

std::string fmt_percent(double fraction, int decimals) {
  if (!std::isfinite(fraction)) return "–";
  return fmt(100 * fraction, decimals) + "%";
}

}  // namespace imupose::report
