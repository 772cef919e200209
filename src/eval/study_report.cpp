#include "eval/study_report.hpp"

#include "imupose/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "io/atomic_file.hpp"
#include "report/markdown.hpp"
#include "report/svg_plot.hpp"

namespace imupose::eval {

namespace {

using nlohmann::json;
namespace rp = imupose::report;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

double d(const json& j, const std::string& ptr) {
  const json::json_pointer p(ptr);
  if (!j.contains(p)) return kNan;
  const json& v = j.at(p);
  return v.is_number() ? v.get<double>() : kNan;
}

std::string ms(const json& j, const std::string& base) {
  return rp::fmt_mean_sd(d(j, base + "/mean"), d(j, base + "/sd"), 2);
}

std::vector<std::string> strings(const json& j) {
  std::vector<std::string> out;
  if (j.is_array())
    for (const auto& s : j) out.push_back(s.get<std::string>());
  return out;
}

// Reference numbers from the issue (a reference implementation of the paper's method on this data,
// scikit-learn GP + SVC, 1° white noise) and the paper's own (its different activities and data).
constexpr double kRefKnownMean = 1.7, kRefMeanPose = 5.4, kRefSvm = 0.94, kRefCombinedCorrect = 0.94,
                 kRefCombinedError = 1.8, kRefCombinedOracle = 1.6;

std::string known_section(const json& s) {
  std::ostringstream md;
  const json& k = s.at("known_activity");
  const auto acts = strings(k.at("activities"));
  const auto actors = strings(k.at("actors"));
  md << "## 3.2 Known activity (leave-one-take-out per actor × activity)\n\n"
     << "Error per frame = Eq. 8 (mean absolute joint-angle difference over the "
     << s.at("/dataset/dofs"_json_pointer).size()
     << " dofs, wrapped to ±180°), mean ± s.d. over the test frames. "
     << "GP = the activity's own GP (the true label is given). Baselines on the same folds and the same "
     << "training frames. Ratio = GP / mean pose.\n\n";
  std::vector<std::string> head{"activity"};
  for (const auto& a : actors) head.push_back(a + " GP [°]");
  head.insert(head.end(), {"all GP [°]", "mean pose [°]", "1-NN [°]", "ridge [°]", "GP / mean pose"});
  rp::MarkdownTable t(head, std::vector<rp::Align>(head.size(), rp::Align::kRight));
  for (const auto& act : acts) {
    std::vector<std::string> row{act};
    for (const auto& a : actors) row.push_back(ms(k, "/cells/" + a + "/" + act + "/gp"));
    const std::string p = "/per_activity/" + act;
    row.push_back(ms(k, p + "/gp"));
    row.push_back(ms(k, p + "/mean_pose"));
    row.push_back(ms(k, p + "/nn"));
    row.push_back(ms(k, p + "/ridge"));
    row.push_back(rp::fmt(d(k, p + "/gp_over_mean_pose"), 2));
    t.add_row(row);
  }
  {
    std::vector<std::string> row{"**all frames**"};
    for (const auto& a : actors) {
      (void)a;
      row.push_back("");
    }
    row.push_back(ms(k, "/overall/gp"));
    row.push_back(ms(k, "/overall/mean_pose"));
    row.push_back(ms(k, "/overall/nn"));
    row.push_back(ms(k, "/overall/ridge"));
    row.push_back(rp::fmt(d(k, "/overall/gp_over_mean_pose"), 2));
    t.add_row(row);
  }
  md << t.str() << "\n";
  rp::MarkdownTable c({"summary", "ours", "reference run (issue)", "paper"},
                      {rp::Align::kLeft, rp::Align::kRight, rp::Align::kRight, rp::Align::kRight});
  c.add_row({"GP, mean of the actor×activity means [°]", rp::fmt(d(k, "/mean_of_cells/gp/mean"), 2),
             rp::fmt(kRefKnownMean, 1) + " (0.7-2.7)", "4-7 (other activities)"});
  c.add_row({"mean pose, mean of cell means [°]", rp::fmt(d(k, "/mean_of_cells/mean_pose/mean"), 2),
             rp::fmt(kRefMeanPose, 1) + " (3-13)", "–"});
  c.add_row({"1-NN, mean of cell means [°]", rp::fmt(d(k, "/mean_of_cells/nn/mean"), 2), "–", "–"});
  c.add_row({"ridge, mean of cell means [°]", rp::fmt(d(k, "/mean_of_cells/ridge/mean"), 2), "–", "–"});
  c.add_row({"GP / mean pose (mean over cells)", rp::fmt(d(k, "/gp_over_mean_pose_mean"), 3), "≈ 0.31", "–"});
  c.add_row(
      {"cells where the GP beats all 3 baselines",
       std::to_string(k.value("cells_gp_best", 0)) + " / " + std::to_string(k.at("cells").value("count", 0)),
       "all", "–"});
  md << c.str() << "\n";
  // per chain
  const auto chains = strings(s.at("/dataset/chains"_json_pointer));
  std::vector<std::string> ch_head{"activity"};
  for (const auto& c2 : chains) ch_head.push_back(c2 + " [°]");
  rp::MarkdownTable ct(ch_head, std::vector<rp::Align>(ch_head.size(), rp::Align::kRight));
  for (const auto& act : acts) {
    std::vector<std::string> row{act};
    for (const auto& c2 : chains)
      row.push_back(rp::fmt(d(k, "/per_activity/" + act + "/gp_chains/" + c2 + "/mean"), 2));
    ct.add_row(row);
  }
  md << "Per-chain GP error (mean over frames):\n\n"
     << ct.str() << "\n![error per activity](known_activity.svg)\n\n";
  return md.str();
}

std::string classification_section(const json& s) {
  std::ostringstream md;
  const json& c = s.at("classification");
  const auto acts = strings(c.at("activities"));
  md << "## 3.3 Activity classification (per frame, one-vs-all SVM, held-out takes)\n\n"
     << "The SVM of each fold is trained on the training takes of all activities of that actor; (C, γ) by "
     << "grouped cross-validation inside the training fold.\n\n";
  rp::MarkdownTable t({"activity", "recall", "precision", "window recall", "HMM recall"},
                      std::vector<rp::Align>(5, rp::Align::kRight));
  for (const auto& a : acts)
    t.add_row({a, rp::fmt_percent(d(c, "/frame_svm/recall/" + a)),
               rp::fmt_percent(d(c, "/frame_svm/precision/" + a)),
               rp::fmt_percent(d(c, "/window/recall/" + a)), rp::fmt_percent(d(c, "/hmm/recall/" + a))});
  md << t.str() << "\n";
  md << "Frames correct: frame-wise SVM **" << rp::fmt_percent(d(c, "/frame_svm/accuracy"))
     << "** (reference run " << rp::fmt_percent(kRefSvm, 0) << "-97%), 15-frame window "
     << rp::fmt_percent(d(c, "/window/accuracy")) << ", HMM " << rp::fmt_percent(d(c, "/hmm/accuracy"))
     << ".\n\n";
  rp::MarkdownTable pa({"actor", "frame SVM correct", "SVM CV accuracy (training fold)", "SVM training [s]"},
                       std::vector<rp::Align>(4, rp::Align::kRight));
  for (auto it = c.at("per_actor").begin(); it != c.at("per_actor").end(); ++it)
    pa.add_row({it.key(), rp::fmt_percent(d(it.value(), "/frame_svm/accuracy")),
                rp::fmt_percent(d(it.value(), "/svm_cv_accuracy")),
                rp::fmt(d(it.value(), "/svm_train_seconds"), 2)});
  md << pa.str() << "\n![confusion matrix](confusion.svg)\n\n";
  return md.str();
}

std::string combined_section(const json& s) {
  std::ostringstream md;
  const json& c = s.at("combined");
  md << "## 3.4 Combined sequences (held-out takes of all activities back to back)\n\n"
     << "Per actor and fold, the held-out take of every activity is concatenated; the pose is the "
     << "weighted sum of the activity GPs (Eq. 7) with weights from the "
     << s.at("/options/window"_json_pointer)
     << "-frame histogram of the frame-wise SVM classes, from the HMM forward filter, or the frame's SVM "
     << "class alone; oracle = the true activity's GP.\n\n";
  rp::MarkdownTable t({"actor", "frames correct: SVM / window / HMM", "error window [°]", "error HMM [°]",
                       "error frame SVM [°]", "error oracle [°]", "window lag after a switch [frames]"},
                      std::vector<rp::Align>(7, rp::Align::kRight));
  for (auto it = c.at("per_actor").begin(); it != c.at("per_actor").end(); ++it) {
    const json& a = it.value();
    t.add_row({it.key(),
               rp::fmt_percent(d(a, "/frames_correct/frame_svm")) + " / " +
                   rp::fmt_percent(d(a, "/frames_correct/window")) + " / " +
                   rp::fmt_percent(d(a, "/frames_correct/hmm")),
               ms(a, "/error/window"), ms(a, "/error/hmm"), ms(a, "/error/frame_svm"), ms(a, "/error/oracle"),
               rp::fmt(d(a, "/window_lag_frames/mean"), 1)});
  }
  const json& o = c.at("overall");
  t.add_row({"**all**",
             rp::fmt_percent(d(o, "/frames_correct/frame_svm")) + " / " +
                 rp::fmt_percent(d(o, "/frames_correct/window")) + " / " +
                 rp::fmt_percent(d(o, "/frames_correct/hmm")),
             ms(o, "/error/window"), ms(o, "/error/hmm"), ms(o, "/error/frame_svm"), ms(o, "/error/oracle"),
             ""});
  md << t.str() << "\n";
  md << "Reference run (issue): " << rp::fmt_percent(kRefCombinedCorrect, 0)
     << " frames correct with the window, " << kRefCombinedError << "° error (" << kRefCombinedOracle
     << "° with the true activity).\n\n"
     << "![window weights](window_weights.svg)\n\n![Fig. 4 traces](traces.svg)\n\n";
  return md.str();
}

std::string sensors_section(const json& s) {
  std::ostringstream md;
  md << "## 3.5 Number of sensors (walking)\n\n"
     << "Layouts of the paper: 4 = both wrists + both shins; 3 = both wrists + left shin; 2 = left wrist + "
     << "right shin. Leave-one-take-out per person. Reference run (issue): CMU subjects 7 / 8: 2.1° / 2.6° "
        "with "
     << "4 sensors, about +0.4° with 2.\n\n";
  const auto chains = strings(s.at("/dataset/chains"_json_pointer));
  std::vector<std::string> head{"dataset",       "person",   "sensors",  "GP [°]",
                                "mean pose [°]", "1-NN [°]", "ridge [°]"};
  for (const auto& c : chains) head.push_back(c + " [°]");
  rp::MarkdownTable t(head, std::vector<rp::Align>(head.size(), rp::Align::kRight));
  for (const auto& r : s.at("sensors")) {
    std::vector<std::string> row{r.value("dataset", ""), r.value("actor", ""), r.value("sensors", ""),
                                 ms(r, "/gp"),           ms(r, "/mean_pose"),  ms(r, "/nn"),
                                 ms(r, "/ridge")};
    for (const auto& c : chains) row.push_back(rp::fmt(d(r, "/gp_chains/" + c + "/mean"), 2));
    t.add_row(row);
  }
  md << t.str() << "\n![error vs sensors](sensors.svg)\n\n";
  // Per held-out take of the per-person walking data (all sensors of the first layout): a leave-one-out
  // mean hides whether one unusual take (another walking style) or every take is hard.
  const std::string bench = s.at("/dataset/benchmark"_json_pointer).get<std::string>();
  rp::MarkdownTable pt({"dataset", "person", "held-out take", "frames", "GP [°]", "ridge [°]"},
                       std::vector<rp::Align>(6, rp::Align::kRight));
  std::string first_layout;
  for (const auto& r : s.at("sensors")) {
    if (first_layout.empty()) first_layout = r.value("sensors", "");
    if (r.value("dataset", "") == bench || r.value("sensors", "") != first_layout || !r.contains("per_take"))
      continue;
    for (const auto& k : r.at("per_take"))
      pt.add_row({r.value("dataset", ""), r.value("actor", ""), k.value("take", ""),
                  std::to_string(k.value("frames", 0)), rp::fmt(d(k, "/gp"), 2), rp::fmt(d(k, "/ridge"), 2)});
  }
  if (pt.rows() > 0) md << "Per held-out take (" << first_layout << " sensors):\n\n" << pt.str() << "\n";
  return md.str();
}

std::string training_size_section(const json& s) {
  std::ostringstream md;
  md << "## 3.5 Training size (walking)\n\nTraining frames are an even subsample of the training takes "
     << "(so a requested size above what the takes hold uses all of them). GP training time includes "
     << "the hyperparameter optimisation, one thread.\n\n";
  rp::MarkdownTable t({"dataset", "person", "requested", "used", "GP error [°]", "GP training [s]"},
                      std::vector<rp::Align>(6, rp::Align::kRight));
  for (const auto& r : s.at("training_size"))
    t.add_row({r.value("dataset", ""), r.value("actor", ""), std::to_string(r.value("requested_frames", 0)),
               rp::fmt(d(r, "/train_frames"), 0), ms(r, "/gp"), rp::fmt(d(r, "/gp_fit_seconds"), 3)});
  md << t.str() << "\n![training size](training_size.svg)\n\n";
  return md.str();
}

std::string chrono_section(const json& s) {
  std::ostringstream md;
  const json& c = s.at("chronological");
  md << "## Chronological split (train on the first " << c.value("train_takes", 0)
     << " takes, test on the later ones)\n\n";
  // Actors and activities in the dataset's order, or from the cells when the known-activity section
  // did not run (poseeval --sections).
  std::vector<std::string> actors, acts;
  if (s.contains("known_activity")) {
    acts = strings(s.at("/known_activity/activities"_json_pointer));
    actors = strings(s.at("/known_activity/actors"_json_pointer));
  } else {
    for (auto a = c.at("cells").begin(); a != c.at("cells").end(); ++a) {
      actors.push_back(a.key());
      for (auto t = a->begin(); t != a->end(); ++t)
        if (std::find(acts.begin(), acts.end(), t.key()) == acts.end()) acts.push_back(t.key());
    }
  }
  std::vector<std::string> head{"activity"};
  for (const auto& a : actors) head.push_back(a + " GP [°]");
  head.insert(head.end(), {"LOO GP (all takes) [°]"});
  rp::MarkdownTable t(head, std::vector<rp::Align>(head.size(), rp::Align::kRight));
  for (const auto& act : acts) {
    std::vector<std::string> row{act};
    for (const auto& a : actors) row.push_back(ms(c, "/cells/" + a + "/" + act + "/gp"));
    row.push_back(ms(s, "/known_activity/per_activity/" + act + "/gp"));
    t.add_row(row);
  }
  md << t.str() << "\n";
  rp::MarkdownTable m({"method", "chronological, mean of cells [°]", "leave-one-out, mean of cells [°]"},
                      {rp::Align::kLeft, rp::Align::kRight, rp::Align::kRight});
  for (const char* meth : {"gp", "mean_pose", "nn", "ridge"})
    m.add_row({meth, rp::fmt(d(c, std::string("/mean_of_cells/") + meth + "/mean"), 2),
               rp::fmt(d(s, std::string("/known_activity/mean_of_cells/") + meth + "/mean"), 2)});
  m.add_row({"gp, ARD kernel", rp::fmt(d(c, "/mean_of_cells/gp_ard/mean"), 2), "–"});
  md << m.str() << "\n";
  const double chrono = d(c, "/mean_of_cells/gp/mean");
  const double first = d(c, "/mean_of_cells/gp_loo_first_takes/mean");
  const double loo = d(s, "/known_activity/mean_of_cells/gp/mean");
  md << "Where the difference comes from: leave-one-take-out *within the first " << c.value("train_takes", 0)
     << " takes* (as much training data as the chronological split, none of the later takes) gives "
     << rp::fmt(first, 2) << "°";
  if (std::isfinite(loo)) {
    md << ", against " << rp::fmt(loo, 2) << "° over all takes: ";
    if (std::abs(first - loo) < 0.05)
      md << "fewer training takes make no measurable difference";
    else
      md << "fewer training takes account for " << rp::fmt(first - loo, 2) << "°";
  }
  md << "; the later takes' drift away from the earlier ones for " << rp::fmt(chrono - first, 2)
     << "° (chronological " << rp::fmt(chrono, 2) << "°). One length-scale per input (ARD kernel) gives "
     << rp::fmt(d(c, "/mean_of_cells/gp_ard/mean"), 2) << "° on the chronological split. Mounting "
     << "calibration cannot close this part here (the virtual sensors have no mounting error; the drift is "
     << "in the posture itself); training takes that span the session, or several sessions, do: the "
     << "leave-one-out error over all takes is what interleaved training data reaches.\n\n";
  return md.str();
}

// ---- plots -------------------------------------------------------------------------------------

std::string plot_known(const json& s) {
  const json& k = s.at("known_activity");
  rp::BarPlot b;
  b.title = "Known activity: GP error per activity and actor (mean ± s.d. over frames)";
  b.y = rp::Axis("error (Eq. 8)", "°", 0.0);
  b.categories = strings(k.at("activities"));
  for (const auto& a : strings(k.at("actors"))) {
    rp::BarGroup g;
    g.name = a;
    for (const auto& act : b.categories) {
      g.values.push_back(d(k, "/cells/" + a + "/" + act + "/gp/mean"));
      g.errors.push_back(d(k, "/cells/" + a + "/" + act + "/gp/sd"));
    }
    b.groups.push_back(g);
  }
  rp::BarGroup mp;
  mp.name = "mean pose (all actors)";
  mp.color = "#bbbbbb";
  for (const auto& act : b.categories) mp.values.push_back(d(k, "/per_activity/" + act + "/mean_pose/mean"));
  b.groups.push_back(mp);
  b.ref_lines.push_back({kRefKnownMean, "reference run mean 1.7°", "#aa0000"});
  return rp::render_bar_plot(b, {980, 460});
}

std::string plot_confusion(const json& s) {
  const json& c = s.at("classification");
  rp::HeatMap h;
  h.title = "Per-frame SVM confusion (all actors, held-out takes)";
  h.row_labels = h.col_labels = strings(c.at("activities"));
  for (const auto& row : c.at("/frame_svm/counts"_json_pointer))
    h.values.push_back(row.get<std::vector<double>>());
  return rp::render_heat_map(h, {760, 660});
}

std::string plot_window(const json& s) {
  const json& c = s.at("combined");
  if (!c.contains("traces") || c.at("traces").empty()) return {};
  const json& t = c.at("traces").at(0);
  const auto acts = strings(s.at("/classification/activities"_json_pointer));
  const auto truth = t.at("truth").get<std::vector<int>>();
  const auto n = truth.size();
  const double rate = t.value("frame_rate", 30.0);
  rp::AreaPlot ap;
  ap.title = "Combined sequence (" + t.value("actor", "") + ", held-out takes 1): 15-frame window weights";
  ap.x = rp::Axis("time", "s");
  ap.y = rp::Axis("window weight λn/w");
  ap.names = acts;
  ap.truth = truth;
  ap.layers.assign(acts.size(), {});
  for (std::size_t i = 0; i < n; ++i) {
    ap.x_values.push_back(static_cast<double>(i) / rate);
    for (std::size_t a = 0; a < acts.size(); ++a)
      ap.layers[a].push_back(t.at("window_weights").at(i).at(a).get<double>());
  }
  return rp::render_area_plot(ap, {1100, 440});
}

std::string plot_window_error(const json& s) {
  const json& c = s.at("combined");
  if (!c.contains("traces") || c.at("traces").empty()) return {};
  const json& t = c.at("traces").at(0);
  const double rate = t.value("frame_rate", 30.0);
  rp::LinePlot e;
  e.title = "Combined sequence: pose error with window weights vs the true activity's GP";
  e.x = rp::Axis("time", "s");
  e.y = rp::Axis("error (Eq. 8)", "°", 0.0);
  rp::Series ew{"window (Eq. 7)", {}, {}, "#0072B2", false, false, 1.4, {}};
  rp::Series eo{"true activity (oracle)", {}, {}, "#D55E00", true, false, 1.2, {}};
  const std::size_t n = t.at("error_window").size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = t.at("error_window").at(i);
    const auto& b = t.at("error_oracle").at(i);
    ew.x.push_back(static_cast<double>(i) / rate);
    eo.x.push_back(static_cast<double>(i) / rate);
    ew.y.push_back(a.is_number() ? a.get<double>() : kNan);
    eo.y.push_back(b.is_number() ? b.get<double>() : kNan);
  }
  e.series = {ew, eo};
  return rp::render_line_plot(e, {1100, 320});
}

std::string plot_traces(const json& s) {
  const json& c = s.at("combined");
  if (!c.contains("traces") || c.at("traces").empty()) return {};
  const json& t = c.at("traces").at(0);
  const double rate = t.value("frame_rate", 30.0);
  const auto names = strings(t.at("dof_names"));
  rp::PanelPlot pp;
  pp.title = "Fig. 4: joint angles of held-out take " + t.value("take", "") + ", GP vs ground truth";
  const std::size_t n = t.at("dof_truth_deg").size();
  for (std::size_t q = 0; q < names.size(); ++q) {
    rp::LinePlot p;
    p.title = names[q];
    p.x = rp::Axis("time", "s");
    p.y = rp::Axis("angle", "°");
    rp::Series gt{"ground truth", {}, {}, "#000000", false, false, 1.6, {}};
    rp::Series pr{"GP mean (Eq. 6)", {}, {}, "#D55E00", true, false, 1.6, {}};
    for (std::size_t i = 0; i < n; ++i) {
      gt.x.push_back(static_cast<double>(i) / rate);
      pr.x.push_back(static_cast<double>(i) / rate);
      gt.y.push_back(t.at("dof_truth_deg").at(i).at(q).get<double>());
      pr.y.push_back(t.at("dof_pred_deg").at(i).at(q).get<double>());
    }
    p.series = {gt, pr};
    pp.panels.push_back(p);
  }
  rp::LinePlot e;
  e.title = "error over all dofs";
  e.x = rp::Axis("time", "s");
  e.y = rp::Axis("error (Eq. 8)", "°", 0.0);
  rp::Series es{"error", {}, {}, "#333333", false, false, 1.4, {}};
  for (std::size_t i = 0; i < t.at("take_error").size(); ++i) {
    es.x.push_back(static_cast<double>(i) / rate);
    const auto& v = t.at("take_error").at(i);
    es.y.push_back(v.is_number() ? v.get<double>() : kNan);
  }
  e.series = {es};
  pp.panels.push_back(e);
  pp.heights.assign(pp.panels.size(), 1.0);
  return rp::render_panel_plot(pp, {860, 200.0 * static_cast<double>(pp.panels.size()) + 80});
}

std::string plot_sensors(const json& s) {
  rp::BarPlot b;
  b.title = "Walking: GP error vs number of sensors (leave-one-take-out)";
  b.y = rp::Axis("error (Eq. 8)", "°", 0.0);
  std::vector<std::string> layouts;
  for (const auto& r : s.at("sensors")) {
    const std::string cat = r.value("dataset", "") + " " + r.value("actor", "");
    if (std::find(b.categories.begin(), b.categories.end(), cat) == b.categories.end())
      b.categories.push_back(cat);
    const std::string l = r.value("sensors", "");
    if (std::find(layouts.begin(), layouts.end(), l) == layouts.end()) layouts.push_back(l);
  }
  for (const auto& l : layouts) {
    rp::BarGroup g;
    g.name = l + " sensors";
    g.values.assign(b.categories.size(), kNan);
    g.errors.assign(b.categories.size(), kNan);
    for (const auto& r : s.at("sensors")) {
      if (r.value("sensors", "") != l) continue;
      const auto it = std::find(b.categories.begin(), b.categories.end(),
                                r.value("dataset", "") + " " + r.value("actor", ""));
      const auto ci = static_cast<std::size_t>(it - b.categories.begin());
      g.values[ci] = d(r, "/gp/mean");
      g.errors[ci] = d(r, "/gp/sd");
    }
    b.groups.push_back(g);
  }
  return rp::render_bar_plot(b, {900, 440});
}

std::string plot_training_size(const json& s) {
  rp::PanelPlot pp;
  pp.title = "Walking: GP error and training time vs training frames";
  rp::LinePlot e, t;
  e.x = t.x = rp::Axis("training frames", "", {}, {}, true);
  e.x.ticks = t.x.ticks = {25, 50, 100, 200, 400, 800};
  e.y = rp::Axis("error (Eq. 8)", "°", 0.0);
  t.y = rp::Axis("GP training time", "s", {}, {}, true);
  std::vector<std::string> who;
  for (const auto& r : s.at("training_size")) {
    const std::string k = r.value("dataset", "") + " " + r.value("actor", "");
    if (std::find(who.begin(), who.end(), k) == who.end()) who.push_back(k);
  }
  for (std::size_t w = 0; w < who.size(); ++w) {
    rp::Series se{who[w], {}, {}, "", false, true, 1.6, {}};
    rp::Series st{who[w], {}, {}, "", false, true, 1.6, {}};
    for (const auto& r : s.at("training_size")) {
      if (r.value("dataset", "") + " " + r.value("actor", "") != who[w]) continue;
      const double m = d(r, "/train_frames");
      se.x.push_back(m);
      se.y.push_back(d(r, "/gp/mean"));
      se.y_err.push_back(d(r, "/gp/sd"));
      st.x.push_back(m);
      st.y.push_back(d(r, "/gp_fit_seconds"));
    }
    e.series.push_back(se);
    t.series.push_back(st);
  }
  pp.panels = {e, t};
  return rp::render_panel_plot(pp, {760, 600});
}

}  // namespace

std::string study_markdown(const json& s) {
  std::ostringstream md;
  md << "# poseeval report\n\n";
  md << "Benchmark: `" << s.at("/dataset/benchmark"_json_pointer).get<std::string>() << "` ("
     << s.at("/dataset/takes"_json_pointer) << " takes), sensor features: ";
  for (const auto& f : s.at("/dataset/features"_json_pointer)) md << '`' << f.get<std::string>() << "` ";
  md << "\n\n";
  if (s.contains("run")) {
    const json& r = s.at("run");
    md << "Noise model: `" << r.value("noise", "?") << "`, seed " << r.value("seed", 0) << ", features `"
       << r.value("features", "?") << "`, rate " << r.value("rate", 0.0) << " Hz, command: `"
       << r.value("command", "") << "`\n\n";
  }
  const json& o = s.at("options");
  md << "Options: " << (o.value("quick", false) ? "**quick subset**, " : "")
     << "GP/baseline training frames per "
     << "activity ≤ " << o.value("max_train_frames", 0) << " (even subsample; Section 3.5 shows a plateau), "
     << "SVM frames per activity ≤ " << o.value("svm_frames_per_activity", 0) << ", kernel "
     << o.value("kernel", std::string("?")) << ", window " << o.value("window", 0) << " frames, threads "
     << o.value("threads", 0) << ". Whole study: " << rp::fmt(d(s, "/timing/total_seconds"), 0)
     << " s wall (study only), " << rp::fmt(d(s, "/timing/wall_seconds_including_loading"), 0)
     << " s including data loading, " << rp::fmt(d(s, "/timing/cpu_seconds"), 0)
     << " s CPU time over all threads (the machine is shared: wall time depends on its load).\n\n"
     << "The paper's activities (clapping, golfing, hopping, scratching head, walking, waving) were not "
     << "available; the benchmark uses Bandai Namco's 8 contents with each style as one actor (see "
     << "the data README). The reference numbers are those of a reference implementation of the paper's "
     << "method on exactly this data, quoted in the issue (1° white noise); the paper's own numbers are on "
     << "different data.\n\n";
  // Sections run with poseeval --sections only; the others are absent from the JSON.
  if (s.contains("known_activity"))
    md << known_section(s) << classification_section(s) << combined_section(s);
  if (s.contains("sensors")) md << sensors_section(s);
  if (s.contains("training_size")) md << training_size_section(s);
  if (s.contains("chronological")) md << chrono_section(s);
  return md.str();
}

std::vector<std::string> write_study_report(const json& s, const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error("cannot create output folder '" + out_dir + "': " + ec.message());
  std::vector<std::string> written;
  auto put = [&](const std::string& name, const std::string& content) {
    if (content.empty()) return;
    const std::string p = (fs::path(out_dir) / name).string();
    io::write_file_atomic(p, content);
    written.push_back(p);
  };
  put("report.json", s.dump(1) + "\n");
  if (s.contains("known_activity")) {
    put("known_activity.svg", plot_known(s));
    put("confusion.svg", plot_confusion(s));
    put("window_weights.svg", plot_window(s));
    put("window_error.svg", plot_window_error(s));
    put("traces.svg", plot_traces(s));
  }
  if (s.contains("sensors")) put("sensors.svg", plot_sensors(s));
  if (s.contains("training_size")) put("training_size.svg", plot_training_size(s));
  put("report.md", study_markdown(s));
  return written;
}

}  // namespace imupose::eval
