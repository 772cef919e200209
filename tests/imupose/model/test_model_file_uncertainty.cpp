// The model file's per-joint uncertainty section (kind 6, model/detail/model_file_sections.hpp): the
// codec on its own (bit-identical round trip, every truncation and corrupt field a FormatError with its
// absolute offset), inside a whole file (written optional, read back, files without it load and give
// the shared variance, older readers skip it), and corrupt files. With IMUPOSE_WRITE_MODEL_CORPUS=<folder>
// the corrupt files are also written there (committed in tests/fuzz/corpus/model_file/ as
// uncertainty_*.imp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "imupose/learn/estimator.hpp"
#include "imupose/model/detail/model_file_sections.hpp"
#include "imupose/model/model_file.hpp"
#include "support/model_file_corruptions.hpp"
#include "support/section_codec_checks.hpp"

namespace imupose {
namespace {

using testing::Bytes;
using testing::fix_checksums;
using ::testing::HasSubstr;
using testing::put_u32;
using testing::sections_of;

// Factors for small_test_model()'s three GPs (4 outputs each), in an order other than the GPs'.
JointUncertainty small_uncertainty() {
  JointUncertainty u;
  const char* names[] = {"run", "walk", "jump"};
  for (int a = 0; a < 3; ++a) {
    JointVarianceScale s;
    s.activity = names[a];
    s.signal_scale = Eigen::Vector4d(0.5 + a, 1.25, 2.0, 0.125);
    s.calibration = Eigen::Vector4d(1.5, 0.75 + a, 1.0, 3.0);
    u.activities.push_back(s);
  }
  u.low_confidence_sigma = 0.0625;
  u.low_confidence_quantile = 0.99;
  return u;
}

Model model_with_uncertainty() {
  Model m = testing::small_test_model();
  m.uncertainty = small_uncertainty();
  return m;
}

Bytes encode_payload(const JointUncertainty& u) {
  return testing::encoded(u, detail::encode_uncertainty);
}
JointUncertainty decode_payload(const Bytes& bytes) {
  return testing::decoded(bytes, "uncertainty section", 300, detail::decode_uncertainty);
}

void expect_same(const JointUncertainty& a, const JointUncertainty& b) {
  ASSERT_EQ(a.activities.size(), b.activities.size());
  for (std::size_t i = 0; i < a.activities.size(); ++i) {
    EXPECT_EQ(a.activities[i].activity, b.activities[i].activity);
    EXPECT_EQ(a.activities[i].signal_scale, b.activities[i].signal_scale);
    EXPECT_EQ(a.activities[i].calibration, b.activities[i].calibration);
  }
  EXPECT_EQ(a.low_confidence_sigma, b.low_confidence_sigma);
  EXPECT_EQ(a.low_confidence_quantile, b.low_confidence_quantile);
}

TEST(UncertaintySectionCodec, RoundTripIsBitIdentical) {
  const Bytes bytes = encode_payload(small_uncertainty());
  // version, reserved, N, D, threshold, quantile, then 3 × (4 + 3 + 4 + 8 × 8) (names of 3 and 4 chars)
  EXPECT_EQ(bytes.size(), 2U + 2 + 4 + 4 + 8 + 8 + (4 + 3 + 64) + (4 + 4 + 64) + (4 + 4 + 64));
  const JointUncertainty back = decode_payload(bytes);
  expect_same(back, small_uncertainty());
  EXPECT_EQ(encode_payload(back), bytes);
}

TEST(UncertaintySectionCodec, EveryTruncationIsAFormatError) {
  testing::expect_every_truncation_fails(encode_payload(small_uncertainty()), decode_payload);
}

TEST(UncertaintySectionCodec, CorruptFieldsAreRejectedWithOffsets) {
  const Bytes good = encode_payload(small_uncertainty());
  auto expect = [](const Bytes& b, const std::string& what) {
    testing::expect_decode_error(decode_payload, b, what, "uncertainty section at byte");
  };
  // Layout: version @0, reserved @2, N @4, D @8, threshold @12, quantile @20, activity 0 @28: name "run"
  // (4 + 3), signal scales @35, calibration @67.
  auto patched = [&good](std::size_t at, std::initializer_list<std::uint8_t> bytes) {
    return testing::patched(good, at, bytes);
  };
  expect(patched(0, {2}), "at byte 300: uncertainty payload version 2 is not supported");
  expect(patched(2, {1}), "at byte 302: reserved field is not zero");
  expect(patched(4, {0}), "at byte 304: activity count 0 or output count 4 out of range");
  expect(patched(4, {0xff, 0xff, 0, 0}), "at byte 304: counts N=65535 D=4 need more bytes");
  expect(patched(8, {0xff, 0xff, 0xff, 0x0f}), "at byte 304: counts N=3 D=268435455 need more bytes");
  expect(patched(12 + 7, {0xbf}), "at byte 312: low-confidence threshold must be >= 0");
  expect(patched(20 + 6, {0xf0, 0x3f}),
         "at byte 312: low-confidence threshold must be >= 0 and its quantile");
  expect(patched(28, {0, 0, 0, 0}), "activity name is empty");
  expect(patched(35 + 7, {0xbf}), "at byte 335: variance factor of 'run' is not positive");
  expect(patched(67 + 6, {0xf8, 0x7f}), "at byte 367: variance factor is not finite");
}

TEST(ModelFileUncertainty, WrittenOptionalAndReadBack) {
  const Model m = model_with_uncertainty();
  const Bytes bytes = model_to_bytes(m);
  bool found = false;
  for (const auto& s : sections_of(bytes)) {
    if (s.kind != static_cast<std::uint32_t>(SectionKind::kUncertainty)) continue;
    found = true;
    EXPECT_EQ(testing::get_u32(bytes, s.entry + 4), 0U) << "the uncertainty section is optional";
  }
  EXPECT_TRUE(found);
  const Model back = model_from_bytes(bytes);
  ASSERT_TRUE(back.uncertainty.has_value());
  expect_same(*back.uncertainty, *m.uncertainty);
  EXPECT_EQ(model_to_bytes(back), bytes);
}

// Without the section (an older file, or an older reader that skips kind 6) the Estimator gives the
// shared variance, bit for bit what it gave before; with it, s_j times the shared one per joint.
TEST(ModelFileUncertainty, OldFilesLoadAndGiveTheSharedVariance) {
  const std::filesystem::path valid =
      std::filesystem::path(IMUPOSE_SOURCE_DIR) / "tests/fuzz/corpus/model_file/valid.imp";
  const Model old = load_model(valid.string());
  EXPECT_FALSE(old.uncertainty.has_value());
  EstimatorOptions on;
  on.variance = true;
  Estimator old_est({old.activities.front()}, std::nullopt, {}, on, old.uncertainty);
  EXPECT_FALSE(old_est.has_joint_variance());

  Bytes b = model_to_bytes(model_with_uncertainty());
  for (const auto& s : sections_of(b))
    if (s.kind == static_cast<std::uint32_t>(SectionKind::kUncertainty)) put_u32(b, s.entry, 78);
  fix_checksums(b);
  const Model skipped = model_from_bytes(b);
  EXPECT_FALSE(skipped.uncertainty.has_value());
  ASSERT_EQ(skipped.unknown_sections.size(), 1U);
  EXPECT_EQ(skipped.unknown_sections[0].payload, encode_payload(small_uncertainty()));

  // One activity alone (no classifier needed): the "walk" GP with and without its factors.
  Model with = model_with_uncertainty();
  std::vector<GpModel> walk{*with.find("walk")};
  JointUncertainty u;
  u.activities = {with.uncertainty->at("walk")};
  Estimator shared(walk, std::nullopt, {}, on);
  Estimator per_joint(walk, std::nullopt, {}, on, u);
  ASSERT_TRUE(per_joint.has_joint_variance());
  const Eigen::Vector3d x(0.3, -0.8, 1.1);
  ASSERT_TRUE(shared.update(x));
  ASSERT_TRUE(per_joint.update(x));
  EXPECT_EQ(per_joint.variance(), shared.variance());
  EXPECT_EQ(per_joint.mean(), shared.mean());
  // One activity with weight 1: the mixture term vanishes and σ_j² = s_j σ².
  const Eigen::VectorXd s = u.activities[0].factor();
  for (Eigen::Index j = 0; j < 4; ++j)
    EXPECT_DOUBLE_EQ(per_joint.joint_variance()(j), s(j) * shared.variance()) << j;
}

TEST(ModelFileUncertainty, FactorsThatDoNotMatchTheGpsAreRejected) {
  Model m = model_with_uncertainty();
  m.uncertainty->activities[1].activity = "swim";
  EXPECT_THROW(model_to_bytes(m), InvalidArgument);
  m = model_with_uncertainty();
  m.uncertainty->activities.pop_back();
  EXPECT_THROW(model_to_bytes(m), InvalidArgument);
  m = model_with_uncertainty();
  m.uncertainty->activities[0].calibration = Eigen::Vector3d(1, 1, 1);
  EXPECT_THROW(model_to_bytes(m), InvalidArgument);
}

std::vector<std::pair<std::string, Bytes>> corrupt_uncertainty_files(const Bytes& good) {
  std::vector<std::pair<std::string, Bytes>> out;
  testing::SectionSpan sec{};
  for (const auto& s : sections_of(good))
    if (s.kind == static_cast<std::uint32_t>(SectionKind::kUncertainty)) sec = s;
  auto edit = [&](const std::string& name, auto&& change, bool fix = true) {
    Bytes b = good;
    change(b);
    if (fix) fix_checksums(b);
    out.emplace_back(name, std::move(b));
  };
  // Payload offsets as in CorruptFieldsAreRejectedWithOffsets.
  edit("uncertainty_version_2", [&](Bytes& b) { b[sec.offset] = 2; });
  edit("uncertainty_huge_activity_count", [&](Bytes& b) { put_u32(b, sec.offset + 4, 0xFFFFU); });
  edit("uncertainty_huge_output_count", [&](Bytes& b) { put_u32(b, sec.offset + 8, 0xFFFFFFFFU); });
  edit("uncertainty_output_count_not_D", [&](Bytes& b) {
    // D = 3 instead of 4: a valid payload (its own byte count is then short by 3·16 bytes: trailing)
    put_u32(b, sec.offset + 8, 3);
  });
  edit("uncertainty_negative_factor", [&](Bytes& b) { b[sec.offset + 35 + 7] = 0xbf; });
  edit("uncertainty_nan_factor", [&](Bytes& b) {
    const double nan = std::nan("");
    std::memcpy(&b[sec.offset + 67], &nan, 8);
  });
  edit("uncertainty_unknown_activity", [&](Bytes& b) { b[sec.offset + 32] = 'x'; });  // "run" -> "xun"
  edit(
      "uncertainty_bad_crc", [&](Bytes& b) { b[sec.offset + sec.size / 2] ^= 0x20U; }, false);
  return out;
}

TEST(ModelFileUncertainty, CorruptUncertaintySectionsAreFormatErrors) {
  const Bytes good = model_to_bytes(model_with_uncertainty());
  const auto variants = corrupt_uncertainty_files(good);
  testing::expect_corrupt_files_rejected(variants, {"(uncertainty)", "inconsistent contents"});
  EXPECT_EQ(variants.size(), 8U);
}

}  // namespace
}  // namespace imupose
