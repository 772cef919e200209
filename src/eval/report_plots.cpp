// The SVG plots of the report, from the typed study result.
#include <algorithm>
#include <cstdio>

#include "report/svg_plot.hpp"
#include "report_sections.hpp"

namespace imupose::eval::report_sections {

namespace rp = imupose::report;

std::string plot_calibration(const CalibrationResult& c) {
  if (c.variants.empty()) return {};
  rp::LinePlot p;
  p.title = "Predictive uncertainty on held-out takes: observed vs nominal coverage (window blend)";
  p.x = rp::Axis("nominal coverage of ±q·σ", "%", 0.0, 100.0);
  p.y = rp::Axis("observed: joint values within ±q·σ", "%", 0.0, 100.0);
  rp::Series diagonal{"calibrated", {0.0, 100.0}, {0.0, 100.0}, "#999999", true, false, 1.0, {}};
  p.series.push_back(diagonal);
  for (const CalibrationVariant& v : c.variants) {
    rp::Series s{v.name + (v.name == c.chosen ? " (published)" : ""),
                 {},
                 {},
                 "",
                 false,
                 true,
                 v.name == c.chosen ? 2.4 : 1.4,
                 {}};
    for (std::size_t k = 0; k < v.nominal.size() && k < v.observed.size(); ++k) {
      s.x.push_back(100.0 * v.nominal[k]);
      s.y.push_back(100.0 * v.observed[k]);
    }
    p.series.push_back(s);
  }
  return rp::render_line_plot(p, {760, 560});
}

std::string plot_known_activity(const KnownActivityResult& k) {
  rp::BarPlot b;
  b.title = "Known activity: GP error per activity and actor (mean ± s.d. over frames)";
  b.y = rp::Axis("error (Eq. 8)", "°", 0.0);
  b.categories = k.activities;
  const auto cell = [](const std::map<std::string, CellSummary>& m, const std::string& key) {
    const auto it = m.find(key);
    return it != m.end() ? it->second : CellSummary{};
  };
  for (const auto& a : k.actors) {
    rp::BarGroup g;
    g.name = a;
    const auto cells = k.cells.find(a);
    for (const auto& act : b.categories) {
      const CellSummary c = cells != k.cells.end() ? cell(cells->second, act) : CellSummary{};
      g.values.push_back(c.gp ? c.gp->mean : kNan);
      g.errors.push_back(c.gp ? c.gp->sd : kNan);
    }
    b.groups.push_back(g);
  }
  rp::BarGroup mp;
  mp.name = "mean pose (all actors)";
  mp.color = "#bbbbbb";
  for (const auto& act : b.categories) {
    const CellSummary c = cell(k.per_activity, act);
    mp.values.push_back(c.mean_pose ? c.mean_pose->mean : kNan);
  }
  b.groups.push_back(mp);
  b.ref_lines.push_back({kRefKnownMean, "reference run mean 1.7°", "#aa0000"});
  return rp::render_bar_plot(b, {980, 460});
}

std::string plot_confusion(const ClassificationResult& c) {
  rp::HeatMap h;
  h.title = "Per-frame SVM confusion (all actors, held-out takes)";
  h.row_labels = h.col_labels = c.activities;
  h.values = c.frame_svm.counts;
  return rp::render_heat_map(h, {760, 660});
}

std::string plot_window_weights(const CombinedResult& c, const std::vector<std::string>& activities) {
  if (c.traces.empty()) return {};
  const SequenceTrace& t = c.traces.front();
  rp::AreaPlot ap;
  ap.title = "Combined sequence (" + t.actor + ", held-out takes 1): 15-frame window weights";
  ap.x = rp::Axis("time", "s");
  ap.y = rp::Axis("window weight λn/w");
  ap.names = activities;
  ap.truth = t.truth;
  ap.layers.assign(activities.size(), {});
  for (std::size_t i = 0; i < t.truth.size(); ++i) {
    ap.x_values.push_back(static_cast<double>(i) / t.frame_rate);
    for (std::size_t a = 0; a < activities.size(); ++a)
      ap.layers[a].push_back(t.window_weights(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(a)));
  }
  return rp::render_area_plot(ap, {1100, 440});
}

namespace {

rp::Series time_series(rp::Series s, const Eigen::VectorXd& v, double rate) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    s.x.push_back(static_cast<double>(i) / rate);
    s.y.push_back(v(i));
  }
  return s;
}

}  // namespace

std::string plot_window_error(const CombinedResult& c) {
  if (c.traces.empty()) return {};
  const SequenceTrace& t = c.traces.front();
  rp::LinePlot e;
  e.title = "Combined sequence: pose error with window weights vs the true activity's GP";
  e.x = rp::Axis("time", "s");
  e.y = rp::Axis("error (Eq. 8)", "°", 0.0);
  e.series = {
      time_series({"window (Eq. 7)", {}, {}, "#0072B2", false, false, 1.4, {}}, t.error_window, t.frame_rate),
      time_series({"true activity (oracle)", {}, {}, "#D55E00", true, false, 1.2, {}}, t.error_oracle,
                  t.frame_rate)};
  return rp::render_line_plot(e, {1100, 320});
}

std::string plot_traces(const CombinedResult& c) {
  if (c.traces.empty()) return {};
  const SequenceTrace& t = c.traces.front();
  rp::PanelPlot pp;
  pp.title = "Fig. 4: joint angles of held-out take " + t.take + ", GP vs ground truth";
  for (std::size_t q = 0; q < t.dof_names.size(); ++q) {
    const auto col = static_cast<Eigen::Index>(q);
    rp::LinePlot p;
    p.title = t.dof_names[q];
    p.x = rp::Axis("time", "s");
    p.y = rp::Axis("angle", "°");
    p.series = {time_series({"ground truth", {}, {}, "#000000", false, false, 1.6, {}},
                            t.dof_truth_deg.col(col), t.frame_rate),
                time_series({"GP mean (Eq. 6)", {}, {}, "#D55E00", true, false, 1.6, {}},
                            t.dof_pred_deg.col(col), t.frame_rate)};
    pp.panels.push_back(p);
  }
  rp::LinePlot e;
  e.title = "error over all dofs";
  e.x = rp::Axis("time", "s");
  e.y = rp::Axis("error (Eq. 8)", "°", 0.0);
  e.series = {time_series({"error", {}, {}, "#333333", false, false, 1.4, {}}, t.take_error, t.frame_rate)};
  if (!t.snapshot_frames.empty()) {
    rp::Series marks{"skeleton snapshots (skeletons.svg)", {}, {}, "#0072B2", false, true, 0.0, {}};
    for (int f : t.snapshot_frames) {
      marks.x.push_back(f / t.frame_rate);
      marks.y.push_back(t.take_error(f));
    }
    e.series.push_back(marks);
  }
  pp.panels.push_back(e);
  pp.heights.assign(pp.panels.size(), 1.0);
  return rp::render_panel_plot(pp, {860, 200.0 * static_cast<double>(pp.panels.size()) + 80});
}

std::string plot_skeletons(const CombinedResult& c) {
  if (c.traces.empty() || c.traces.front().snapshot_frames.empty()) return {};
  const SequenceTrace& t = c.traces.front();
  // One series per skeleton: every bone as a (parent, child) segment, NaN between bones.
  const auto bones = [&t](const Eigen::MatrixXd& p, int horizontal, const char* name, const char* color) {
    rp::Series s{name, {}, {}, color, false, false, 1.8, {}};
    for (std::size_t j = 0; j < t.segment_parent.size(); ++j) {
      const int parent = t.segment_parent[j];
      if (parent < 0) continue;
      for (const Eigen::Index r : {static_cast<Eigen::Index>(parent), static_cast<Eigen::Index>(j)}) {
        s.x.push_back(p(r, horizontal));
        s.y.push_back(p(r, 2));
      }
      s.x.push_back(kNan);
      s.y.push_back(kNan);
    }
    return s;
  };
  rp::PanelPlot pp;
  pp.title = "Fig. 4 skeletons, take " + t.take;
  pp.share_x = false;
  // One scale for every view, from the data (the root is at the origin, but it may be a floor-level
  // root below the pelvis, as in Bandai's skeleton), so that bones keep their proportions.
  double lo = 0.0;
  double hi = 0.0;
  double wide = 0.0;
  for (const auto* set : {&t.snapshot_truth, &t.snapshot_pred}) {
    for (const Eigen::MatrixXd& m : *set) {
      lo = std::min(lo, m.col(2).minCoeff());
      hi = std::max(hi, m.col(2).maxCoeff());
      wide = std::max(wide, m.leftCols(2).cwiseAbs().maxCoeff());
    }
  }
  const double half = std::max(0.5 * (hi - lo), wide) + 0.1;
  const double mid = 0.5 * (hi + lo);
  for (std::size_t k = 0; k < t.snapshot_frames.size(); ++k) {
    // World X = the body's left in the reference pose (front view), world Y = its back (side view).
    for (int view = 0; view < 2; ++view) {
      rp::LinePlot p;
      char when[48];
      std::snprintf(when, sizeof when, "t = %.2f s, %s", t.snapshot_frames[k] / t.frame_rate,
                    view == 0 ? "front" : "side");
      p.title = when;
      p.x = rp::Axis(view == 0 ? "x (left)" : "y (back)", "m", -half, half);
      p.y = rp::Axis("z (up)", "m", mid - half, mid + half);
      p.series = {bones(t.snapshot_truth[k], view, "ground truth", "#0072B2"),
                  bones(t.snapshot_pred[k], view, "estimate", "#D62728")};
      p.legend = k == 0 && view == 0;
      pp.panels.push_back(p);
    }
  }
  pp.heights.assign(pp.panels.size(), 1.0);
  return rp::render_panel_plot(pp, {520, 330.0 * static_cast<double>(pp.panels.size()) + 80});
}

std::string plot_sensors(const std::vector<SensorCountRow>& rows) {
  rp::BarPlot b;
  b.title = "Walking: GP error vs number of sensors (leave-one-take-out)";
  b.y = rp::Axis("error (Eq. 8)", "°", 0.0);
  std::vector<std::string> layouts;
  for (const auto& r : rows) {
    const std::string cat = r.dataset + " " + r.actor;
    if (std::find(b.categories.begin(), b.categories.end(), cat) == b.categories.end())
      b.categories.push_back(cat);
    if (std::find(layouts.begin(), layouts.end(), r.sensors) == layouts.end()) layouts.push_back(r.sensors);
  }
  for (const auto& l : layouts) {
    rp::BarGroup g;
    g.name = l + " sensors";
    g.values.assign(b.categories.size(), kNan);
    g.errors.assign(b.categories.size(), kNan);
    for (const auto& r : rows) {
      if (r.sensors != l) continue;
      const auto it = std::find(b.categories.begin(), b.categories.end(), r.dataset + " " + r.actor);
      const auto ci = static_cast<std::size_t>(it - b.categories.begin());
      g.values[ci] = r.errors.gp ? r.errors.gp->mean : kNan;
      g.errors[ci] = r.errors.gp ? r.errors.gp->sd : kNan;
    }
    b.groups.push_back(g);
  }
  return rp::render_bar_plot(b, {900, 440});
}

std::string plot_training_size(const std::vector<TrainingSizeRow>& rows) {
  rp::PanelPlot pp;
  pp.title = "Walking: GP error and training time vs training frames";
  rp::LinePlot e, t;
  e.x = t.x = rp::Axis("training frames", "", {}, {}, true);
  e.x.ticks = t.x.ticks = {25, 50, 100, 200, 400, 800};
  e.y = rp::Axis("error (Eq. 8)", "°", 0.0);
  t.y = rp::Axis("GP training time", "s", {}, {}, true);
  std::vector<std::string> who;
  for (const auto& r : rows) {
    const std::string k = r.dataset + " " + r.actor;
    if (std::find(who.begin(), who.end(), k) == who.end()) who.push_back(k);
  }
  for (const auto& w : who) {
    rp::Series se{w, {}, {}, "", false, true, 1.6, {}};
    rp::Series st{w, {}, {}, "", false, true, 1.6, {}};
    for (const auto& r : rows) {
      if (r.dataset + " " + r.actor != w) continue;
      se.x.push_back(r.train_frames);
      se.y.push_back(r.gp.mean);
      se.y_err.push_back(r.gp.sd);
      st.x.push_back(r.train_frames);
      st.y.push_back(r.gp_fit_seconds);
    }
    e.series.push_back(se);
    t.series.push_back(st);
  }
  pp.panels = {e, t};
  return rp::render_panel_plot(pp, {760, 600});
}

}  // namespace imupose::eval::report_sections
