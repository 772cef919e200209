// imupose_make_test_model: writes a real model file built through the library API (test_model.hpp)
// for soak tests and demos without a trained model: N activities x M training frames, 4 sites,
// gravity features, 35 joints, synthetic smooth sensor tracks. Not a model of any person.
#include <CLI/CLI.hpp>

#include <cmath>
#include <iostream>

#include "support/test_model.hpp"

int main(int argc, char** argv) {
  CLI::App app{"imupose_make_test_model: write a synthetic test model file (library API, no training data)"};
  std::string out;
  int activities = 6;
  int m = 500;
  app.add_option("output", out, "model file to write")->required();
  app.add_option("--activities", activities, "activity GPs (>= 1; an SVM when >= 2)")->capture_default_str();
  app.add_option("--frames", m, "training frames per activity (M)")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    const std::vector<Eigen::MatrixX3d> tracks = imupose::e2e::synthetic_tracks(4000);
    imupose::e2e::TestModelSpec spec;
    spec.sites = {"left_wrist", "right_wrist", "left_shin", "right_shin"};
    spec.activities = activities;
    spec.frames_per_activity = m;
    imupose::save_model(imupose::e2e::make_test_model(tracks, spec), out);
    std::cout << out << ": " << activities << " activities x " << m << " frames\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "imupose_make_test_model: " << e.what() << "\n";
    return 2;
  }
}
