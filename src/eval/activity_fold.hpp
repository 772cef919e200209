// One fold of the activity experiment (activity_experiment.hpp): actor `actor`, take k of every
// activity held out. Private to the eval library.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dataset/dataset.hpp"
#include "eval/calibration.hpp"
#include "eval/combined_sequence.hpp"
#include "eval/error_cell.hpp"
#include "eval/metrics.hpp"
#include "eval/study_options.hpp"

namespace imupose::eval {

/// The Eq. 8 errors of the combined sequence's blends, accumulated over frames.
struct BlendStats {
  Stats window, hmm, frame_svm, oracle;
  Stats window_joints_cm, window_end_effectors_cm;  ///< joint-position errors of the window blend
  void merge(const BlendStats& o) {
    window_joints_cm.merge(o.window_joints_cm);
    window_end_effectors_cm.merge(o.window_end_effectors_cm);
    window.merge(o.window);
    hmm.merge(o.hmm);
    frame_svm.merge(o.frame_svm);
    oracle.merge(o.oracle);
  }
};

struct ActivityFoldResult {
  std::vector<ErrorCell> known;      ///< per activity: its held-out take through its own GP
  Confusion frame, window, hmm;      ///< the combined sequence's frame, histogram and HMM classes
  BlendStats blend;                  ///< the combined sequence's pose errors
  std::vector<Stats> window_chains;  ///< window blend's error per chain
  Stats lag_frames;                  ///< per switch: frames until the window argmax is right
  double svm_cv_accuracy = kNan, svm_seconds = 0;
  std::optional<SequenceTrace> trace;  ///< with want_trace
  /// Per uncertainty_variants() entry: coverage of the combined sequence's window blend.
  std::vector<CoverageAccumulator> calibration;
};

ActivityFoldResult run_activity_fold(const dataset::Dataset& d, const std::string& actor, int k,
                                     const std::vector<int>& cols, const StudyOptions& o, bool want_trace);

}  // namespace imupose::eval
