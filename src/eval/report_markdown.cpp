// The markdown sections of report.md, from the typed study result.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "report/markdown.hpp"
#include "report_sections.hpp"

namespace imupose::eval::report_sections {

namespace {

namespace rp = imupose::report;

std::string ms(const ErrorStats& s) {
  return rp::fmt_mean_sd(s.mean, s.sd, 2);
}

std::string ms(const std::optional<ErrorStats>& s) {
  return s ? ms(*s) : rp::fmt_mean_sd(kNan, kNan, 2);
}

template <class Map>
double value_or_nan(const Map& m, const std::string& key) {
  const auto it = m.find(key);
  return it != m.end() ? it->second : kNan;
}

// Chain error means of a cell in the dataset's chain order.
void add_chain_means(std::vector<std::string>& row, const CellSummary& c,
                     const std::vector<std::string>& chains) {
  for (const auto& name : chains) {
    const auto it = c.gp_chains.find(name);
    row.push_back(rp::fmt(it != c.gp_chains.end() ? it->second.mean : kNan, 2));
  }
}

std::vector<rp::Align> right(std::size_t n) {
  return std::vector<rp::Align>(n, rp::Align::kRight);
}

std::string known_table(const KnownActivityResult& k) {
  std::vector<std::string> head{"activity"};
  for (const auto& a : k.actors) head.push_back(a + " GP [°]");
  head.insert(head.end(), {"all GP [°]", "mean pose [°]", "1-NN [°]", "ridge [°]", "GP / mean pose"});
  rp::MarkdownTable t(head, right(head.size()));
  const auto methods = [](std::vector<std::string>& row, const CellSummary& c) {
    row.insert(row.end(),
               {ms(c.gp), ms(c.mean_pose), ms(c.nn), ms(c.ridge), rp::fmt(c.gp_over_mean_pose, 2)});
  };
  for (const auto& act : k.activities) {
    std::vector<std::string> row{act};
    for (const auto& a : k.actors) {
      const auto ca = k.cells.find(a);
      const CellSummary* c = nullptr;
      if (ca != k.cells.end() && ca->second.count(act)) c = &ca->second.at(act);
      row.push_back(c != nullptr ? ms(c->gp) : ms(std::nullopt));
    }
    const auto p = k.per_activity.find(act);
    methods(row, p != k.per_activity.end() ? p->second : CellSummary{});
    t.add_row(row);
  }
  std::vector<std::string> all{"**all frames**"};
  all.resize(1 + k.actors.size());
  methods(all, k.overall);
  t.add_row(all);
  return t.str();
}

std::string known_summary_table(const KnownActivityResult& k) {
  rp::MarkdownTable c({"summary", "ours", "reference implementation", "paper"},
                      {rp::Align::kLeft, rp::Align::kRight, rp::Align::kRight, rp::Align::kRight});
  const MethodMeans& m = k.mean_of_cells;
  c.add_row({"GP, mean of the actor×activity means [°]", rp::fmt(m.gp.mean, 2),
             rp::fmt(kRefKnownMean, 1) + " (0.7-2.7)", "4-7 (other activities)"});
  c.add_row({"mean pose, mean of cell means [°]", rp::fmt(m.mean_pose.mean, 2),
             rp::fmt(kRefMeanPose, 1) + " (3-13)", "–"});
  c.add_row({"1-NN, mean of cell means [°]", rp::fmt(m.nn.mean, 2), "–", "–"});
  c.add_row({"ridge, mean of cell means [°]", rp::fmt(m.ridge.mean, 2), "–", "–"});
  c.add_row({"GP / mean pose (mean over cells)", rp::fmt(k.gp_over_mean_pose_mean, 3), "≈ 0.31", "–"});
  c.add_row({"cells where the GP beats all 3 baselines",
             std::to_string(k.cells_gp_best) + " / " + std::to_string(k.cell_count), "all", "–"});
  return c.str();
}

}  // namespace

std::string header(const StudyResult& s) {
  std::ostringstream md;
  md << "# poseeval report\n\n";
  md << "Benchmark: `" << s.dataset.benchmark << "` (" << s.dataset.takes << " takes), sensor features: ";
  for (const auto& f : s.dataset.features) md << '`' << f << "` ";
  md << "\n\n";
  if (s.run) {
    const RunInfo& r = *s.run;
    md << "Noise model: `" << r.noise << "`, seed " << r.seed << ", features `" << r.features << "`, rate "
       << r.rate << " Hz, command: `" << r.command << "`\n\n";
  }
  const RecordedOptions& o = s.options;
  const StudyTiming& t = s.timing;
  md << "Options: " << (o.quick ? "**quick subset**, " : "") << "GP/baseline training frames per "
     << "activity ≤ " << o.max_train_frames << " (even subsample; Section 3.5 shows a plateau), "
     << "SVM frames per activity ≤ " << o.svm_frames_per_activity << ", kernel " << o.kernel << ", window "
     << o.window << " frames, threads " << o.threads << ". Whole study: " << rp::fmt(t.total_seconds, 0)
     << " s wall (study only), " << rp::fmt(t.wall_seconds_including_loading.value_or(kNan), 0)
     << " s including data loading, " << rp::fmt(t.cpu_seconds.value_or(kNan), 0)
     << " s CPU time over all threads (the machine is shared: wall time depends on its load).\n\n"
     << "The paper's activities (clapping, golfing, hopping, scratching head, walking, waving) were not "
     << "available; the benchmark uses Bandai Namco's 8 contents with each style as one actor (see "
     << "the data README). The reference numbers are those of a reference implementation of the paper's "
     << "method on exactly this data, run with 1° white noise; the paper's own numbers are on "
     << "different data.\n\n";
  // A comparison is only like for like with the reference's noise: say so when this run differs.
  if (s.run && s.run->noise != "white:1")
    md << "**Note:** this run used the noise model `" << s.run->noise << "`, the reference numbers 1° "
       << "white noise (`--noise white:1`): differences from them include the noise model.\n\n";
  return md.str();
}

std::string known_activity(const StudyResult& s) {
  const KnownActivityResult& k = *s.known_activity;
  std::ostringstream md;
  md << "## 3.2 Known activity (leave-one-take-out per actor × activity)\n\n"
     << "Error per frame = Eq. 8 (mean absolute joint-angle difference over the " << s.dataset.dofs.size()
     << " dofs, wrapped to ±180°), mean ± s.d. over the test frames. "
     << "GP = the activity's own GP (the true label is given). Baselines on the same folds and the same "
     << "training frames. Ratio = GP / mean pose.\n\n";
  md << known_table(k) << "\n" << known_summary_table(k) << "\n";
  std::vector<std::string> ch_head{"activity"};
  for (const auto& c : s.dataset.chains) ch_head.push_back(c + " [°]");
  rp::MarkdownTable ct(ch_head, right(ch_head.size()));
  for (const auto& act : k.activities) {
    std::vector<std::string> row{act};
    const auto p = k.per_activity.find(act);
    add_chain_means(row, p != k.per_activity.end() ? p->second : CellSummary{}, s.dataset.chains);
    ct.add_row(row);
  }
  md << "Per-chain GP error (mean over frames):\n\n"
     << ct.str() << "\n![error per activity](known_activity.svg)\n\n";
  return md.str();
}

std::string classification(const StudyResult& s) {
  const ClassificationResult& c = *s.classification;
  std::ostringstream md;
  md << "## 3.3 Activity classification (per frame, one-vs-all SVM, held-out takes)\n\n"
     << "The SVM of each fold is trained on the training takes of all activities of that actor; (C, γ) by "
     << "grouped cross-validation inside the training fold.\n\n";
  rp::MarkdownTable t({"activity", "recall", "precision", "window recall", "HMM recall"}, right(5));
  for (const auto& a : c.activities)
    t.add_row({a, rp::fmt_percent(value_or_nan(c.frame_svm.recall, a)),
               rp::fmt_percent(value_or_nan(c.frame_svm.precision, a)),
               rp::fmt_percent(value_or_nan(c.window.recall, a)),
               rp::fmt_percent(value_or_nan(c.hmm.recall, a))});
  md << t.str() << "\n";
  md << "Frames correct: frame-wise SVM **" << rp::fmt_percent(c.frame_svm.accuracy) << "** (reference run "
     << rp::fmt_percent(kRefSvm, 0) << "-97%), 15-frame window " << rp::fmt_percent(c.window.accuracy)
     << ", HMM " << rp::fmt_percent(c.hmm.accuracy) << ".\n\n";
  rp::MarkdownTable pa({"actor", "frame SVM correct", "SVM CV accuracy (training fold)", "SVM training [s]"},
                       right(4));
  for (const auto& [actor, a] : c.per_actor)
    pa.add_row({actor, rp::fmt_percent(a.frame_svm.accuracy), rp::fmt_percent(a.svm_cv_accuracy),
                rp::fmt(a.svm_train_seconds, 2)});
  md << pa.str() << "\n![confusion matrix](confusion.svg)\n\n";
  return md.str();
}

std::string combined(const StudyResult& s) {
  const CombinedResult& c = *s.combined;
  std::ostringstream md;
  md << "## 3.4 Combined sequences (held-out takes of all activities back to back)\n\n"
     << "Per actor and fold, the held-out take of every activity is concatenated; the pose is the "
     << "weighted sum of the activity GPs (Eq. 7) with weights from the " << s.options.window
     << "-frame histogram of the frame-wise SVM classes, from the HMM forward filter, or the frame's SVM "
     << "class alone; oracle = the true activity's GP. Beside Eq. 8, the window blend's joint-position "
     << "errors (the measure of the newer IMU pose papers): the mean distance of all joint centres, and of "
     << "the end effectors (the skeleton's End Sites: head, hands, feet), between the pose of the estimated "
     << "and of the true angles on the performer's skeleton (pelvis at the origin, no heading).\n\n";
  rp::MarkdownTable t({"actor", "frames correct: SVM / window / HMM", "error window [°]",
                       "joints window [cm]", "end effectors window [cm]", "error HMM [°]",
                       "error frame SVM [°]", "error oracle [°]", "window lag after a switch [frames]"},
                      right(9));
  const auto row = [](const std::string& who, const CombinedSummary& a, const std::string& lag) {
    return std::vector<std::string>{who,
                                    rp::fmt_percent(a.frames_correct.frame_svm) + " / " +
                                        rp::fmt_percent(a.frames_correct.window) + " / " +
                                        rp::fmt_percent(a.frames_correct.hmm),
                                    ms(a.error.window),
                                    ms(a.window_joints_cm),
                                    ms(a.window_end_effectors_cm),
                                    ms(a.error.hmm),
                                    ms(a.error.frame_svm),
                                    ms(a.error.oracle),
                                    lag};
  };
  for (const auto& [actor, a] : c.per_actor) t.add_row(row(actor, a, rp::fmt(a.window_lag_frames.mean, 1)));
  t.add_row(row("**all**", c.overall, ""));
  md << t.str() << "\n";
  md << "Reference implementation: " << rp::fmt_percent(kRefCombinedCorrect, 0)
     << " frames correct with the window, " << kRefCombinedError << "° error (" << kRefCombinedOracle
     << "° with the true activity).\n\n"
     << "![window weights](window_weights.svg)\n\n![Fig. 4 traces](traces.svg)\n\n"
     << "![Fig. 4 skeletons at the marked frames: estimate red, ground truth blue](skeletons.svg)\n\n";
  return md.str();
}

std::string sensors(const StudyResult& s) {
  const std::vector<SensorCountRow>& rows = *s.sensors;
  std::ostringstream md;
  md << "## 3.5.1 Number of sensors (walking)\n\n"
     << "Layouts of the paper: 4 = both wrists + both shins; 3 = both wrists + left shin; 2 = left wrist + "
     << "right shin. Leave-one-take-out per person. Reference implementation: CMU subjects 7 / 8: 2.1° / "
        "2.6° "
        "with "
     << "4 sensors, about +0.4° with 2.\n\n";
  std::vector<std::string> head{"dataset",       "person",   "sensors",  "GP [°]",
                                "mean pose [°]", "1-NN [°]", "ridge [°]"};
  for (const auto& c : s.dataset.chains) head.push_back(c + " [°]");
  rp::MarkdownTable t(head, right(head.size()));
  for (const auto& r : rows) {
    std::vector<std::string> row{
        r.dataset,       r.actor,           r.sensors, ms(r.errors.gp), ms(r.errors.mean_pose),
        ms(r.errors.nn), ms(r.errors.ridge)};
    add_chain_means(row, r.errors, s.dataset.chains);
    t.add_row(row);
  }
  md << t.str() << "\n![error vs sensors](sensors.svg)\n\n";
  // Per held-out take of the per-person walking data (all sensors of the first layout): a leave-one-out
  // mean hides whether one unusual take (another walking style) or every take is hard.
  rp::MarkdownTable pt({"dataset", "person", "held-out take", "frames", "GP [°]", "ridge [°]"}, right(6));
  const std::string first_layout = rows.empty() ? "" : rows.front().sensors;
  for (const auto& r : rows) {
    if (r.dataset == s.dataset.benchmark || r.sensors != first_layout) continue;
    for (const auto& k : r.per_take)
      pt.add_row(
          {r.dataset, r.actor, k.take, std::to_string(k.frames), rp::fmt(k.gp, 2), rp::fmt(k.ridge, 2)});
  }
  if (pt.rows() > 0) md << "Per held-out take (" << first_layout << " sensors):\n\n" << pt.str() << "\n";
  return md.str();
}

std::string training_size(const StudyResult& s) {
  std::ostringstream md;
  md << "## 3.5.2 Training size (walking)\n\nTraining frames are an even subsample of the training takes "
     << "(so a requested size above what the takes hold uses all of them). GP training time includes "
     << "the hyperparameter optimisation, one thread.\n\n";
  rp::MarkdownTable t({"dataset", "person", "requested", "used", "GP error [°]", "GP training [s]"},
                      right(6));
  for (const auto& r : *s.training_size)
    t.add_row({r.dataset, r.actor, std::to_string(r.requested_frames), rp::fmt(r.train_frames, 0), ms(r.gp),
               rp::fmt(r.gp_fit_seconds, 3)});
  md << t.str() << "\n![training size](training_size.svg)\n\n";
  return md.str();
}

namespace {

// Actors and activities in the dataset's order, or from the cells when the known-activity experiment
// did not run (poseeval --sections).
void chronological_axes(const StudyResult& s, std::vector<std::string>& actors,
                        std::vector<std::string>& acts) {
  if (s.known_activity) {
    actors = s.known_activity->actors;
    acts = s.known_activity->activities;
    return;
  }
  for (const auto& [actor, cells] : s.chronological->cells) {
    actors.push_back(actor);
    for (const auto& cell : cells)
      if (std::find(acts.begin(), acts.end(), cell.first) == acts.end()) acts.push_back(cell.first);
  }
}

std::string chronological_tables(const StudyResult& s) {
  const ChronologicalResult& c = *s.chronological;
  std::vector<std::string> actors, acts;
  chronological_axes(s, actors, acts);
  std::vector<std::string> head{"activity"};
  for (const auto& a : actors) head.push_back(a + " GP [°]");
  head.emplace_back("LOO GP (all takes) [°]");
  rp::MarkdownTable t(head, right(head.size()));
  for (const auto& act : acts) {
    std::vector<std::string> row{act};
    for (const auto& a : actors) {
      const auto ca = c.cells.find(a);
      const bool has = ca != c.cells.end() && ca->second.count(act) > 0;
      row.push_back(has ? ms(ca->second.at(act).errors.gp) : ms(std::nullopt));
    }
    std::optional<ErrorStats> loo;
    if (s.known_activity && s.known_activity->per_activity.count(act))
      loo = s.known_activity->per_activity.at(act).gp;
    row.push_back(ms(loo));
    t.add_row(row);
  }
  rp::MarkdownTable m({"method", "chronological, mean of cells [°]", "leave-one-out, mean of cells [°]"},
                      {rp::Align::kLeft, rp::Align::kRight, rp::Align::kRight});
  const MethodMeans none;
  const MethodMeans& loo = s.known_activity ? s.known_activity->mean_of_cells : none;
  m.add_row({"gp", rp::fmt(c.mean_of_cells.gp.mean, 2), rp::fmt(loo.gp.mean, 2)});
  m.add_row({"mean_pose", rp::fmt(c.mean_of_cells.mean_pose.mean, 2), rp::fmt(loo.mean_pose.mean, 2)});
  m.add_row({"nn", rp::fmt(c.mean_of_cells.nn.mean, 2), rp::fmt(loo.nn.mean, 2)});
  m.add_row({"ridge", rp::fmt(c.mean_of_cells.ridge.mean, 2), rp::fmt(loo.ridge.mean, 2)});
  m.add_row({"gp, ARD kernel", rp::fmt(c.gp_ard_mean_of_cells.mean, 2), "–"});
  return t.str() + "\n" + m.str() + "\n";
}

}  // namespace

std::string calibration(const StudyResult& s) {
  const CalibrationResult& c = *s.calibration;
  std::ostringstream md;
  md << "## Predictive uncertainty (calibration on held-out takes)\n\n"
     << "The combined sequences of 3.4 (window blend, Eq. 7) with the predictive variance on: per joint "
     << "value, is the true angle within 1σ / 2σ of the estimate (a calibrated Gaussian: 68.3 % / 95.4 %)? "
     << "Errors wrapped as in Eq. 8. Per-joint factors are fitted on each fold's training takes only "
     << "(closed-form signal scale c_j, and a calibration b_j on leave-one-take-out residuals among the "
     << "training takes). ρ frames = Spearman rank correlation between a frame's RMS σ over the joints "
     << "and its Eq. 8 error; ρ joint values = between σ_j and |error_j| over all joint values (does σ "
     << "say which joint is uncertain?). Flagged: frames whose RMS σ exceeds the model's low-confidence "
        "default (the 99th "
     << "percentile of the training frames' leave-one-take-out RMS σ), as poseserver sets "
     << "STATUS_LOW_CONFIDENCE. Published by poseserver: **" << c.chosen << "**.\n\n";
  std::vector<std::string> head{"σ",
                                "within 1σ",
                                "within 2σ",
                                "ρ frames",
                                "ρ joint values",
                                "mean σ [°]",
                                "flagged low confidence: frames, error [°] (others [°])"};
  for (const auto& ch : s.dataset.chains) head.push_back(ch + " 1σ / 2σ");
  std::vector<rp::Align> al{rp::Align::kLeft};
  for (std::size_t k = 1; k < head.size(); ++k) al.push_back(rp::Align::kRight);
  rp::MarkdownTable t(head, al);
  for (const CalibrationVariant& v : c.variants) {
    std::vector<std::string> row{(v.name == c.chosen ? "**" + v.name + "**" : v.name) + ": " + v.description,
                                 rp::fmt_percent(v.overall.within_1sigma),
                                 rp::fmt_percent(v.overall.within_2sigma),
                                 rp::fmt(v.spearman_frames, 3),
                                 rp::fmt(v.spearman_values, 3),
                                 rp::fmt(v.mean_sigma_deg, 2),
                                 std::isfinite(v.flagged_fraction)
                                     ? rp::fmt_percent(v.flagged_fraction) + ", " +
                                           rp::fmt(v.flagged_error_deg, 2) + " (" +
                                           rp::fmt(v.unflagged_error_deg, 2) + ")"
                                     : "–"};
    for (const auto& ch : s.dataset.chains) {
      const auto it = v.per_chain.find(ch);
      row.push_back(it == v.per_chain.end() ? "–"
                                            : rp::fmt_percent(it->second.within_1sigma) + " / " +
                                                  rp::fmt_percent(it->second.within_2sigma));
    }
    t.add_row(row);
  }
  md << t.str() << "\n![reliability diagram](calibration.svg)\n\n";
  return md.str();
}

std::string chronological(const StudyResult& s) {
  const ChronologicalResult& c = *s.chronological;
  std::ostringstream md;
  md << "## Chronological split (train on the first " << c.train_takes
     << " takes, test on the later ones)\n\n";
  md << chronological_tables(s);
  const double chrono = c.mean_of_cells.gp.mean;
  const double first = c.gp_loo_first_takes_mean_of_cells.mean;
  const double loo = s.known_activity ? s.known_activity->mean_of_cells.gp.mean : kNan;
  md << "Where the difference comes from: leave-one-take-out *within the first " << c.train_takes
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
     << rp::fmt(c.gp_ard_mean_of_cells.mean, 2) << "° on the chronological split. Mounting "
     << "calibration cannot close this part here (the virtual sensors have no mounting error; the drift is "
     << "in the posture itself); training takes that span the session, or several sessions, do: the "
     << "leave-one-out error over all takes is what interleaved training data reaches.\n\n";
  return md.str();
}

}  // namespace imupose::eval::report_sections
