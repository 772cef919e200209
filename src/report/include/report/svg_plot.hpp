// Self-contained SVG plots for poseeval's reports (no external tools, no scripts, no fonts to fetch).
//
// Each plot is a plain struct describing what to draw (data, axis labels with units, legend names) and a
// render_*() function returning a complete, standalone SVG document. Layout is computed by the
// layout_*() helpers, which the renderers use too, so tests can check that a data value lands at the
// expected pixel. All text is XML-escaped. Values that are NaN/Inf are not drawn (a line series is broken
// there) rather than producing invalid coordinates.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace imupose::report {

/// Escapes &, <, >, " and ' for use in SVG text and attribute values.
std::string xml_escape(const std::string& text);

/// A colour-blind-safe categorical palette (Okabe-Ito, then Tableau extras); index wraps around.
std::string palette_color(std::size_t index);

/// Affine map from a data interval to a pixel interval (optionally log10 in the data).
class Scale {
 public:
  Scale() = default;
  Scale(double d0, double d1, double p0, double p1, bool log = false);
  double operator()(double v) const;
  double d0() const { return d0_; }
  double d1() const { return d1_; }
  bool log() const { return log_; }

 private:
  double d0_ = 0, d1_ = 1, p0_ = 0, p1_ = 1;
  bool log_ = false;
};

/// "Nice" tick positions (1, 2, 2.5, 5 × 10^k steps) covering [lo, hi] with about `target` ticks.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
/// Decade (and 2, 5 ×) ticks for a log axis over [lo, hi] (lo > 0).
std::vector<double> log_ticks(double lo, double hi);
/// Compact tick label (no trailing zeros; at most 4 significant digits).
std::string format_tick(double v);

struct Axis {
  Axis() = default;
  Axis(std::string axis_label, std::string axis_unit = "", std::optional<double> range_min = {},
       std::optional<double> range_max = {}, bool log_scale = false)
      : label(std::move(axis_label)),
        unit(std::move(axis_unit)),
        min(range_min),
        max(range_max),
        log(log_scale) {}
  std::string label;               ///< e.g. "error"
  std::string unit;                ///< e.g. "°" or "s"; rendered as "label [unit]"
  std::optional<double> min, max;  ///< fixed range; otherwise from the data (with nice rounding)
  bool log = false;                ///< log10 scale (data must be > 0)
  std::vector<double> ticks;       ///< explicit tick positions (empty: automatic)
  std::string title() const;       ///< "label [unit]" or "label"
};

struct Size {
  double width = 720;
  double height = 400;
};

/// Pixel rectangle of a plot area plus the data→pixel scales used for it.
struct Frame {
  double left = 0, top = 0, width = 0, height = 0;
  Scale x, y;
};

// ---- line plots --------------------------------------------------------------------------------

struct Series {
  std::string name;          ///< legend entry (empty: no legend entry)
  std::vector<double> x, y;  ///< same length; NaN breaks the line
  std::string color;         ///< empty: palette colour by series index
  bool dashed = false;
  bool markers = false;  ///< draw a dot at each point
  double width = 1.6;
  std::vector<double> y_err;  ///< optional ± error bars (same length as y)
};

/// A horizontal reference line with a label (e.g. the paper's value, a baseline).
struct RefLine {
  double y = 0;
  std::string label;
  std::string color = "#555555";
};

struct LinePlot {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  std::vector<RefLine> ref_lines;
  bool legend = true;
};

Frame layout_line_plot(const LinePlot& plot, Size size);
std::string render_line_plot(const LinePlot& plot, Size size = {});

/// Several line plots stacked vertically in one SVG (e.g. the paper's Fig. 4: joint-angle traces on
/// top, the error below; or error and training time over training size). With share_x the x range is
/// the union of all panels and only the bottom panel shows the x-axis title.
struct PanelPlot {
  std::string title;
  std::vector<LinePlot> panels;
  std::vector<double> heights;  ///< relative panel heights (default: equal)
  bool share_x = true;
};
std::vector<Frame> layout_panel_plot(const PanelPlot& plot, Size size);
std::string render_panel_plot(const PanelPlot& plot, Size size = {720, 560});

// ---- stacked area (activity weights over time, Fig. 5) -----------------------------------------

struct AreaPlot {
  std::string title;
  Axis x;                                   ///< e.g. time [s]
  Axis y;                                   ///< default 0..1 "window weight"
  std::vector<double> x_values;             ///< one per sample
  std::vector<std::string> names;           ///< one per layer (activity)
  std::vector<std::vector<double>> layers;  ///< layers[k][i]: weight of layer k at sample i (≥ 0)
  /// Optional: true class index per sample; drawn as a colour strip above the plot ("true activity").
  std::vector<int> truth;
};
Frame layout_area_plot(const AreaPlot& plot, Size size);
std::string render_area_plot(const AreaPlot& plot, Size size = {900, 420});

// ---- heat map (confusion matrix, Fig. 3c) -----------------------------------------------------

struct HeatMap {
  std::string title;
  std::string row_title = "true activity";
  std::string col_title = "predicted activity";
  std::vector<std::string> row_labels, col_labels;
  std::vector<std::vector<double>> values;  ///< values[r][c]
  bool normalise_rows = true;               ///< show each row as fractions of its sum
  bool percent = true;                      ///< cell text as percent (else the value)
  int decimals = 1;
};
/// Row-normalised copy of `values` (a row summing to 0 stays all zero).
std::vector<std::vector<double>> normalise_rows(const std::vector<std::vector<double>>& values);
std::string render_heat_map(const HeatMap& plot, Size size = {640, 560});

// ---- grouped bars with error bars (error per activity/actor/chain, Fig. 3a / 6a) ---------------

struct BarGroup {
  std::string name;            ///< legend entry (e.g. actor, method, sensor count)
  std::vector<double> values;  ///< one per category (NaN: no bar)
  std::vector<double> errors;  ///< ± (e.g. s.d.); empty: none
  std::string color;           ///< empty: palette
};

struct BarPlot {
  std::string title;
  Axis y;
  std::string x_title;
  std::vector<std::string> categories;
  std::vector<BarGroup> groups;
  std::vector<RefLine> ref_lines;
  /// Optional reference marker per group and category (e.g. the paper's number): drawn as a black
  /// diamond over the bar; NaN = none. markers[g][c].
  std::vector<std::vector<double>> markers;
  std::string marker_label = "paper";
};
Frame layout_bar_plot(const BarPlot& plot, Size size);
std::string render_bar_plot(const BarPlot& plot, Size size = {760, 420});

}  // namespace imupose::report
