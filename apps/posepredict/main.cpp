// posepredict: applies a trained model to the x: columns of a CSV and writes the predicted joint angles.
//
// Rows are one time-ordered stream: the activity window (paper Eq. 7) runs across rows and restarts
// where the `sequence` column changes. Output columns, in this order: `sequence` (when the input has
// it), the blended pose `y:<joint>` in the model's order, `var` (with --variance: the blended
// predictive variance, Eq. 4), and with a classifier `class` (the frame's SVM class), `window_class`
// (argmax of the window) and `w:<activity>` (the window weights).
//
// --bvh OUT.bvh also writes the blended poses as BVH of the model's body skeleton (its own, or the
// shipped default skeleton of its body model), one frame per row, for Blender / MotionBuilder.
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/learn/estimator.hpp"
#include "imupose/model/model_file.hpp"
#include "io/body_skeleton_file.hpp"
#include "io/csv_table.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;

using imupose::io::format_double;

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
  bool variance = false;
  std::string activity;
  bool oracle = false;
  std::string bvh_path;
  double frame_time = 0.0;
  app.add_option("--model", model_path, "model file written by posetrain")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--csv", csv_path, "input CSV with the model's x: columns")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_path, "output CSV (written atomically)")->required();
  app.add_flag("--variance", variance, "add the predictive variance column 'var' (radians squared)");
  auto* act = app.add_option("--activity", activity,
                             "known activity: use this activity's GP for every row (no classifier)");
  app.add_flag("--oracle", oracle,
               "use the input's 'activity' column as the activity of each row (no classifier)")
      ->excludes(act);
  app.add_option("--bvh", bvh_path,
                 "also write the predicted poses as BVH of the model's body skeleton (written atomically)");
  app.add_option("--frame-time", frame_time,
                 "seconds per input row, for --bvh; 0 = 1 / the model's sample rate")
      ->default_val(0.0)
      ->check(CLI::NonNegativeNumber);
  app.set_version_flag("--version", std::string("posepredict ") + IMUPOSE_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }

  try {
    const imupose::Model model = imupose::load_model(model_path);
    const auto data = imupose::io::to_tabular(imupose::io::read_csv(csv_path), false);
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
    if (!bvh_path.empty()) {
      body = imupose::io::model_body(model);
      if (!body)
        throw imupose::InvalidArgument(model_path +
                                       ": --bvh needs a body skeleton; the model has none and body model '" +
                                       model.metadata.body_model + "' has no shipped skeleton");
      if (frame_time == 0.0 && model.metadata.sample_rate_hz > 0)
        frame_time = 1.0 / model.metadata.sample_rate_hz;
      if (frame_time == 0.0)
        throw imupose::InvalidArgument(model_path +
                                       ": the model records no sample rate: give --frame-time for --bvh");
    }
    Eigen::MatrixXd predicted(x.rows(), model.output_dim());

    std::vector<std::string> header;
    if (data.has_sequence) header.emplace_back("sequence");
    for (Eigen::Index j = 0; j < model.output_dim(); ++j)
      header.push_back("y:" + (model.metadata.joint_names.empty()
                                   ? "out" + std::to_string(j)
                                   : model.metadata.joint_names[static_cast<std::size_t>(j)]));
    if (variance) header.emplace_back("var");

    std::vector<std::vector<std::string>> rows;
    rows.reserve(static_cast<std::size_t>(x.rows()));
    const bool streaming = activity.empty() && !oracle;
    if (streaming) {
      if (model.activities.size() > 1 && !model.classifier)
        throw imupose::InvalidArgument(model_path + ": " + std::to_string(model.activities.size()) +
                                       " activities but no classifier: give --activity or --oracle");
      imupose::EstimatorOptions eo;
      eo.variance = variance;
      imupose::Estimator est(model.activities, model.classifier,
                             model.window.value_or(imupose::WindowSettings{}), eo);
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
        predicted.row(r) = est.mean().transpose();
        std::vector<std::string> row;
        if (data.has_sequence) row.push_back(data.sequence[ri]);
        for (Eigen::Index j = 0; j < est.mean().size(); ++j) row.push_back(format_double(est.mean()(j)));
        if (variance) row.push_back(format_double(est.variance()));
        if (classified) {
          row.push_back(est.activity_names()[static_cast<std::size_t>(est.frame_class())]);
          row.push_back(est.activity_names()[static_cast<std::size_t>(est.window_class())]);
          for (Eigen::Index k = 0; k < est.weights().size(); ++k)
            row.push_back(format_double(est.weights()(k)));
        }
        rows.push_back(std::move(row));
      }
    } else {
      for (Eigen::Index r = 0; r < x.rows(); ++r) {
        const auto ri = static_cast<std::size_t>(r);
        const std::string& a = oracle ? data.activity[ri] : activity;
        const imupose::GpModel* gp = model.find(a);
        if (gp == nullptr)
          throw imupose::FormatError(csv_path + ": row " + std::to_string(r + 1) + ": activity '" + a +
                                     "' is not in the model");
        const Eigen::VectorXd mean = imupose::predict_frame_mean(*gp, x.row(r).transpose());
        predicted.row(r) = mean.transpose();
        std::vector<std::string> row;
        if (data.has_sequence) row.push_back(data.sequence[ri]);
        for (Eigen::Index j = 0; j < mean.size(); ++j) row.push_back(format_double(mean(j)));
        if (variance) row.push_back(format_double(imupose::predict_variance(*gp, x.row(r))(0)));
        rows.push_back(std::move(row));
      }
    }
    imupose::io::write_csv_atomic(out_path, header, rows);
    std::cerr << "posepredict: " << rows.size() << " rows written to " << out_path << "\n";
    if (body) {
      imupose::io::write_body_bvh(bvh_path, *body, predicted, frame_time);
      std::cerr << "posepredict: " << predicted.rows() << " BVH frames (" << frame_time
                << " s each) written to " << bvh_path << "\n";
    }
    return kExitOk;
  } catch (const imupose::NumericalError& e) {
    std::cerr << "posepredict: numerical failure: " << e.what() << "\n";
    return kExitInternal;
  } catch (const imupose::Error& e) {
    std::cerr << "posepredict: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "posepredict: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}
