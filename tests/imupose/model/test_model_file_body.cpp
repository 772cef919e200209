// The model file's body-skeleton section (kind 5, model/detail/model_file_sections.hpp): the codec on
// its own (bit-identical round trip, every truncation and corrupt field a FormatError with its
// absolute offset), inside a whole file (written optional, the same body back, joint positions equal;
// files without it load; a body that does not match the outputs is rejected), and corrupt files.
// With IMUPOSE_WRITE_MODEL_CORPUS=<folder> the corrupt files are also written there (committed in
// tests/fuzz/corpus/model_file/ as body_*.imp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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
using testing::put_u64;
using testing::sections_of;

// A seven-segment body whose four dofs are small_test_model()'s outputs (lknee.rx, rknee.rx,
// lelbow.ry, spine.rz).
BodySkeleton small_body() {
  BodySkeleton b;
  b.body_model = "cmu31";
  b.up_axis = UpAxis::kY;
  auto seg = [&b](const std::string& name, int parent, Eigen::Vector3d offset) {
    b.segments.push_back({name, parent, offset, Eigen::Quaterniond::Identity(), {}});
  };
  seg("hips", -1, {0, 0, 0});
  seg("spine", 0, {0, 0.1, 0});
  seg("lthigh", 0, {0.1, -0.05, 0});
  seg("lshin", 2, {0, -0.45, 0});
  seg("rthigh", 0, {-0.1, -0.05, 0});
  seg("rshin", 4, {0, -0.45, 0});
  seg("lforearm", 1, {0.45, 0.4, 0.01});
  b.segments[6].rest_rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  b.segments[3].end_sites = {{0, -0.42, 0.05}};
  b.segments[6].end_sites = {{0.25, 0, 0}, {0.3, 0.01, 0}};
  b.joints.push_back({"lknee", Chain::kLeftLeg, 3, EulerOrder::xyz(), {{"lknee.rx", 0}}});
  b.joints.push_back({"rknee", Chain::kRightLeg, 5, EulerOrder::xyz(), {{"rknee.rx", 0}}});
  b.joints.push_back({"lelbow", Chain::kLeftArm, 6, EulerOrder::zyx(), {{"lelbow.ry", 1}}});
  b.joints.push_back({"spine", Chain::kTorso, 1, parse_euler_order("XZY"), {{"spine.rz", 1}}});
  return b;
}

Model model_with_body() {
  Model m = testing::small_test_model();
  m.body = small_body();
  return m;
}

Bytes encode_body_payload(const BodySkeleton& b) {
  detail::ByteWriter w;
  detail::encode_body(b, w);
  return w.release();
}
BodySkeleton decode_body_payload(const Bytes& bytes) {
  detail::ByteReader r(bytes.data(), bytes.size(), "body section", 200);
  return detail::decode_body(r);
}

void expect_same_body(const BodySkeleton& a, const BodySkeleton& b) {
  EXPECT_EQ(a.body_model, b.body_model);
  EXPECT_EQ(a.up_axis, b.up_axis);
  ASSERT_EQ(a.num_segments(), b.num_segments());
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    EXPECT_EQ(a.segments[i].name, b.segments[i].name);
    EXPECT_EQ(a.segments[i].parent, b.segments[i].parent);
    EXPECT_EQ(a.segments[i].offset, b.segments[i].offset);
    EXPECT_EQ(a.segments[i].rest_rotation.coeffs(), b.segments[i].rest_rotation.normalized().coeffs());
    EXPECT_EQ(a.segments[i].end_sites, b.segments[i].end_sites);
  }
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (std::size_t k = 0; k < a.joints.size(); ++k) {
    EXPECT_EQ(a.joints[k].name, b.joints[k].name);
    EXPECT_EQ(a.joints[k].chain, b.joints[k].chain);
    EXPECT_EQ(a.joints[k].segment, b.joints[k].segment);
    EXPECT_EQ(a.joints[k].order, b.joints[k].order);
  }
  EXPECT_EQ(a.dof_names(), b.dof_names());
}

TEST(BodySectionCodec, RoundTripIsBitIdentical) {
  const BodySkeleton b = small_body();
  const Bytes bytes = encode_body_payload(b);
  const BodySkeleton back = decode_body_payload(bytes);
  expect_same_body(back, b);
  EXPECT_EQ(encode_body_payload(back), bytes);
}

TEST(BodySectionCodec, EveryTruncationIsAFormatError) {
  testing::expect_every_truncation_fails(encode_body_payload(small_body()), decode_body_payload);
}

TEST(BodySectionCodec, CorruptFieldsAreRejectedWithOffsets) {
  const Bytes good = encode_body_payload(small_body());
  auto expect = [](const Bytes& b, const std::string& what) {
    testing::expect_decode_error(decode_body_payload, b, what, "body section at byte");
  };
  // Layout: name "cmu31" (4 + 5 bytes), up axis @9, reserved @10..12, S @13, J @17, segment 0 @21:
  // name "hips" (4 + 4), parent @29, offset @33, rest rotation @57, end-site count @89.
  auto patched = [&good](std::size_t at, std::initializer_list<std::uint8_t> bytes) {
    return testing::patched(good, at, bytes);
  };
  expect(patched(9, {3}), "at byte 209: up axis 3 is not 1 (Y) or 2 (Z)");
  expect(patched(10, {1}), "at byte 210: reserved field is not zero");
  expect(patched(13, {0, 0, 0, 0}), "at byte 213: segment count 0 impossible");
  expect(patched(13, {0xff, 0xff, 0, 0}), "segment count 65535 impossible");
  expect(patched(17, {8, 0, 0, 0}), "at byte 217: joint count 8 impossible for 7 segments");
  expect(patched(29, {0, 0, 0, 0}),
         "invalid body skeleton: segment 0 'hips': the first segment must be the root");
  expect(patched(33 + 6, {0xf8, 0x7f}), "at byte 233: segment offset is not finite");
  expect(patched(57 + 7, {0x40}), "at byte 257: rest rotation of segment 0 is not a unit quaternion");
  expect(patched(89, {0xff, 0xff, 0xff, 0xff}), "at byte 289: end-site count 4294967295 impossible");
  Bytes longer(good);
  longer.push_back(0);
  EXPECT_NO_THROW(decode_body_payload(longer));  // the container reports trailing bytes (below)
}

TEST(ModelFileBody, WrittenOptionalAndReadBack) {
  const Model m = model_with_body();
  const Bytes bytes = model_to_bytes(m);
  bool found = false;
  for (const auto& s : sections_of(bytes)) {
    if (s.kind != static_cast<std::uint32_t>(SectionKind::kBody)) continue;
    found = true;
    EXPECT_EQ(testing::get_u32(bytes, s.entry + 4), 0U) << "the body section is optional";
  }
  EXPECT_TRUE(found);
  const Model back = model_from_bytes(bytes);
  ASSERT_TRUE(back.body.has_value());
  expect_same_body(*back.body, *m.body);
  const Eigen::Vector4d angles(0.4, -0.2, 1.1, 0.3);
  EXPECT_EQ(BodyKinematics(*back.body).compute(angles).position,
            BodyKinematics(*m.body).compute(angles).position);
  EXPECT_EQ(model_to_bytes(back), bytes);
}

TEST(ModelFileBody, FilesWithoutItStillLoadAndReadersThatPredateItSkipIt) {
  const Model plain = model_from_bytes(model_to_bytes(testing::small_test_model()));
  EXPECT_FALSE(plain.body.has_value());
  const std::filesystem::path valid =
      std::filesystem::path(IMUPOSE_SOURCE_DIR) / "tests/fuzz/corpus/model_file/valid.imp";
  EXPECT_FALSE(load_model(valid.string()).body.has_value());
  // An older reader sees kind 5 as an unknown optional kind: simulated with an unassigned kind number.
  Bytes b = model_to_bytes(model_with_body());
  for (const auto& s : sections_of(b))
    if (s.kind == static_cast<std::uint32_t>(SectionKind::kBody)) put_u32(b, s.entry, 77);
  fix_checksums(b);
  const Model skipped = model_from_bytes(b);
  EXPECT_FALSE(skipped.body.has_value());
  ASSERT_EQ(skipped.unknown_sections.size(), 1U);
  EXPECT_EQ(skipped.unknown_sections[0].payload, encode_body_payload(small_body()));
}

TEST(ModelFileBody, ABodyThatDoesNotMatchTheOutputsIsRejected) {
  Model m = model_with_body();
  m.body->joints[0].dofs[0].name = "lknee.ry";
  EXPECT_THROW(model_to_bytes(m), InvalidArgument);
  m = model_with_body();
  m.body->joints.pop_back();
  EXPECT_THROW(model_to_bytes(m), InvalidArgument);
}

std::vector<std::pair<std::string, Bytes>> corrupt_body_files(const Bytes& good) {
  std::vector<std::pair<std::string, Bytes>> out;
  testing::SectionSpan body{};
  for (const auto& s : sections_of(good))
    if (s.kind == static_cast<std::uint32_t>(SectionKind::kBody)) body = s;
  auto edit = [&](const std::string& name, auto&& change, bool fix = true) {
    Bytes b = good;
    change(b);
    if (fix) fix_checksums(b);
    out.emplace_back(name, std::move(b));
  };
  // Payload offsets as in CorruptFieldsAreRejectedWithOffsets.
  edit("body_up_axis_3", [&](Bytes& b) { b[body.offset + 9] = 3; });
  edit("body_huge_segment_count", [&](Bytes& b) { put_u32(b, body.offset + 13, 0xFFFFFFFFU); });
  edit("body_joint_count_above_segments", [&](Bytes& b) { put_u32(b, body.offset + 17, 8); });
  edit("body_root_with_parent", [&](Bytes& b) { put_u32(b, body.offset + 29, 0); });
  edit("body_nan_offset", [&](Bytes& b) {
    const double nan = std::nan("");
    std::memcpy(&b[body.offset + 33], &nan, 8);
  });
  edit("body_huge_end_site_count", [&](Bytes& b) { put_u32(b, body.offset + 89, 0x10000000U); });
  edit("body_dofs_do_not_match_outputs", [&](Bytes& b) {
    // last dof name "spine.rz" -> "spine.rq": the body is valid, the model is not
    b[body.offset + body.size - 4 - 1] = 'q';
  });
  edit("body_gp_relabelled_as_body", [&](Bytes& b) {
    // the test model has metadata, 3 GPs, body: relabel GP 2 as a body section
    put_u32(b, sections_of(b)[3].entry, 5);
  });
  edit("body_trailing_byte", [&](Bytes& b) {
    for (const auto& s : sections_of(b))
      if (s.kind == 5) put_u64(b, s.entry + 16, s.size + 1);
    b.push_back(0);
    put_u64(b, 16, b.size());
  });
  edit(
      "body_bad_crc", [&](Bytes& b) { b[body.offset + body.size / 2] ^= 0x20U; }, false);
  return out;
}

TEST(ModelFileBody, CorruptBodySectionsAreFormatErrors) {
  const Bytes good = model_to_bytes(model_with_body());
  const auto variants = corrupt_body_files(good);
  testing::expect_corrupt_files_rejected(variants, {"(body)", "inconsistent contents", "(gp)"});
  EXPECT_EQ(variants.size(), 10U);
}

}  // namespace
}  // namespace imupose
