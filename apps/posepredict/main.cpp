// posepredict: applies a trained model to the x: columns of a CSV and writes the predicted joint angles.
//
// Rows are one time-ordered stream: the activity window (paper Eq. 7) runs across rows and restarts
// where the `sequence` column changes. Output columns, in this order: `sequence` (when the input has
// it), the blended pose `y:<joint>` in the model's order, with --variance the blended predictive
// variance (Eq. 4): `var:<joint>` per joint when the model has per-joint factors (model file section
// 6), else (or with --shared-variance) the one shared `var`, and with a classifier `class` (the frame's SVM
// class), `window_class` (argmax of the window) and `w:<activity>` (the window weights).
//
// Scoring: when the input also has the model's y:<joint> columns (ground truth, e.g. from posesynth),
// the pose error of Eq. 8 (mean absolute wrapped joint-angle difference, degrees) is printed overall
// and per kinematic chain, and --report writes it as JSON.
//
// --bvh OUT.bvh also writes the blended poses as BVH of the model's body skeleton (its own, or the
// shipped default skeleton of its body model), one frame per row, for Blender / MotionBuilder.
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cli/numeric_option.hpp"
#include "cli/tool_main.hpp"
#include "imupose/core/error.hpp"
#include "imupose/learn/estimator.hpp"
#include "imupose/model/model_file.hpp"
#include "imupose/motion/pose_error.hpp"
#include "io/body_model_yaml.hpp"
#include "io/body_skeleton_file.hpp"
#include "io/csv_table.hpp"
#include "io/output_set.hpp"

namespace {

namespace cli = imupose::cli;
namespace fs = std::filesystem;
using imupose::io::format_double;

// The chain of each of the model's outputs, from the shipped body model whose dofs the model's joint
// names are; empty when none is (a CSV-trained model with other targets: only the overall error).
std::vector<imupose::Chain> output_chains(const imupose::Model& model) {
  const auto& names = model.metadata.joint_names;
  std::error_code ec;
  const fs::path dir = imupose::io::default_body_model_dir();
  if (names.empty() || !fs::is_directory(dir, ec)) return {};
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().extension() != ".yaml") continue;
    try {
      const imupose::BodyModel body = imupose::io::load_body_model(entry.path().string());
      if (body.dof_names() == names) return body.dof_chains();
    } catch (const imupose::Error&) {
      continue;  // a malformed file in the folder is not this run's business
    }
  }
  return {};
}

// Eq. 8 of the predictions against the input's y: columns, printed and as JSON; nullopt when the
// input has none of the model's targets.
std::optional<nlohmann::json> score(const imupose::Model& model, const imupose::io::TabularData& data,
                                    const Eigen::MatrixXd& predicted, const std::string& csv_path) {
  const auto& names = model.metadata.joint_names;
  if (data.y.cols() == 0 || names.empty()) return std::nullopt;
  Eigen::MatrixXd truth(data.y.rows(), static_cast<Eigen::Index>(names.size()));
  std::string missing;
  for (std::size_t j = 0; j < names.size(); ++j) {
    const auto it = std::find(data.target_names.begin(), data.target_names.end(), names[j]);
    if (it == data.target_names.end()) {
      missing += (missing.empty() ? "" : ", ") + ("y:" + names[j]);
      continue;
    }
    truth.col(static_cast<Eigen::Index>(j)) = data.y.col(it - data.target_names.begin());
  }
  if (!missing.empty())
    throw imupose::FormatError(csv_path +
                               ":1: the file has y: columns but not all of the model's, so the "
                               "predictions cannot be scored; missing: " +
                               missing);
  nlohmann::json j;
  j["frames"] = truth.rows();
  j["metric"] = "Eq. 8: mean absolute wrapped joint-angle difference [deg]";
  const std::vector<imupose::Chain> chains = output_chains(model);
  std::cerr << "posepredict: Eq. 8 pose error over " << truth.rows() << " frames: ";
  if (chains.empty()) {
    j["overall_deg"] = imupose::mean_pose_error_deg(predicted, truth);
    std::cerr << "overall " << j["overall_deg"].get<double>() << " deg\n";
    return j;
  }
  const imupose::PoseErrorReport rep = imupose::pose_error(predicted, truth, chains);
  j["overall_deg"] = rep.mean_deg;
  std::cerr << "overall " << rep.mean_deg << " deg";
  for (int c = 0; c < 5; ++c) {
    const auto chain = static_cast<imupose::Chain>(c);
    if (std::isnan(rep.chain(chain))) continue;
    j["chains_deg"][std::string(imupose::chain_name(chain))] = rep.chain(chain);
    std::cerr << ", " << imupose::chain_name(chain) << " " << rep.chain(chain);
  }
  std::cerr << " deg\n";
  for (std::size_t d = 0; d < names.size(); ++d)
    j["dofs_deg"][names[d]] = rep.per_dof_deg(static_cast<Eigen::Index>(d));
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "posepredict: predict joint angles from sensor features with a trained imupose model.\n"
      "Input CSV: the model's x:<feature> columns (any order, extra columns ignored), optional 'sequence'\n"
      "(restarts the activity window) and 'activity' (used by --oracle). Output CSV: y:<joint> columns\n"
      "in the model's order (radians), plus var / class / window_class / w:<activity> as applicable."};
  std::string model_path;
  std::string csv_path;
  std::string out_path;
  std::string report_path;
  bool variance = false;
  bool shared_variance = false;
  std::string activity;
  bool oracle = false;
  std::string bvh_path;
  std::optional<double> frame_time;
  app.add_option("--model", model_path, "model file written by posetrain")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--csv", csv_path, "input CSV with the model's x: columns")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_path, "output CSV (written atomically, with --report)")->required();
  app.add_option("--report", report_path,
                 "with y: columns in the input: write the Eq. 8 pose error (overall, per chain, per joint) "
                 "as JSON here");
  app.add_flag("--variance", variance,
               "add the predictive variance (radians squared): columns var:<joint> when the model has "
               "per-joint factors, else one column 'var'");
  app.add_flag("--shared-variance", shared_variance,
               "with --variance: the one shared column 'var' even when the model has per-joint factors "
               "(the output of models trained before them)");
  auto* act = app.add_option("--activity", activity,
                             "known activity: use this activity's GP for every row (no classifier)");
  app.add_flag("--oracle", oracle,
               "use the input's 'activity' column as the activity of each row (no classifier)")
      ->excludes(act);
  app.add_option("--bvh", bvh_path,
                 "also write the predicted poses as BVH of the model's body skeleton (with --out, all or "
                 "nothing)");
  cli::add_real(app, "--frame-time", frame_time, {1e-4, 10.0, "s"}, {"model", "1 / the model's sample rate"},
                "seconds per input row, for --bvh;");
  cli::standard_options(app, "posepredict");
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;

  return cli::run_tool("posepredict", [&] {
    imupose::io::OutputSet outputs;
    outputs.add_input("--model", model_path);
    outputs.add_input("--csv", csv_path);
    outputs.add_file("--out", out_path);
    if (!report_path.empty()) outputs.add_file("--report", report_path);
    if (!bvh_path.empty()) outputs.add_file("--bvh", bvh_path);
    const imupose::Model model = imupose::load_model(model_path);
    const auto data = imupose::io::to_tabular(imupose::io::read_csv(csv_path), false);
    if (!report_path.empty() && (data.y.cols() == 0 || model.metadata.joint_names.empty()))
      throw imupose::InvalidArgument("--report: " + csv_path +
                                     " has no y: columns (ground truth) to score the predictions against");
    std::vector<std::string> feature_names = model.metadata.feature_names;
    Eigen::MatrixXd x;
    if (feature_names.empty()) {
      // A model without feature names takes the x: columns in file order.
      if (data.x.cols() != model.input_dim())
        throw imupose::FormatError(csv_path + ":1: " + std::to_string(data.x.cols()) +
                                   " x: columns, the model expects " + std::to_string(model.input_dim()));
      x = data.x;
    } else {
      x = imupose::io::select_features(data, feature_names, csv_path);
    }
    if (oracle && !data.has_activity)
      throw imupose::FormatError(csv_path + ":1: --oracle needs an 'activity' column");
    if (!activity.empty() && model.find(activity) == nullptr) {
      std::string known;
      for (const auto& a : model.activities) known += (known.empty() ? "" : ", ") + a.activity;
      throw imupose::InvalidArgument("--activity '" + activity +
                                     "' is not in the model (activities: " + known + ")");
    }

    std::optional<imupose::BodySkeleton> body;
    double bvh_frame_time = frame_time.value_or(0.0);
    if (!bvh_path.empty()) {
      body = imupose::io::model_body(model);
      if (!body)
        throw imupose::InvalidArgument(model_path +
                                       ": --bvh needs a body skeleton; the model has none and body model '" +
                                       model.metadata.body_model + "' has no shipped skeleton");
      if (!frame_time && model.metadata.sample_rate_hz > 0)
        bvh_frame_time = 1.0 / model.metadata.sample_rate_hz;
      if (bvh_frame_time == 0.0)
        throw imupose::InvalidArgument(model_path +
                                       ": the model records no sample rate: give --frame-time for --bvh");
    }

    std::vector<std::string> header;
    if (data.has_sequence) header.emplace_back("sequence");
    for (Eigen::Index j = 0; j < model.output_dim(); ++j)
      header.push_back("y:" + (model.metadata.joint_names.empty()
                                   ? "out" + std::to_string(j)
                                   : model.metadata.joint_names[static_cast<std::size_t>(j)]));
    const bool per_joint = variance && !shared_variance && model.uncertainty.has_value();
    if (per_joint) {
      for (Eigen::Index j = 0; j < model.output_dim(); ++j)
        header.push_back("var:" + (model.metadata.joint_names.empty()
                                       ? "out" + std::to_string(j)
                                       : model.metadata.joint_names[static_cast<std::size_t>(j)]));
    } else if (variance) {
      header.emplace_back("var");
    }
    auto push_variance = [&](std::vector<std::string>& row, const Eigen::VectorXd& v) {
      for (Eigen::Index j = 0; j < v.size(); ++j) row.push_back(format_double(v(j)));
    };

    std::vector<std::vector<std::string>> rows;
    rows.reserve(static_cast<std::size_t>(x.rows()));
    Eigen::MatrixXd predicted(x.rows(), model.output_dim());
    const bool streaming = activity.empty() && !oracle;
    if (streaming) {
      if (model.activities.size() > 1 && !model.classifier)
        throw imupose::InvalidArgument(model_path + ": " + std::to_string(model.activities.size()) +
                                       " activities but no classifier: give --activity or --oracle");
      imupose::EstimatorOptions eo;
      eo.variance = variance;
      eo.joint_variance = per_joint;
      imupose::Estimator est(model, eo);
      const bool classified = model.classifier.has_value();
      if (classified) {
        header.emplace_back("class");
        header.emplace_back("window_class");
        for (const auto& name : est.activity_names()) header.push_back("w:" + name);
      }
      // The frame period for a time-defined window: from the model's rate when known.
      const double rate = model.metadata.sample_rate_hz > 0 ? model.metadata.sample_rate_hz : 0.0;
      for (Eigen::Index r = 0; r < x.rows(); ++r) {
        const auto ri = static_cast<std::size_t>(r);
        if (r > 0 && data.has_sequence && data.sequence[ri] != data.sequence[ri - 1]) est.reset();
        const auto utime = rate > 0 ? static_cast<std::int64_t>(static_cast<double>(r) * 1e6 / rate) : r;
        if (!est.update(x.row(r).transpose(), utime))
          throw imupose::InvalidArgument(csv_path + ": row " + std::to_string(r + 1) +
                                         " rejected by the estimator");
        std::vector<std::string> row;
        if (data.has_sequence) row.push_back(data.sequence[ri]);
        predicted.row(r) = est.mean().transpose();
        for (Eigen::Index j = 0; j < est.mean().size(); ++j) row.push_back(format_double(est.mean()(j)));
        if (per_joint)
          push_variance(row, est.joint_variance());
        else if (variance)
          row.push_back(format_double(est.variance()));
        if (classified) {
          row.push_back(est.activity_names()[static_cast<std::size_t>(est.frame_class())]);
          row.push_back(est.activity_names()[static_cast<std::size_t>(est.window_class())]);
          for (Eigen::Index k = 0; k < est.weights().size(); ++k)
            row.push_back(format_double(est.weights()(k)));
        }
        rows.push_back(std::move(row));
      }
    } else {
      // One scratch per activity, built once: it holds the model's packed copy for the frame path.
      std::map<const imupose::GpModel*, imupose::GpScratch> scratches;
      Eigen::VectorXd mean(model.output_dim());
      for (Eigen::Index r = 0; r < x.rows(); ++r) {
        const auto ri = static_cast<std::size_t>(r);
        const std::string& a = oracle ? data.activity[ri] : activity;
        const imupose::GpModel* gp = model.find(a);
        if (gp == nullptr)
          throw imupose::FormatError(csv_path + ": row " + std::to_string(r + 1) + ": activity '" + a +
                                     "' is not in the model");
        imupose::detail::check_prediction_input(*gp, x.row(r));
        auto slot = scratches.find(gp);
        if (slot == scratches.end()) slot = scratches.emplace(gp, imupose::GpScratch(*gp)).first;
        imupose::predict_frame(*gp, x.row(r).transpose(), mean, slot->second);
        predicted.row(r) = mean.transpose();
        std::vector<std::string> row;
        if (data.has_sequence) row.push_back(data.sequence[ri]);
        for (Eigen::Index j = 0; j < mean.size(); ++j) row.push_back(format_double(mean(j)));
        if (variance) {
          const double shared = imupose::predict_variance(*gp, x.row(r))(0);
          if (per_joint)
            push_variance(row, shared * model.uncertainty->at(a).factor());
          else
            row.push_back(format_double(shared));
        }
        rows.push_back(std::move(row));
      }
    }
    const std::optional<nlohmann::json> scores = score(model, data, predicted, csv_path);
    outputs.stage_with(out_path,
                       [&](const std::string& tmp) { imupose::io::write_csv_atomic(tmp, header, rows); });
    if (!report_path.empty()) {
      nlohmann::json j = *scores;
      j["model"] = model_path;
      j["csv"] = csv_path;
      outputs.stage(report_path, j.dump(2) + "\n");
    }
    if (body)
      outputs.stage_with(bvh_path, [&](const std::string& tmp) {
        imupose::io::write_body_bvh(tmp, *body, predicted, bvh_frame_time);
      });
    outputs.commit();
    std::cerr << "posepredict: " << rows.size() << " rows written to " << out_path << "\n";
    if (body)
      std::cerr << "posepredict: " << predicted.rows() << " BVH frames (" << bvh_frame_time
                << " s each) written to " << bvh_path << "\n";
    return cli::kExitOk;
  });
}
