#include "report/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <utility>

namespace imupose::report {

namespace {

constexpr double kFont = 12;       // tick labels, legend
constexpr double kTitleFont = 15;  // plot title
constexpr double kAxisFont = 13;   // axis titles

bool finite(double v) {
  return std::isfinite(v);
}

// Approximate rendered width of a label in a sans-serif font (no font metrics available).
double text_width(const std::string& s, double font) {
  // Count code points, not bytes (°, ±, λ are multi-byte in UTF-8).
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80 ? 1 : 0;
  return 0.58 * font * static_cast<double>(n);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s(buf);
  // Trim trailing zeros to keep files small; "-0" → "0".
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0" || s.empty()) s = "0";
  return s;
}

class Svg {
 public:
  Svg(double w, double h) : w_(w), h_(h) {
    out_ << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(w) << "\" height=\"" << num(h)
         << "\" viewBox=\"0 0 " << num(w) << ' ' << num(h)
         << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n"
         << "<rect x=\"0\" y=\"0\" width=\"" << num(w) << "\" height=\"" << num(h)
         << "\" fill=\"#ffffff\"/>\n";
  }
  void raw(const std::string& s) { out_ << s; }
  void line(double x1, double y1, double x2, double y2, const std::string& stroke, double width = 1,
            const std::string& extra = "") {
    out_ << "<line x1=\"" << num(x1) << "\" y1=\"" << num(y1) << "\" x2=\"" << num(x2) << "\" y2=\""
         << num(y2) << "\" stroke=\"" << stroke << "\" stroke-width=\"" << num(width) << '"' << extra
         << "/>\n";
  }
  void rect(double x, double y, double w, double h, const std::string& fill, const std::string& extra = "") {
    out_ << "<rect x=\"" << num(x) << "\" y=\"" << num(y) << "\" width=\"" << num(std::max(0.0, w))
         << "\" height=\"" << num(std::max(0.0, h)) << "\" fill=\"" << fill << '"' << extra << "/>\n";
  }
  void text(double x, double y, const std::string& s, double font, const std::string& anchor = "start",
            const std::string& extra = "") {
    out_ << "<text x=\"" << num(x) << "\" y=\"" << num(y) << "\" font-size=\"" << num(font)
         << "\" text-anchor=\"" << anchor << '"' << extra << '>' << xml_escape(s) << "</text>\n";
  }
  void circle(double x, double y, double r, const std::string& fill) {
    out_ << "<circle cx=\"" << num(x) << "\" cy=\"" << num(y) << "\" r=\"" << num(r) << "\" fill=\"" << fill
         << "\"/>\n";
  }
  std::string finish() {
    out_ << "</svg>\n";
    return out_.str();
  }
  double width() const { return w_; }
  double height() const { return h_; }

 private:
  std::ostringstream out_;
  double w_, h_;
};

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!finite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void add_positive(double v) {
    if (finite(v) && v > 0) add(v);
  }
  bool empty() const { return !(lo <= hi); }
};

double nice_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  double n = 10;
  if (f <= 1) {
    n = 1;
  } else if (f <= 2) {
    n = 2;
  } else if (f <= 2.5) {
    n = 2.5;
  } else if (f <= 5) {
    n = 5;
  }
  return n * mag;
}

// Data domain of an axis: the fixed range where given, else the data range rounded out to nice ticks.
std::pair<double, double> domain(const Axis& axis, Range r, int target = 6) {
  if (axis.log) {
    double lo = axis.min.value_or(r.empty() ? 1.0 : r.lo / 1.15);
    double hi = axis.max.value_or(r.empty() ? 10.0 : r.hi * 1.15);
    if (!(lo > 0)) lo = 1e-3;
    if (!(hi > lo)) hi = lo * 10;
    return {lo, hi};
  }
  if (r.empty()) r = Range{0, 1};
  double lo = r.lo, hi = r.hi;
  if (axis.min) lo = *axis.min;
  if (axis.max) hi = *axis.max;
  if (!(hi > lo)) {
    const double pad = lo == 0 ? 1.0 : std::abs(lo) * 0.1;
    lo -= axis.min ? 0 : pad;
    hi = lo + 2 * pad;
  }
  const double step = nice_step(hi - lo, target);
  if (!axis.min) lo = std::floor(lo / step + 1e-9) * step;
  if (!axis.max) hi = std::ceil(hi / step - 1e-9) * step;
  return {lo, hi};
}

std::vector<double> ticks_for(const Scale& s, const Axis& axis, int target = 6) {
  if (!axis.ticks.empty()) return axis.ticks;
  return s.log() ? log_ticks(s.d0(), s.d1()) : nice_ticks(s.d0(), s.d1(), target);
}

std::string color_of(const std::string& given, std::size_t index) {
  return given.empty() ? palette_color(index) : given;
}

struct LegendEntry {
  std::string name;
  std::string color;
  bool dashed = false;
  bool box = false;  // filled square (areas, bars) instead of a line sample
};

double legend_width(const std::vector<LegendEntry>& entries) {
  double w = 0;
  for (const auto& e : entries) w = std::max(w, text_width(e.name, kFont));
  return entries.empty() ? 0 : w + 44;
}

void draw_legend(Svg& svg, const std::vector<LegendEntry>& entries, double x, double y) {
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double yy = y + 18.0 * static_cast<double>(i);
    const auto& e = entries[i];
    if (e.box) {
      svg.rect(x, yy - 9, 14, 10, e.color);
    } else {
      svg.line(x, yy - 4, x + 18, yy - 4, e.color, 2.2, e.dashed ? " stroke-dasharray=\"5,3\"" : "");
    }
    svg.text(x + 24, yy, e.name, kFont);
  }
}

// Axes, grid, ticks and titles around a frame.
void draw_axes(Svg& svg, const Frame& f, const Axis& xa, const Axis& ya, bool x_title = true,
               bool x_tick_labels = true) {
  svg.rect(f.left, f.top, f.width, f.height, "none", " stroke=\"#333333\" stroke-width=\"1\"");
  for (double t : ticks_for(f.y, ya)) {
    const double py = f.y(t);
    if (py < f.top - 0.5 || py > f.top + f.height + 0.5) continue;
    svg.line(f.left, py, f.left + f.width, py, "#e3e3e3", 1);
    svg.line(f.left - 4, py, f.left, py, "#333333", 1);
    svg.text(f.left - 7, py + 4, format_tick(t), kFont, "end");
  }
  for (double t : ticks_for(f.x, xa, 8)) {
    const double px = f.x(t);
    if (px < f.left - 0.5 || px > f.left + f.width + 0.5) continue;
    svg.line(px, f.top, px, f.top + f.height, "#efefef", 1);
    svg.line(px, f.top + f.height, px, f.top + f.height + 4, "#333333", 1);
    if (x_tick_labels) svg.text(px, f.top + f.height + 17, format_tick(t), kFont, "middle");
  }
  if (x_title && !xa.title().empty()) {
    svg.text(f.left + f.width / 2, f.top + f.height + 37, xa.title(), kAxisFont, "middle");
  }
  if (!ya.title().empty()) {
    const double cx = f.left - 52, cy = f.top + f.height / 2;
    svg.text(cx, cy, ya.title(), kAxisFont, "middle",
             " transform=\"rotate(-90 " + num(cx) + ' ' + num(cy) + ")\"");
  }
}

void draw_title(Svg& svg, const std::string& title) {
  if (!title.empty()) svg.text(svg.width() / 2, 24, title, kTitleFont, "middle", " font-weight=\"bold\"");
}

std::vector<LegendEntry> line_legend(const LinePlot& p) {
  std::vector<LegendEntry> out;
  if (!p.legend) return out;
  for (std::size_t i = 0; i < p.series.size(); ++i) {
    if (p.series[i].name.empty()) continue;
    out.push_back({p.series[i].name, color_of(p.series[i].color, i), p.series[i].dashed, false});
  }
  return out;
}

Range x_range(const LinePlot& p) {
  Range r;
  for (const auto& s : p.series) {
    for (double v : s.x) p.x.log ? r.add_positive(v) : r.add(v);
  }
  return r;
}

Range y_range(const LinePlot& p) {
  Range r;
  for (const auto& s : p.series) {
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      const double e = i < s.y_err.size() && finite(s.y_err[i]) ? s.y_err[i] : 0;
      if (p.y.log) {
        r.add_positive(s.y[i] - e);
        r.add_positive(s.y[i] + e);
        r.add_positive(s.y[i]);
      } else {
        r.add(s.y[i] - e);
        r.add(s.y[i] + e);
      }
    }
  }
  for (const auto& l : p.ref_lines) p.y.log ? r.add_positive(l.y) : r.add(l.y);
  return r;
}

Frame make_frame(double left, double top, double width, double height, const Axis& xa, const Range& xr,
                 const Axis& ya, const Range& yr) {
  Frame f;
  f.left = left;
  f.top = top;
  f.width = std::max(10.0, width);
  f.height = std::max(10.0, height);
  const auto [x0, x1] = domain(xa, xr, 8);
  const auto [y0, y1] = domain(ya, yr, 6);
  f.x = Scale(x0, x1, f.left, f.left + f.width, xa.log);
  f.y = Scale(y0, y1, f.top + f.height, f.top, ya.log);
  return f;
}

void draw_series(Svg& svg, const Frame& f, const LinePlot& p) {
  const std::string clip_id = "c" + std::to_string(static_cast<long>(f.top * 10 + f.left));
  svg.raw("<clipPath id=\"" + clip_id + "\"><rect x=\"" + num(f.left) + "\" y=\"" + num(f.top - 2) +
          "\" width=\"" + num(f.width) + "\" height=\"" + num(f.height + 4) + "\"/></clipPath>\n");
  for (const auto& l : p.ref_lines) {
    if (!finite(l.y)) continue;
    const double py = f.y(l.y);
    svg.line(f.left, py, f.left + f.width, py, l.color, 1.2, " stroke-dasharray=\"2,3\"");
    if (!l.label.empty())
      svg.text(f.left + 6, py - 4, l.label, kFont - 1, "start", " fill=\"" + l.color + "\"");
  }
  for (std::size_t si = 0; si < p.series.size(); ++si) {
    const Series& s = p.series[si];
    const std::string color = color_of(s.color, si);
    const std::size_t n = std::min(s.x.size(), s.y.size());
    std::string points;
    auto flush = [&] {
      if (points.empty()) return;
      svg.raw("<polyline class=\"series\" data-series=\"" + std::to_string(si) +
              "\" fill=\"none\" stroke=\"" + color + "\" stroke-width=\"" + num(s.width) +
              "\" stroke-linejoin=\"round\"" + (s.dashed ? " stroke-dasharray=\"6,4\"" : "") +
              " clip-path=\"url(#" + clip_id + ")\" points=\"" + points + "\"/>\n");
      points.clear();
    };
    for (std::size_t i = 0; i < n; ++i) {
      const bool ok =
          finite(s.x[i]) && finite(s.y[i]) && (!p.x.log || s.x[i] > 0) && (!p.y.log || s.y[i] > 0);
      if (!ok) {
        flush();
        continue;
      }
      if (!points.empty()) points += ' ';
      points += num(f.x(s.x[i])) + ',' + num(f.y(s.y[i]));
    }
    flush();
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite(s.x[i]) || !finite(s.y[i])) continue;
      const double px = f.x(s.x[i]), py = f.y(s.y[i]);
      if (i < s.y_err.size() && finite(s.y_err[i]) && s.y_err[i] > 0) {
        const double lo = f.y(p.y.log ? std::max(s.y[i] - s.y_err[i], f.y.d0()) : s.y[i] - s.y_err[i]);
        const double hi = f.y(s.y[i] + s.y_err[i]);
        svg.line(px, lo, px, hi, color, 1.2);
        svg.line(px - 4, lo, px + 4, lo, color, 1.2);
        svg.line(px - 4, hi, px + 4, hi, color, 1.2);
      }
      if (s.markers) svg.circle(px, py, 3.2, color);
    }
  }
}

// One colour per category by index, also used for truth strips.
std::string category_color(int k) {
  return k < 0 ? "#bbbbbb" : palette_color(static_cast<std::size_t>(k));
}

std::string lerp_color(double t) {
  // White → dark blue (sequential, readable numbers on top).
  t = std::clamp(finite(t) ? t : 0.0, 0.0, 1.0);
  const double r0 = 255, g0 = 255, b0 = 255, r1 = 8, g1 = 48, b1 = 107;
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(std::lround(r0 + (r1 - r0) * t)),
                static_cast<int>(std::lround(g0 + (g1 - g0) * t)),
                static_cast<int>(std::lround(b0 + (b1 - b0) * t)));
  return buf;
}

}  // namespace

// ---- basics ----------------------------------------------------------------------------------

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // Control characters other than tab/newline are not allowed in XML 1.0: drop them.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') break;
        out += c;
    }
  }
  return out;
}

std::string palette_color(std::size_t index) {
  static const char* const kColors[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00",
                                        "#56B4E9", "#000000", "#F0E442", "#8C564B", "#7F7F7F"};
  return kColors[index % (sizeof kColors / sizeof kColors[0])];
}

Scale::Scale(double d0, double d1, double p0, double p1, bool log)
    : d0_(d0), d1_(d1), p0_(p0), p1_(p1), log_(log) {}

double Scale::operator()(double v) const {
  if (log_) {
    const double l0 = std::log10(d0_), l1 = std::log10(d1_);
    return p0_ + (std::log10(v) - l0) / (l1 - l0) * (p1_ - p0_);
  }
  return p0_ + (v - d0_) / (d1_ - d0_) * (p1_ - p0_);
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!finite(lo) || !finite(hi) || !(hi > lo)) {
    if (finite(lo)) out.push_back(lo);
    return out;
  }
  const double step = nice_step(hi - lo, std::max(1, target - 1));
  const double start = std::ceil(lo / step - 1e-9) * step;
  for (int i = 0; i < 1000; ++i) {
    double v = start + step * i;
    if (v > hi + step * 1e-9) break;
    if (std::abs(v) < step * 1e-9) v = 0;
    out.push_back(v);
  }
  return out;
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> out;
  if (!(lo > 0) || !(hi > lo)) return out;
  const int e0 = static_cast<int>(std::floor(std::log10(lo)));
  const int e1 = static_cast<int>(std::ceil(std::log10(hi)));
  const bool dense = e1 - e0 <= 3;
  for (int e = e0; e <= e1; ++e) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (!dense && m != 1.0) continue;
      const double v = m * std::pow(10.0, e);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) out.push_back(v);
    }
  }
  return out;
}

std::string format_tick(double v) {
  if (v == 0) return "0";
  char buf[32];
  const double a = std::abs(v);
  if (a >= 1e5 || a < 1e-3) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.4g", v);
  }
  return buf;
}

std::string Axis::title() const {
  if (unit.empty()) return label;
  if (label.empty()) return "[" + unit + "]";
  return label + " [" + unit + "]";
}

// ---- line plots --------------------------------------------------------------------------------

Frame layout_line_plot(const LinePlot& plot, Size size) {
  const double top = plot.title.empty() ? 16 : 40;
  const double lw = legend_width(line_legend(plot));
  const double left = 78, right = lw > 0 ? lw + 24 : 22, bottom = 52;
  return make_frame(left, top, size.width - left - right, size.height - top - bottom, plot.x, x_range(plot),
                    plot.y, y_range(plot));
}

std::string render_line_plot(const LinePlot& plot, Size size) {
  Svg svg(size.width, size.height);
  draw_title(svg, plot.title);
  const Frame f = layout_line_plot(plot, size);
  draw_axes(svg, f, plot.x, plot.y);
  draw_series(svg, f, plot);
  draw_legend(svg, line_legend(plot), f.left + f.width + 14, f.top + 12);
  return svg.finish();
}

std::vector<Frame> layout_panel_plot(const PanelPlot& plot, Size size) {
  std::vector<Frame> frames;
  const std::size_t n = plot.panels.size();
  if (n == 0) return frames;
  double lw = 0;
  Range xr;
  for (const auto& p : plot.panels) {
    lw = std::max(lw, legend_width(line_legend(p)));
    const Range r = x_range(p);
    xr.add(r.lo);
    xr.add(r.hi);
  }
  std::vector<double> rel = plot.heights;
  rel.resize(n, 1.0);
  double rel_sum = 0;
  for (double& h : rel) rel_sum += (h = h > 0 ? h : 1.0);
  const double top0 = plot.title.empty() ? 14 : 40;
  const double left = 78, right = lw > 0 ? lw + 24 : 22;
  const double gap_shared = 26, gap_full = 58, bottom = 52;
  const double gap = plot.share_x ? gap_shared : gap_full;
  // Panel titles sit above their frame: reserve a line for each one.
  double title_space = 0;
  for (const auto& p : plot.panels) title_space += p.title.empty() ? 0 : 16;
  const double avail = size.height - top0 - bottom - gap * static_cast<double>(n - 1) - title_space;
  double top = top0;
  for (std::size_t i = 0; i < n; ++i) {
    const LinePlot& p = plot.panels[i];
    if (!p.title.empty()) top += 16;
    const double h = avail * rel[i] / rel_sum;
    Axis xa = p.x;
    if (plot.share_x) {
      xa = plot.panels.back().x;
      xa.min = xa.min ? xa.min : plot.panels.front().x.min;
    }
    frames.push_back(make_frame(left, top, size.width - left - right, h, xa, plot.share_x ? xr : x_range(p),
                                p.y, y_range(p)));
    top += h + gap;
  }
  return frames;
}

std::string render_panel_plot(const PanelPlot& plot, Size size) {
  Svg svg(size.width, size.height);
  draw_title(svg, plot.title);
  const auto frames = layout_panel_plot(plot, size);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const LinePlot& p = plot.panels[i];
    const bool bottom = i + 1 == frames.size();
    const Frame& f = frames[i];
    draw_axes(svg, f, plot.share_x ? plot.panels.back().x : p.x, p.y, !plot.share_x || bottom,
              !plot.share_x || bottom);
    if (!p.title.empty()) svg.text(f.left + 4, f.top - 6, p.title, kFont, "start", " font-weight=\"bold\"");
    draw_series(svg, f, p);
    draw_legend(svg, line_legend(p), f.left + f.width + 14, f.top + 12);
  }
  return svg.finish();
}

// ---- stacked area ------------------------------------------------------------------------------

Frame layout_area_plot(const AreaPlot& plot, Size size) {
  std::vector<LegendEntry> legend;
  for (const auto& n : plot.names) legend.push_back({n, "", false, true});
  const double top = (plot.title.empty() ? 16 : 40) + (plot.truth.empty() ? 0 : 26);
  const double left = 78, right = legend_width(legend) + 24, bottom = 52;
  Range xr;
  for (double v : plot.x_values) xr.add(v);
  Axis ya = plot.y;
  if (!ya.min) ya.min = 0.0;
  if (!ya.max) ya.max = 1.0;
  Axis xa = plot.x;
  if (!xa.min && !xr.empty()) xa.min = xr.lo;
  if (!xa.max && !xr.empty()) xa.max = xr.hi;
  return make_frame(left, top, size.width - left - right, size.height - top - bottom, xa, xr, ya,
                    Range{0, 1});
}

std::string render_area_plot(const AreaPlot& plot, Size size) {
  Svg svg(size.width, size.height);
  draw_title(svg, plot.title);
  const Frame f = layout_area_plot(plot, size);
  const std::size_t n = plot.x_values.size();
  std::vector<double> lower(n, 0.0);
  for (std::size_t k = 0; k < plot.layers.size(); ++k) {
    const auto& layer = plot.layers[k];
    std::vector<double> upper(lower);
    for (std::size_t i = 0; i < n && i < layer.size(); ++i) {
      if (finite(layer[i]) && layer[i] > 0) upper[i] += layer[i];
    }
    std::string pts;
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite(plot.x_values[i])) continue;
      pts += num(f.x(plot.x_values[i])) + ',' + num(f.y(std::min(upper[i], f.y.d1()))) + ' ';
    }
    for (std::size_t i = n; i-- > 0;) {
      if (!finite(plot.x_values[i])) continue;
      pts += num(f.x(plot.x_values[i])) + ',' + num(f.y(std::min(lower[i], f.y.d1()))) + ' ';
    }
    if (!pts.empty()) pts.pop_back();
    svg.raw("<polygon class=\"layer\" data-layer=\"" + std::to_string(k) + "\" fill=\"" +
            category_color(static_cast<int>(k)) + "\" fill-opacity=\"0.85\" stroke=\"none\" points=\"" + pts +
            "\"/>\n");
    lower = std::move(upper);
  }
  draw_axes(svg, f, plot.x,
            plot.y.title().empty() ? Axis{"activity weight λn/w", "", {}, {}, false} : plot.y);
  if (!plot.truth.empty() && n > 0) {
    // Colour strip of the true class above the plot, one rect per run of equal labels.
    const double y0 = f.top - 22, h = 14;
    svg.text(f.left - 7, y0 + 11, "true", kFont, "end");
    std::size_t start = 0;
    for (std::size_t i = 1; i <= n && i <= plot.truth.size(); ++i) {
      if (i == n || i == plot.truth.size() || plot.truth[i] != plot.truth[start]) {
        const double xa = f.x(plot.x_values[start]);
        const double xb = i < n ? f.x(plot.x_values[i]) : f.left + f.width;
        svg.rect(xa, y0, xb - xa, h, category_color(plot.truth[start]), " class=\"truth\"");
        start = i;
      }
    }
  }
  std::vector<LegendEntry> legend;
  for (std::size_t k = 0; k < plot.names.size(); ++k)
    legend.push_back({plot.names[k], category_color(static_cast<int>(k)), false, true});
  draw_legend(svg, legend, f.left + f.width + 14, f.top + 12);
  return svg.finish();
}

// ---- heat map ----------------------------------------------------------------------------------

std::vector<std::vector<double>> normalise_rows(const std::vector<std::vector<double>>& values) {
  auto out = values;
  for (auto& row : out) {
    double s = 0;
    for (double v : row) s += finite(v) ? v : 0;
    for (double& v : row) v = s > 0 && finite(v) ? v / s : 0;
  }
  return out;
}

std::string render_heat_map(const HeatMap& plot, Size size) {
  const auto vals = plot.normalise_rows ? normalise_rows(plot.values) : plot.values;
  const std::size_t rows = vals.size();
  std::size_t cols = plot.col_labels.size();
  for (const auto& r : vals) cols = std::max(cols, r.size());
  double vmax = 0;
  for (const auto& r : vals)
    for (double v : r) vmax = finite(v) ? std::max(vmax, v) : vmax;
  if (plot.normalise_rows) vmax = 1.0;
  double rl = 0, cl = 0;
  for (const auto& s : plot.row_labels) rl = std::max(rl, text_width(s, kFont));
  for (const auto& s : plot.col_labels) cl = std::max(cl, text_width(s, kFont));
  const double top = plot.title.empty() ? 16 : 44;
  const double left = rl + 44, right = 20, bottom = cl * 0.72 + 52;
  Svg svg(size.width, size.height);
  draw_title(svg, plot.title);
  const double cw = (size.width - left - right) / static_cast<double>(std::max<std::size_t>(1, cols));
  const double ch = (size.height - top - bottom) / static_cast<double>(std::max<std::size_t>(1, rows));
  const double font = std::clamp(std::min(cw, ch) * 0.3, 8.0, 13.0);
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const double v = c < vals[r].size() ? vals[r][c] : std::numeric_limits<double>::quiet_NaN();
      const double t = vmax > 0 && finite(v) ? v / vmax : 0;
      const double x = left + cw * static_cast<double>(c), y = top + ch * static_cast<double>(r);
      svg.rect(x, y, cw, ch, lerp_color(t), " stroke=\"#ffffff\" stroke-width=\"1\" class=\"cell\"");
      if (!finite(v)) continue;
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.*f", plot.decimals, plot.percent ? 100 * v : v);
      svg.text(x + cw / 2, y + ch / 2 + font * 0.35, buf, font, "middle",
               std::string(" fill=\"") + (t > 0.5 ? "#ffffff" : "#222222") + "\"" +
                   (r == c ? " font-weight=\"bold\"" : ""));
    }
  }
  for (std::size_t r = 0; r < rows && r < plot.row_labels.size(); ++r) {
    svg.text(left - 6, top + ch * (static_cast<double>(r) + 0.5) + 4, plot.row_labels[r], kFont, "end");
  }
  const double ly = top + ch * static_cast<double>(rows) + 12;
  for (std::size_t c = 0; c < cols && c < plot.col_labels.size(); ++c) {
    const double lx = left + cw * (static_cast<double>(c) + 0.5);
    svg.text(lx, ly, plot.col_labels[c], kFont, "end",
             " transform=\"rotate(-40 " + num(lx) + ' ' + num(ly) + ")\"");
  }
  if (!plot.col_title.empty()) {
    svg.text(left + cw * static_cast<double>(cols) / 2, size.height - 12, plot.col_title, kAxisFont,
             "middle");
  }
  if (!plot.row_title.empty()) {
    const double cx = 16, cy = top + ch * static_cast<double>(rows) / 2;
    svg.text(cx, cy, plot.row_title, kAxisFont, "middle",
             " transform=\"rotate(-90 " + num(cx) + ' ' + num(cy) + ")\"");
  }
  if (plot.normalise_rows) {
    svg.text(size.width - right, top - 6, plot.percent ? "row-normalised, %" : "row-normalised", kFont - 1,
             "end", " fill=\"#555555\"");
  }
  return svg.finish();
}

// ---- bars --------------------------------------------------------------------------------------

namespace {
std::vector<LegendEntry> bar_legend(const BarPlot& plot) {
  std::vector<LegendEntry> out;
  for (std::size_t g = 0; g < plot.groups.size(); ++g) {
    if (!plot.groups[g].name.empty())
      out.push_back({plot.groups[g].name, color_of(plot.groups[g].color, g), false, true});
  }
  bool any_marker = false;
  for (const auto& m : plot.markers)
    for (double v : m) any_marker = any_marker || finite(v);
  if (any_marker) out.push_back({"◆ " + plot.marker_label, "none", false, false});
  return out;
}

double category_label_height(const BarPlot& plot, double slot) {
  double w = 0;
  for (const auto& c : plot.categories) w = std::max(w, text_width(c, kFont));
  return w > slot * 0.95 ? w * 0.6 + 16 : 18;
}
}  // namespace

Frame layout_bar_plot(const BarPlot& plot, Size size) {
  const double top = plot.title.empty() ? 16 : 40;
  const double left = 78, right = legend_width(bar_legend(plot)) + 24;
  const double width = size.width - left - right;
  const double slot = width / static_cast<double>(std::max<std::size_t>(1, plot.categories.size()));
  const double bottom = category_label_height(plot, slot) + (plot.x_title.empty() ? 14 : 36);
  Range yr;
  yr.add(0);
  for (const auto& g : plot.groups) {
    for (std::size_t i = 0; i < g.values.size(); ++i) {
      const double e = i < g.errors.size() && finite(g.errors[i]) ? g.errors[i] : 0;
      yr.add(g.values[i] + e);
      yr.add(g.values[i] - e);
    }
  }
  for (const auto& m : plot.markers)
    for (double v : m) yr.add(v);
  for (const auto& l : plot.ref_lines) yr.add(l.y);
  Axis xa;
  xa.min = 0.0;
  xa.max = static_cast<double>(std::max<std::size_t>(1, plot.categories.size()));
  return make_frame(left, top, width, size.height - top - bottom, xa, Range{0, 1}, plot.y, yr);
}

std::string render_bar_plot(const BarPlot& plot, Size size) {
  Svg svg(size.width, size.height);
  draw_title(svg, plot.title);
  const Frame f = layout_bar_plot(plot, size);
  // y grid and labels only (categories are not a numeric axis)
  svg.rect(f.left, f.top, f.width, f.height, "none", " stroke=\"#333333\" stroke-width=\"1\"");
  for (double t : ticks_for(f.y, plot.y)) {
    const double py = f.y(t);
    svg.line(f.left, py, f.left + f.width, py, "#e3e3e3", 1);
    svg.text(f.left - 7, py + 4, format_tick(t), kFont, "end");
  }
  if (!plot.y.title().empty()) {
    const double cx = f.left - 52, cy = f.top + f.height / 2;
    svg.text(cx, cy, plot.y.title(), kAxisFont, "middle",
             " transform=\"rotate(-90 " + num(cx) + ' ' + num(cy) + ")\"");
  }
  const std::size_t nc = plot.categories.size(), ng = std::max<std::size_t>(1, plot.groups.size());
  const double slot = f.width / static_cast<double>(std::max<std::size_t>(1, nc));
  const double bw = slot * 0.8 / static_cast<double>(ng);
  const double zero = f.y(std::max(0.0, f.y.d0()));
  for (std::size_t g = 0; g < plot.groups.size(); ++g) {
    const BarGroup& grp = plot.groups[g];
    const std::string color = color_of(grp.color, g);
    for (std::size_t c = 0; c < nc && c < grp.values.size(); ++c) {
      const double v = grp.values[c];
      if (!finite(v)) continue;
      const double x = f.left + slot * static_cast<double>(c) + slot * 0.1 + bw * static_cast<double>(g);
      const double py = f.y(v);
      svg.rect(x, std::min(py, zero), bw * 0.92, std::abs(zero - py), color, " class=\"bar\"");
      const double cx = x + bw * 0.46;
      if (c < grp.errors.size() && finite(grp.errors[c]) && grp.errors[c] > 0) {
        const double lo = f.y(std::max(v - grp.errors[c], f.y.d0())), hi = f.y(v + grp.errors[c]);
        svg.line(cx, lo, cx, hi, "#222222", 1.1);
        svg.line(cx - bw * 0.2, hi, cx + bw * 0.2, hi, "#222222", 1.1);
        svg.line(cx - bw * 0.2, lo, cx + bw * 0.2, lo, "#222222", 1.1);
      }
      if (g < plot.markers.size() && c < plot.markers[g].size() && finite(plot.markers[g][c])) {
        const double my = f.y(plot.markers[g][c]);
        svg.raw("<path class=\"marker\" d=\"M" + num(cx) + ',' + num(my - 5) + " L" + num(cx + 5) + ',' +
                num(my) + " L" + num(cx) + ',' + num(my + 5) + " L" + num(cx - 5) + ',' + num(my) +
                " Z\" fill=\"#000000\" stroke=\"#ffffff\" stroke-width=\"0.8\"/>\n");
      }
    }
  }
  for (const auto& l : plot.ref_lines) {
    const double py = f.y(l.y);
    svg.line(f.left, py, f.left + f.width, py, l.color, 1.2, " stroke-dasharray=\"4,3\"");
    if (!l.label.empty())
      svg.text(f.left + f.width - 4, py - 4, l.label, kFont - 1, "end", " fill=\"" + l.color + "\"");
  }
  const bool rotate = category_label_height(plot, slot) > 18;
  for (std::size_t c = 0; c < nc; ++c) {
    const double lx = f.left + slot * (static_cast<double>(c) + 0.5), ly = f.top + f.height + 16;
    if (rotate) {
      svg.text(lx, ly, plot.categories[c], kFont, "end",
               " transform=\"rotate(-35 " + num(lx) + ' ' + num(ly) + ")\"");
    } else {
      svg.text(lx, ly, plot.categories[c], kFont, "middle");
    }
  }
  if (!plot.x_title.empty())
    svg.text(f.left + f.width / 2, size.height - 10, plot.x_title, kAxisFont, "middle");
  draw_legend(svg, bar_legend(plot), f.left + f.width + 14, f.top + 12);
  return svg.finish();
}

}  // namespace imupose::report
