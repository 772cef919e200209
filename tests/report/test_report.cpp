// Tests of the SVG plots, markdown tables and the XML check used by poseeval's reports.
#include "io/atomic_file.hpp"
#include "report/markdown.hpp"
#include "report/svg_plot.hpp"
#include "report/xml_check.hpp"

#include "imupose/core/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace ir = imupose::report;

namespace {

// Optional: IMUPOSE_REPORT_SAMPLES=<dir> writes the rendered plots there for a visual check.
void maybe_save(const std::string& name, const std::string& svg) {
  if (const char* dir = std::getenv("IMUPOSE_REPORT_SAMPLES"))
    imupose::io::write_file_atomic(std::string(dir) + "/" + name, svg);
}

std::vector<std::pair<double, double>> polyline_points(const std::string& svg, int series) {
  const std::regex re("<polyline class=\"series\" data-series=\"" + std::to_string(series) +
                      "\"[^>]*points=\"([^\"]*)\"");
  std::vector<std::pair<double, double>> out;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
    std::istringstream in((*it)[1].str());
    std::string pair;
    while (in >> pair) {
      const auto comma = pair.find(',');
      out.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
    }
  }
  return out;
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

ir::LinePlot trace_plot() {
  ir::LinePlot p;
  p.title = "Left knee <flexion> & \"test\"";
  p.x = {"time", "s", {}, {}, false};
  p.y = {"angle", "°", {}, {}, false};
  ir::Series truth{"ground truth", {}, {}, "", false, false, 1.6, {}};
  ir::Series pred{"GP prediction", {}, {}, "", true, false, 1.6, {}};
  for (int i = 0; i <= 120; ++i) {
    const double t = i / 30.0;
    truth.x.push_back(t);
    truth.y.push_back(40 * std::sin(2 * t) + 20);
    pred.x.push_back(t);
    pred.y.push_back(40 * std::sin(2 * t - 0.1) + 21);
  }
  p.series = {truth, pred};
  return p;
}

}  // namespace

TEST(XmlEscape, EscapesMarkupCharacters) {
  EXPECT_EQ(ir::xml_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(ir::xml_escape("λ ± 1°"), "λ ± 1°");
  EXPECT_EQ(ir::xml_escape(std::string("x\x01y")), "xy");
}

TEST(XmlCheck, AcceptsWellFormedAndRejectsBroken) {
  EXPECT_TRUE(ir::check_xml("<?xml version=\"1.0\"?><a x=\"1\"><b/><c>t &amp; u</c></a>").ok);
  EXPECT_FALSE(ir::check_xml("<a><b></a></b>").ok);
  EXPECT_FALSE(ir::check_xml("<a><b></b>").ok);
  EXPECT_FALSE(ir::check_xml("<a x=1></a>").ok);
  EXPECT_FALSE(ir::check_xml("<a>x < y</a>").ok);
  EXPECT_FALSE(ir::check_xml("<a>&foo;</a>").ok);
  EXPECT_FALSE(ir::check_xml("<a x=\"1\" x=\"2\"/>").ok);
  EXPECT_FALSE(ir::check_xml("<a/><b/>").ok);
  const auto r = ir::check_xml("<a><b></c></a>");
  EXPECT_NE(r.error.find("byte 6"), std::string::npos) << r.error;
}

TEST(Scale, LinearAndLogMapping) {
  const ir::Scale s(0, 10, 100, 200);
  EXPECT_DOUBLE_EQ(s(0), 100);
  EXPECT_DOUBLE_EQ(s(5), 150);
  EXPECT_DOUBLE_EQ(s(10), 200);
  const ir::Scale inv(0, 1, 300, 100);  // y axis: up is smaller pixel
  EXPECT_DOUBLE_EQ(inv(0.25), 250);
  const ir::Scale lg(10, 1000, 0, 200, true);
  EXPECT_NEAR(lg(100), 100, 1e-12);
}

TEST(Ticks, NiceSteps) {
  EXPECT_EQ(ir::nice_ticks(0, 10, 6), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  const auto t = ir::nice_ticks(-0.3, 0.7, 6);
  ASSERT_FALSE(t.empty());
  for (double v : t) {
    EXPECT_GE(v, -0.3 - 1e-12);
    EXPECT_LE(v, 0.7 + 1e-12);
  }
  EXPECT_EQ(ir::log_ticks(20, 1000), (std::vector<double>{20, 50, 100, 200, 500, 1000}));
  EXPECT_EQ(ir::format_tick(0.5), "0.5");
  EXPECT_EQ(ir::format_tick(800), "800");
}

TEST(LinePlot, WellFormedEscapedAndMapsValues) {
  const auto plot = trace_plot();
  const std::string svg = ir::render_line_plot(plot);
  maybe_save("line.svg", svg);
  const auto chk = ir::check_xml(svg);
  ASSERT_TRUE(chk.ok) << chk.error;
  EXPECT_EQ(chk.root, "svg");
  EXPECT_NE(svg.find("Left knee &lt;flexion&gt; &amp; &quot;test&quot;"), std::string::npos);
  EXPECT_NE(svg.find("angle [°]"), std::string::npos);
  EXPECT_NE(svg.find("GP prediction"), std::string::npos);
  const ir::Frame f = ir::layout_line_plot(plot, {});
  const auto pts = polyline_points(svg, 0);
  ASSERT_EQ(pts.size(), plot.series[0].x.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_NEAR(pts[i].first, f.x(plot.series[0].x[i]), 0.006);
    EXPECT_NEAR(pts[i].second, f.y(plot.series[0].y[i]), 0.006);
    // inside the plot rectangle: the automatic domain covers the data
    EXPECT_GE(pts[i].first, f.left - 1e-9);
    EXPECT_LE(pts[i].first, f.left + f.width + 1e-9);
    EXPECT_GE(pts[i].second, f.top - 1e-9);
    EXPECT_LE(pts[i].second, f.top + f.height + 1e-9);
  }
  // larger angle → higher on the page (smaller pixel y)
  EXPECT_LT(f.y(50), f.y(0));
}

TEST(LinePlot, FixedRangeAndNanBreaksLine) {
  ir::LinePlot p;
  p.x = {"x", "", 0.0, 4.0, false};
  p.y = {"y", "", 0.0, 10.0, false};
  p.series.push_back({"s", {0, 1, 2, 3, 4}, {0, 5, std::nan(""), 5, 10}, "#ff0000", false, true, 1, {}});
  const ir::Size size{400, 300};
  const std::string svg = ir::render_line_plot(p, size);
  ASSERT_TRUE(ir::check_xml(svg).ok);
  EXPECT_EQ(count(svg, "<polyline"), 2);
  const ir::Frame f = ir::layout_line_plot(p, size);
  EXPECT_DOUBLE_EQ(f.x(0), f.left);
  EXPECT_DOUBLE_EQ(f.x(4), f.left + f.width);
  EXPECT_DOUBLE_EQ(f.y(0), f.top + f.height);
  EXPECT_DOUBLE_EQ(f.y(10), f.top);
  const auto pts = polyline_points(svg, 0);
  ASSERT_EQ(pts.size(), 4u);
  EXPECT_NEAR(pts[3].first, f.left + f.width, 0.006);
  EXPECT_NEAR(pts[3].second, f.top, 0.006);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(PanelPlot, TracesWithErrorBelowShareX) {
  ir::PanelPlot pp;
  pp.title = "Fig. 4: predicted vs ground truth";
  pp.panels.push_back(trace_plot());
  ir::LinePlot err;
  err.y = {"error (Eq. 8)", "°", 0.0, {}, false};
  err.x = {"time", "s", {}, {}, false};
  ir::Series e{"error", {}, {}, "#333333", false, false, 1.2, {}};
  for (int i = 0; i <= 60; ++i) {
    e.x.push_back(i / 15.0);
    e.y.push_back(1.5 + std::cos(i / 5.0));
  }
  err.series.push_back(e);
  pp.panels.push_back(err);
  pp.heights = {2, 1};
  const std::string svg = ir::render_panel_plot(pp);
  maybe_save("panels.svg", svg);
  ASSERT_TRUE(ir::check_xml(svg).ok);
  const auto frames = ir::layout_panel_plot(pp, {720, 560});
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_NEAR(frames[0].height, 2 * frames[1].height, 1e-9);
  EXPECT_LT(frames[0].top + frames[0].height, frames[1].top);
  // shared x: same mapping in both panels
  EXPECT_DOUBLE_EQ(frames[0].x(2.0), frames[1].x(2.0));
  EXPECT_EQ(count(svg, "time [s]"), 1);
}

TEST(PanelPlot, LogXTrainingSize) {
  ir::PanelPlot pp;
  pp.title = "Training size";
  ir::LinePlot a, b;
  a.x = b.x = {"training frames", "", {}, {}, true};
  a.y = {"error", "°", 0.0, {}, false};
  b.y = {"training time", "s", {}, {}, true};
  const std::vector<double> m{25, 50, 100, 200, 400, 800};
  a.series.push_back(
      {"subject 7", m, {4, 3.2, 2.6, 2.3, 2.1, 2.05}, "", false, true, 1.6, {0.5, 0.4, 0.3, 0.2, 0.2, 0.2}});
  a.series.push_back({"subject 8", m, {4.5, 3.6, 3.0, 2.7, 2.6, 2.55}, "", false, true, 1.6, {}});
  b.series.push_back({"subject 7", m, {0.01, 0.02, 0.05, 0.15, 0.5, 2.0}, "", false, true, 1.6, {}});
  pp.panels = {a, b};
  const std::string svg = ir::render_panel_plot(pp);
  maybe_save("trainsize.svg", svg);
  ASSERT_TRUE(ir::check_xml(svg).ok);
  const auto frames = ir::layout_panel_plot(pp, {720, 560});
  EXPECT_NEAR(frames[0].x(100) - frames[0].x(50), frames[0].x(800) - frames[0].x(400), 1e-9);
}

TEST(AreaPlot, StackedLayersSumToOne) {
  ir::AreaPlot p;
  p.title = "Window weights (15 frames)";
  p.x = {"time", "s", {}, {}, false};
  p.names = {"walk", "run", "wave-right-hand"};
  p.layers.assign(3, {});
  for (int i = 0; i < 90; ++i) {
    p.x_values.push_back(i / 30.0);
    const int truth = i < 30 ? 0 : (i < 60 ? 1 : 2);
    p.truth.push_back(truth);
    const double lag = std::clamp((i % 30) / 15.0, 0.0, 1.0);
    for (int k = 0; k < 3; ++k) {
      double w = k == truth ? lag : (k == (truth + 2) % 3 ? 1 - lag : 0);
      if (i < 30) w = k == 0 ? 1 : 0;
      p.layers[static_cast<std::size_t>(k)].push_back(w);
    }
  }
  const ir::Size size{900, 420};
  const std::string svg = ir::render_area_plot(p, size);
  maybe_save("area.svg", svg);
  ASSERT_TRUE(ir::check_xml(svg).ok);
  EXPECT_EQ(count(svg, "<polygon class=\"layer\""), 3);
  EXPECT_EQ(count(svg, "class=\"truth\""), 3);
  const ir::Frame f = ir::layout_area_plot(p, size);
  // The top layer's upper boundary at sample 0 is at weight 1 (the plot's top edge).
  const std::regex re("data-layer=\"2\"[^>]*points=\"([-0-9.]+),([-0-9.]+)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, re));
  EXPECT_NEAR(std::stod(m[1]), f.left, 0.006);
  EXPECT_NEAR(std::stod(m[2]), f.top, 0.006);
}

TEST(HeatMap, RowNormalisedNumbersAndLabels) {
  ir::HeatMap h;
  h.title = "Confusion matrix";
  h.row_labels = h.col_labels = {"walk", "run", "wave <L>"};
  h.values = {{90, 10, 0}, {5, 95, 0}, {0, 0, 0}};
  const auto n = ir::normalise_rows(h.values);
  EXPECT_DOUBLE_EQ(n[0][0], 0.9);
  EXPECT_DOUBLE_EQ(n[1][0], 0.05);
  EXPECT_DOUBLE_EQ(n[2][2], 0.0);
  const std::string svg = ir::render_heat_map(h);
  maybe_save("heat.svg", svg);
  ASSERT_TRUE(ir::check_xml(svg).ok);
  EXPECT_EQ(count(svg, "class=\"cell\""), 9);
  EXPECT_NE(svg.find(">90.0</text>"), std::string::npos);
  EXPECT_NE(svg.find(">5.0</text>"), std::string::npos);
  EXPECT_NE(svg.find("wave &lt;L&gt;"), std::string::npos);
}

TEST(BarPlot, BarsErrorBarsAndMarkers) {
  ir::BarPlot b;
  b.title = "Known activity: error per activity";
  b.y = {"mean error (Eq. 8)", "°", {}, {}, false};
  b.categories = {"walk", "run", "wave-right-hand", "raise-up-both-hands"};
  b.groups.push_back({"normal", {1.2, 2.0, 1.0, 0.8}, {0.3, 0.5, 0.2, 0.1}, ""});
  b.groups.push_back({"active", {1.5, 2.5, std::nan(""), 0.9}, {0.4, 0.6, 0.3, 0.2}, ""});
  b.markers = {{1.7, 1.7, 1.7, 1.7}, {}};
  b.ref_lines.push_back({1.7, "reference mean 1.7°", "#aa0000"});
  const ir::Size size{760, 420};
  const std::string svg = ir::render_bar_plot(b, size);
  maybe_save("bars.svg", svg);
  ASSERT_TRUE(ir::check_xml(svg).ok);
  EXPECT_EQ(count(svg, "class=\"bar\""), 7);  // NaN bar skipped
  EXPECT_EQ(count(svg, "class=\"marker\""), 4);
  const ir::Frame f = ir::layout_bar_plot(b, size);
  // first bar: from zero up to 1.2
  const std::regex re(
      "<rect x=\"[-0-9.]+\" y=\"([-0-9.]+)\" width=\"[-0-9.]+\" height=\"([-0-9.]+)\" fill=\"[^\"]+\" "
      "class=\"bar\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, re));
  EXPECT_NEAR(std::stod(m[1]), f.y(1.2), 0.006);
  EXPECT_NEAR(std::stod(m[1]) + std::stod(m[2]), f.y(0), 0.011);
}

TEST(Markdown, TableEscapesAndAligns) {
  ir::MarkdownTable t({"activity", "error [°]"}, {ir::Align::kLeft, ir::Align::kRight});
  t.add_row({"walk|run", ir::fmt_mean_sd(1.234, 0.5, 2)});
  t.add_row({"a\nb"});
  EXPECT_THROW(t.add_row({"1", "2", "3"}), imupose::InvalidArgument);
  const std::string s = t.str();
  EXPECT_NE(s.find("walk\\|run"), std::string::npos);
  EXPECT_NE(s.find("1.23 ± 0.50"), std::string::npos);
  EXPECT_NE(s.find("a b"), std::string::npos);
  EXPECT_NE(s.find("-: |"), std::string::npos);  // right-aligned column marker
  // every line has the same number of unescaped pipes (3 for 2 columns)
  std::istringstream in(s);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    ++lines;
    int pipes = 0;
    for (std::size_t i = 0; i < line.size(); ++i) pipes += line[i] == '|' && (i == 0 || line[i - 1] != '\\');
    EXPECT_EQ(pipes, 3) << line;
  }
  EXPECT_EQ(lines, 4);
  EXPECT_EQ(ir::fmt(std::nan("")), "–");
  EXPECT_EQ(ir::fmt_percent(0.9412), "94.1%");
}
