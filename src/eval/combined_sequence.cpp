#include "eval/combined_sequence.hpp"

#include "imupose/core/error.hpp"
#include "imupose/learn/estimator.hpp"

namespace imupose::eval {

using nlohmann::json;

namespace {

// One Estimator over the whole sequence in `mode`: classes, raw weights and blended poses per frame.
void run_mode(const Model& model, WindowMode mode, const Eigen::MatrixXd& x, std::vector<int>* frame_class,
              std::vector<int>& window_class, Eigen::MatrixXd* weights, Eigen::MatrixXd& pose) {
  WindowSettings settings = model.window.value_or(WindowSettings{});
  settings.mode = mode;
  Estimator est(model.activities, model.classifier, settings);
  const Eigen::Index frames = x.rows();
  pose.resize(frames, est.output_dim());
  if (weights != nullptr) weights->resize(frames, est.num_activities());
  window_class.resize(static_cast<std::size_t>(frames));
  if (frame_class != nullptr) frame_class->resize(static_cast<std::size_t>(frames));
  Eigen::VectorXd frame(x.cols());
  for (Eigen::Index i = 0; i < frames; ++i) {
    frame = x.row(i).transpose();
    if (!est.update(frame))
      throw InvalidArgument("combined sequence: the Estimator rejected frame " + std::to_string(i));
    pose.row(i) = est.mean().transpose();
    if (weights != nullptr) weights->row(i) = est.raw_weights().transpose();
    window_class[static_cast<std::size_t>(i)] = static_cast<int>(est.window_class());
    if (frame_class != nullptr)
      (*frame_class)[static_cast<std::size_t>(i)] = static_cast<int>(est.frame_class());
  }
}

}  // namespace

EstimatorRun run_estimator(const Model& model, const Eigen::MatrixXd& x) {
  EstimatorRun r;
  run_mode(model, WindowMode::kHistogram, x, &r.frame_class, r.window_class, &r.window_weights,
           r.pose_window);
  run_mode(model, WindowMode::kHmm, x, nullptr, r.hmm_class, &r.hmm_weights, r.pose_hmm);
  std::vector<int> frame_mode_class;
  run_mode(model, WindowMode::kFrame, x, nullptr, frame_mode_class, nullptr, r.pose_frame);
  return r;
}

void to_json(json& j, const FramesCorrect& f) {
  j = json{{"frame_svm", number_json(f.frame_svm)},
           {"window", number_json(f.window)},
           {"hmm", number_json(f.hmm)}};
}

void from_json(const json& j, FramesCorrect& f) {
  f.frame_svm = number_at(j, "frame_svm");
  f.window = number_at(j, "window");
  f.hmm = number_at(j, "hmm");
}

void to_json(json& j, const BlendErrors& e) {
  j = json{{"window", e.window}, {"hmm", e.hmm}, {"frame_svm", e.frame_svm}, {"oracle", e.oracle}};
}

void from_json(const json& j, BlendErrors& e) {
  e.window = j.at("window").get<ErrorStats>();
  e.hmm = j.at("hmm").get<ErrorStats>();
  e.frame_svm = j.at("frame_svm").get<ErrorStats>();
  e.oracle = j.at("oracle").get<ErrorStats>();
}

void to_json(json& j, const CombinedSummary& s) {
  j = json{{"frames_correct", s.frames_correct},
           {"error", s.error},
           {"window_joints_cm", s.window_joints_cm},
           {"window_end_effectors_cm", s.window_end_effectors_cm}};
}

void from_json(const json& j, CombinedSummary& s) {
  s.frames_correct = j.at("frames_correct").get<FramesCorrect>();
  s.error = j.at("error").get<BlendErrors>();
  if (j.contains("window_joints_cm")) s.window_joints_cm = j.at("window_joints_cm").get<ErrorStats>();
  if (j.contains("window_end_effectors_cm"))
    s.window_end_effectors_cm = j.at("window_end_effectors_cm").get<ErrorStats>();
}

void to_json(json& j, const CombinedActor& a) {
  j = static_cast<const CombinedSummary&>(a);
  j["window_chains"] = a.window_chains.empty() ? json::object() : json(a.window_chains);
  j["window_lag_frames"] = a.window_lag_frames;
}

void from_json(const json& j, CombinedActor& a) {
  static_cast<CombinedSummary&>(a) = j.get<CombinedSummary>();
  if (j.contains("window_chains"))
    a.window_chains = j.at("window_chains").get<std::map<std::string, ErrorStats>>();
  if (j.contains("window_lag_frames")) a.window_lag_frames = j.at("window_lag_frames").get<ErrorStats>();
}

void to_json(json& j, const SequenceTrace& t) {
  j = json{{"actor", t.actor},
           {"frame_rate", t.frame_rate},
           {"truth", t.truth},
           {"frame_class", t.frame_class},
           {"window_weights", matrix_json(t.window_weights)},
           {"hmm_weights", matrix_json(t.hmm_weights)},
           {"error_window", vector_json(t.error_window)},
           {"error_oracle", vector_json(t.error_oracle)},
           {"take", t.take},
           {"dof_names", t.dof_names},
           {"dof_truth_deg", matrix_json(t.dof_truth_deg)},
           {"dof_pred_deg", matrix_json(t.dof_pred_deg)},
           {"take_error", vector_json(t.take_error)},
           {"snapshot_frames", t.snapshot_frames},
           {"segment_parent", t.segment_parent}};
  json pred = json::array();
  json truth = json::array();
  for (std::size_t k = 0; k < t.snapshot_frames.size(); ++k) {
    pred.push_back(matrix_json(t.snapshot_pred[k]));
    truth.push_back(matrix_json(t.snapshot_truth[k]));
  }
  j["snapshot_pred_m"] = pred;
  j["snapshot_truth_m"] = truth;
}

void from_json(const json& j, SequenceTrace& t) {
  t.actor = string_at(j, "actor");
  t.frame_rate = value_at(j, "frame_rate", 30.0);
  t.truth = j.at("truth").get<std::vector<int>>();
  t.frame_class = value_at(j, "frame_class", std::vector<int>{});
  t.window_weights = matrix_from_json(j.at("window_weights"));
  t.hmm_weights = matrix_from_json(value_at(j, "hmm_weights", json::array()));
  t.error_window = vector_from_json(j.at("error_window"));
  t.error_oracle = vector_from_json(j.at("error_oracle"));
  t.take = string_at(j, "take");
  t.dof_names = value_at(j, "dof_names", std::vector<std::string>{});
  t.snapshot_frames = value_at(j, "snapshot_frames", std::vector<int>{});
  t.segment_parent = value_at(j, "segment_parent", std::vector<int>{});
  for (const json& m : value_at(j, "snapshot_pred_m", json::array()))
    t.snapshot_pred.push_back(matrix_from_json(m));
  for (const json& m : value_at(j, "snapshot_truth_m", json::array()))
    t.snapshot_truth.push_back(matrix_from_json(m));
  if (t.snapshot_pred.size() != t.snapshot_frames.size() ||
      t.snapshot_truth.size() != t.snapshot_frames.size())
    throw FormatError("trace of '" + t.take + "': snapshot counts differ");
  t.dof_truth_deg = matrix_from_json(j.at("dof_truth_deg"));
  t.dof_pred_deg = matrix_from_json(j.at("dof_pred_deg"));
  t.take_error = vector_from_json(j.at("take_error"));
}

void to_json(json& j, const CombinedResult& r) {
  j = json{{"per_actor", r.per_actor}, {"overall", r.overall}};
  if (!r.traces.empty()) j["traces"] = r.traces;
}

void from_json(const json& j, CombinedResult& r) {
  if (j.contains("per_actor")) r.per_actor = j.at("per_actor").get<std::map<std::string, CombinedActor>>();
  r.overall = j.at("overall").get<CombinedSummary>();
  if (j.contains("traces")) r.traces = j.at("traces").get<std::vector<SequenceTrace>>();
}

}  // namespace imupose::eval
