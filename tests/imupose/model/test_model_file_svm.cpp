// Model file with the SVM classifier (section kind 3) and window settings (kind 4): round trip drives
// an Estimator bit-identically; corrupt SVM/window sections are FormatErrors naming the section. With
// IMUPOSE_WRITE_MODEL_CORPUS=<folder> the corrupt files are also written there (they are committed in
// tests/fuzz/corpus/model_file/ as svm_*.imp / window_*.imp).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "imupose/learn/estimator.hpp"
#include "imupose/learn/svm_training.hpp"
#include "imupose/model/model_file.hpp"
#include "support/model_file_corruptions.hpp"
#include "support/svm_test_support.hpp"

namespace imupose {
namespace {

using testing::Bytes;
using testing::fix_checksums;
using testing::put_u32;
using testing::put_u64;
using testing::sections_of;

Model model_with_classifier() {
  Model m = testing::small_test_model();  // GPs walk, run, jump with d = 3
  const auto data = test::make_clusters(3, 25, 3, 0.7, 31);
  OneVsAllOptions o;
  o.c = 5;
  o.gamma = 0.4;
  m.classifier = train_one_vs_all(data.x, data.label, {"jump", "walk", "run"}, o);
  m.classifier->standardizer = Standardizer::fit(data.x);
  m.classifier->platt_a = Eigen::Vector3d(-1.5, -2.0, -1.0);
  m.classifier->platt_b = Eigen::Vector3d(0.1, 0.0, -0.1);
  WindowSettings w;
  w.mode = WindowMode::kHmm;
  w.hmm_stay = 0.95;
  m.window = w;
  return m;
}

testing::SectionSpan section(const Bytes& b, SectionKind kind) {
  for (const auto& s : sections_of(b))
    if (s.kind == static_cast<std::uint32_t>(kind)) return s;
  ADD_FAILURE() << "no section of kind " << static_cast<int>(kind);
  return {};
}

void put_f64(Bytes& b, std::size_t at, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  put_u64(b, at, bits);
}

TEST(ModelFileSvm, RoundTripDrivesTheEstimatorBitIdentically) {
  const Model m = model_with_classifier();
  const Bytes bytes = model_to_bytes(m);
  const Model l = model_from_bytes(bytes, "svm-round-trip");
  ASSERT_TRUE(l.classifier.has_value());
  ASSERT_TRUE(l.window.has_value());
  EXPECT_EQ(l.classifier->class_names, m.classifier->class_names);
  EXPECT_EQ(l.classifier->support_vectors, m.classifier->support_vectors);
  EXPECT_EQ(l.classifier->coefficients, m.classifier->coefficients);
  EXPECT_EQ(l.classifier->bias, m.classifier->bias);
  EXPECT_EQ(l.classifier->platt_a, m.classifier->platt_a);
  EXPECT_EQ(l.classifier->standardizer.mean, m.classifier->standardizer.mean);
  EXPECT_EQ(l.window->mode, WindowMode::kHmm);
  EXPECT_EQ(l.window->hmm_stay, 0.95);
  EXPECT_EQ(model_to_bytes(l), bytes);  // fixed point
  Estimator a(m);
  Estimator b(l);
  const auto probe = test::make_clusters(3, 10, 3, 1.0, 5);
  for (Eigen::Index t = 0; t < probe.x.rows(); ++t) {
    ASSERT_TRUE(a.update(probe.x.row(t).transpose()));
    ASSERT_TRUE(b.update(probe.x.row(t).transpose()));
    ASSERT_EQ(a.mean(), b.mean());
    ASSERT_EQ(a.weights(), b.weights());
    ASSERT_EQ(a.frame_class(), b.frame_class());
  }
  // Files without the new sections still load (single-activity model without classifier).
  Model plain = testing::small_test_model();
  plain.activities.resize(1);
  const Model lp = model_from_bytes(model_to_bytes(plain));
  EXPECT_FALSE(lp.classifier.has_value());
  EXPECT_FALSE(lp.window.has_value());
  Estimator single(lp);
  EXPECT_TRUE(single.update(Eigen::Vector3d(0.1, 0.2, 0.3)));
}

TEST(ModelFileSvm, InconsistentClassifierCannotBeSaved) {
  Model m = model_with_classifier();
  m.classifier->class_names[0] = "swim";
  EXPECT_THROW(model_to_bytes(m), InvalidArgument);
  m = model_with_classifier();
  m.activities.pop_back();
  EXPECT_THROW(model_to_bytes(m), InvalidArgument);
}

std::vector<std::pair<std::string, Bytes>> corrupt_svm_files(const Bytes& good) {
  std::vector<std::pair<std::string, Bytes>> out;
  const auto svm = section(good, SectionKind::kSvm);
  const auto win = section(good, SectionKind::kWindow);
  auto edit = [&](const std::string& name, auto&& change, bool fix = true) {
    Bytes b = good;
    change(b);
    if (fix) fix_checksums(b);
    out.emplace_back(name, std::move(b));
  };
  // SVM payload layout: N @0, d @4, S @8, flags @12/13, reserved @14, gamma @16, C @24, names @32.
  edit("svm_class_count_1", [&](Bytes& b) { put_u32(b, svm.offset, 1); });
  edit("svm_huge_support_vector_count", [&](Bytes& b) { put_u32(b, svm.offset + 8, 0xFFFFFFFFU); });
  edit("svm_feature_count_mismatch", [&](Bytes& b) { put_u32(b, svm.offset + 4, 2); });
  edit("svm_reserved_nonzero", [&](Bytes& b) { b[svm.offset + 14] = 1; });
  edit("svm_gamma_zero", [&](Bytes& b) { put_f64(b, svm.offset + 16, 0.0); });
  edit("svm_gamma_nan", [&](Bytes& b) { put_f64(b, svm.offset + 16, std::nan("")); });
  edit("svm_nan_coefficient", [&](Bytes& b) { put_f64(b, svm.offset + svm.size - 8U * 12U, std::nan("")); });
  edit("svm_unknown_class_name", [&](Bytes& b) {
    // first name "jump" -> "jumq": not an activity of the model (consistency check after loading)
    b[svm.offset + 32 + 4 + 3] = 'q';
  });
  edit("svm_payload_one_byte_short", [&](Bytes& b) {
    for (const auto& s : sections_of(b))
      if (s.kind == 3) put_u64(b, s.entry + 16, s.size - 1);
  });
  edit(
      "svm_bad_crc", [&](Bytes& b) { b[svm.offset + svm.size / 2] ^= 0x20U; }, false);
  // Window payload layout: mode @0, probability @1, reserved @2, frames @4, seconds @8, ...
  edit("window_mode_9", [&](Bytes& b) { b[win.offset] = 9; });
  edit("window_frames_zero", [&](Bytes& b) { put_u32(b, win.offset + 4, 0); });
  edit("window_seconds_nan", [&](Bytes& b) { put_f64(b, win.offset + 8, std::nan("")); });
  edit("window_stay_one", [&](Bytes& b) { put_f64(b, win.offset + 24, 1.0); });
  edit("window_payload_short", [&](Bytes& b) {
    for (const auto& s : sections_of(b))
      if (s.kind == 4) put_u64(b, s.entry + 16, s.size - 8);
  });
  edit("window_optional_flag_still_parsed", [&](Bytes& b) {
    // A known kind is decoded whatever its flags say: clearing "required" must not skip validation.
    for (const auto& s : sections_of(b))
      if (s.kind == 4) put_u32(b, s.entry + 4, 0);
    b[win.offset] = 7;
  });
  return out;
}

TEST(ModelFileSvm, CorruptSvmAndWindowSectionsAreFormatErrors) {
  const Bytes good = model_to_bytes(model_with_classifier());
  ASSERT_NO_THROW(model_from_bytes(good));
  const auto variants = corrupt_svm_files(good);
  const char* dir = std::getenv("IMUPOSE_WRITE_MODEL_CORPUS");
  for (const auto& [name, bytes] : variants) {
    SCOPED_TRACE(name);
    try {
      model_from_bytes(bytes, name);
      ADD_FAILURE() << name << " was accepted";
    } catch (const FormatError& e) {
      const std::string what = e.what();
      const bool named = what.find("(svm)") != std::string::npos ||
                         what.find("(window)") != std::string::npos ||
                         what.find("inconsistent contents") != std::string::npos;
      EXPECT_TRUE(named) << what;
      EXPECT_NE(what.find("model file '" + name + "'"), std::string::npos) << what;
    }
    if (dir != nullptr) {
      std::ofstream out(std::filesystem::path(dir) / (name + ".imp"), std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
  }
  EXPECT_GE(variants.size(), 15U);
}

}  // namespace
}  // namespace imupose
