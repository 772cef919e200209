// The model file's section codecs (model/detail/model_file_sections.hpp) for the SVM classifier
// (kind 3) and the window settings (kind 4): each codec on its own (bit-identical round trip, every
// truncation and corrupt field a FormatError with its absolute offset), then inside a whole file (the
// round trip drives an Estimator bit-identically; corrupt SVM/window sections are FormatErrors naming
// the section). The metadata and GP sections are covered through whole files in test_model_file.cpp.
// With IMUPOSE_WRITE_MODEL_CORPUS=<folder> the corrupt files are also written there (they are committed
// in tests/fuzz/corpus/model_file/ as svm_*.imp / window_*.imp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include "imupose/learn/estimator.hpp"
#include "imupose/learn/svm_training.hpp"
#include "imupose/model/detail/model_file_sections.hpp"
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

// ---- SVM section codec (kind 3) on its own ----

SvmModel small_model() {
  return test::small_one_vs_all_model();
}

Bytes encode_svm_payload(const SvmModel& m) {
  detail::ByteWriter w;
  detail::encode_svm(m, w);
  return w.release();
}

SvmModel decode_svm_payload(const Bytes& bytes) {
  detail::ByteReader r(bytes.data(), bytes.size(), "SVM section", 100);
  return detail::decode_svm(r);
}

TEST(SvmSectionCodec, RoundTripIsBitIdentical) {
  SvmModel m = small_model();
  m.standardizer.enabled = true;
  m.standardizer.mean = Eigen::Vector3d(0.5, -1, 2);
  m.standardizer.scale = Eigen::Vector3d(1.5, 0.25, 3);
  m.platt_a = Eigen::VectorXd::Constant(4, -1.25);
  m.platt_b = Eigen::VectorXd::LinSpaced(4, -0.3, 0.3);
  const SvmModel back = decode_svm_payload(encode_svm_payload(m));
  EXPECT_EQ(back.class_names, m.class_names);
  EXPECT_EQ(back.gamma, m.gamma);
  EXPECT_EQ(back.c, m.c);
  EXPECT_TRUE(back.standardizer.enabled);
  EXPECT_EQ(back.support_vectors, m.support_vectors);
  EXPECT_EQ(back.coefficients, m.coefficients);
  EXPECT_EQ(back.bias, m.bias);
  EXPECT_EQ(back.platt_a, m.platt_a);
  EXPECT_EQ(back.platt_b, m.platt_b);
  SvmWorkspace w1 = m.workspace();
  SvmWorkspace w2 = back.workspace();
  Eigen::VectorXd x(3);
  x << 0.7, -0.9, 2.5;
  Eigen::VectorXd d1(4);
  Eigen::VectorXd d2(4);
  m.decision_values(x, w1, d1);
  back.decision_values(x, w2, d2);
  EXPECT_EQ(d1, d2);
  EXPECT_FALSE(decode_svm_payload(encode_svm_payload(small_model())).has_probability());
}

void expect_format_error(const Bytes& bytes, const std::string& fragment) {
  try {
    decode_svm_payload(bytes);
    ADD_FAILURE() << "no FormatError; expected '" << fragment << "'";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("SVM section at byte "), std::string::npos) << e.what();
  }
}

TEST(SvmSectionCodec, EveryTruncationIsAFormatError) {
  const auto bytes = encode_svm_payload(small_model());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_THROW(decode_svm_payload(cut), FormatError) << "length " << n;
  }
  EXPECT_NO_THROW(decode_svm_payload(bytes));
}

TEST(SvmSectionCodec, CorruptFieldsAreRejectedWithOffsets) {
  const SvmModel m = small_model();
  const auto good = encode_svm_payload(m);
  // Layout: N @0, d @4, S @8, standardised @12, probability @13, reserved @14, gamma @16, C @24,
  // class names @32 (u32 length + bytes each), then mean, scale, support vectors, ...
  auto b = good;
  put_u32(b, 0, 1);
  expect_format_error(b, "class count 1");
  b = good;
  put_u32(b, 4, 0);
  expect_format_error(b, "feature count 0");
  b = good;
  put_u32(b, 8, 0x7fffffff);
  expect_format_error(b, "need more bytes than the section holds");
  b = good;
  put_u32(b, 8, static_cast<std::uint32_t>(m.num_support_vectors() - 1));
  expect_format_error(b, "bytes after the class names");
  b = good;
  put_u32(b, 4, 2);  // d = 2 disagrees with the stored doubles
  expect_format_error(b, "bytes after the class names");
  b = good;
  b[12] = 2;
  expect_format_error(b, "standardisation flag 2");
  b = good;
  b[13] = 1;  // claims Platt parameters that are not there
  expect_format_error(b, "need more bytes than the section holds");
  b = good;
  b[14] = 1;
  expect_format_error(b, "reserved field is not zero");
  b = good;
  put_f64(b, 16, std::nan(""));
  expect_format_error(b, "gamma is not finite");
  b = good;
  put_f64(b, 16, -1.0);
  expect_format_error(b, "gamma must be > 0");
  b = good;
  put_f64(b, 24, 0.0);
  expect_format_error(b, "C must be > 0");
  // Second class name "class1" -> "class0": duplicate.
  b = good;
  b[32 + 4 + 6 + 4 + 5] = '0';
  expect_format_error(b, "is empty or not unique");
  // A NaN inside the support vectors and a non-positive scale, at offsets from the layout.
  std::size_t names_bytes = 0;
  for (const auto& s : m.class_names) names_bytes += 4 + s.size();
  const std::size_t mean_at = 32 + names_bytes;
  b = good;
  put_f64(b, mean_at + 8U * 3U + 8U, 0.0);
  expect_format_error(b, "feature scale is not positive");
  b = good;
  put_f64(b, mean_at + 8U * 6U + 8U * 5U, std::nan(""));
  try {
    decode_svm_payload(b);
    ADD_FAILURE() << "NaN support vector accepted";
  } catch (const FormatError& e) {
    // base offset 100 + position of the NaN
    EXPECT_NE(std::string(e.what()).find("at byte " + std::to_string(100 + mean_at + 48 + 40) +
                                         ": support vector is not finite"),
              std::string::npos)
        << e.what();
  }
  b = good;
  b.push_back(0);
  expect_format_error(b, "bytes after the class names");
  // Duplicate class names cannot be written either.
  SvmModel dup = m;
  dup.class_names[1] = dup.class_names[0];
  EXPECT_THROW(encode_svm_payload(dup), InvalidArgument);
}

// ---- window section codec (kind 4) on its own ----

Bytes encode_window_payload(const WindowSettings& s) {
  detail::ByteWriter w;
  detail::encode_window(s, w);
  return w.release();
}
WindowSettings decode_window_payload(const Bytes& b) {
  detail::ByteReader r(b.data(), b.size(), "window section", 40);
  return detail::decode_window(r);
}

TEST(WindowSectionCodec, RoundTripAndCorruption) {
  WindowSettings s;
  s.mode = WindowMode::kHmm;
  s.frames = 9;
  s.seconds = 0.25;
  s.probability_weighted = true;
  s.hmm_stay = 0.97;
  const WindowSettings back = decode_window_payload(encode_window_payload(s));
  EXPECT_EQ(back.mode, s.mode);
  EXPECT_EQ(back.frames, 9);
  EXPECT_EQ(back.seconds, 0.25);
  EXPECT_TRUE(back.probability_weighted);
  EXPECT_EQ(back.hmm_stay, 0.97);
  EXPECT_EQ(back.prune_below, s.prune_below);
  const auto good = encode_window_payload(s);
  for (std::size_t n = 0; n < good.size(); ++n)
    EXPECT_THROW(decode_window_payload(
                     std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n))),
                 FormatError);
  auto expect = [](const std::vector<std::uint8_t>& b, const std::string& what) {
    try {
      decode_window_payload(b);
      ADD_FAILURE() << what;
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("window section at byte"), std::string::npos) << e.what();
    }
  };
  // Copies of the good encoding with bytes replaced (layout: mode u8 @0, probability flag u8 @1,
  // reserved u16 @2, frames u32 @4, seconds f64 @8, max rate @16, stay @24, floor, confidence, prune).
  auto patched = [&good](std::size_t at, std::initializer_list<std::uint8_t> bytes) {
    std::vector<std::uint8_t> b(good);
    for (std::uint8_t v : bytes) b.at(at++) = v;
    return b;
  };
  expect(patched(0, {3}), "window mode 3");
  expect(patched(1, {7}), "probability flag 7");
  expect(patched(2, {1}), "reserved field is not zero");
  expect(patched(4, {0, 0, 0, 0}), "window frames 0");
  expect(patched(8, {0x01, 0, 0, 0, 0, 0, 0xf8, 0x7f}), "window seconds is not finite");  // a NaN
  std::vector<std::uint8_t> longer(good);
  longer.push_back(1);
  expect(longer, "payload has 57 bytes, expected 56");
  // In range for the reader but invalid: stay = 1.5.
  const double bad = 1.5;
  std::uint8_t raw[8];
  std::memcpy(raw, &bad, 8);
  expect(patched(24, {raw[0], raw[1], raw[2], raw[3], raw[4], raw[5], raw[6], raw[7]}), "hmm_stay");
}

}  // namespace
}  // namespace imupose
