#include "imupose/model/model_file.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "support/model_file_corruptions.hpp"

namespace imupose {
namespace {

using testing::Bytes;

const Model& test_model() {
  static const Model m = testing::small_test_model();
  return m;
}

std::filesystem::path temp_dir() {
  auto p = std::filesystem::temp_directory_path() / ("imupose_test_model_file_" + std::to_string(::getpid()));
  std::filesystem::create_directories(p);
  return p;
}

void expect_same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())), 0);
}

TEST(ModelFile, RoundTripKeepsEverythingAndPredictionsAreBitIdentical) {
  const Model& m = test_model();
  const std::string path = (temp_dir() / "round_trip.imp").string();
  save_model(m, path);
  const Model l = load_model(path);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp" + std::to_string(::getpid())));
  EXPECT_EQ(l.metadata.feature_names, m.metadata.feature_names);
  EXPECT_EQ(l.metadata.feature_representation, "pitch_roll");
  EXPECT_EQ(l.metadata.sensor_sites, m.metadata.sensor_sites);
  EXPECT_EQ(l.metadata.joint_names, m.metadata.joint_names);
  EXPECT_EQ(l.metadata.body_model, "cmu31");
  EXPECT_EQ(l.metadata.units, "rad");
  EXPECT_EQ(l.metadata.sample_rate_hz, 120.0);
  EXPECT_EQ(l.metadata.tool, "test_model_file");
  EXPECT_EQ(l.metadata.tool_version, "0.1.0");
  EXPECT_EQ(l.metadata.extra, m.metadata.extra);
  ASSERT_EQ(l.activities.size(), 3U);
  for (std::size_t a = 0; a < 3; ++a) {
    const GpModel& g = m.activities[a];
    const GpModel& h = l.activities[a];
    EXPECT_EQ(h.activity, g.activity);
    EXPECT_EQ(h.params.kind, g.params.kind);
    EXPECT_EQ(h.params.to_vector(), g.params.to_vector());
    EXPECT_EQ(h.input_standardizer.enabled, g.input_standardizer.enabled);
    EXPECT_EQ(h.input_standardizer.mean, g.input_standardizer.mean);
    EXPECT_EQ(h.input_standardizer.scale, g.input_standardizer.scale);
    EXPECT_EQ(h.y_mean, g.y_mean);
    EXPECT_EQ(h.x_train, g.x_train);
    EXPECT_EQ(h.weights, g.weights);
    EXPECT_EQ(h.chol_lower, g.chol_lower);
    EXPECT_EQ(h.jitter, g.jitter);
    const Eigen::MatrixXd probe = Eigen::MatrixXd::Random(7, 3);
    expect_same_bits(predict_mean(h, probe), predict_mean(g, probe));
    expect_same_bits(predict_variance(h, probe), predict_variance(g, probe));
    GpScratch sg(g), sh(h);
    Eigen::VectorXd og(4), oh(4);
    double vg = 0, vh = 1;
    ASSERT_TRUE(predict_frame(g, probe.row(0).transpose(), og, sg, &vg));
    ASSERT_TRUE(predict_frame(h, probe.row(0).transpose(), oh, sh, &vh));
    expect_same_bits(og, oh);
    EXPECT_EQ(std::memcmp(&vg, &vh, sizeof vg), 0);
  }
  // Serialisation is deterministic: load → save reproduces the bytes.
  EXPECT_EQ(model_to_bytes(l), model_to_bytes(m));
  std::filesystem::remove(path);
}

TEST(ModelFile, HeaderLayoutIsAsSpecified) {
  const Bytes b = model_to_bytes(test_model());
  EXPECT_EQ(b[0], 0x89);
  EXPECT_EQ(std::string(b.begin() + 1, b.begin() + 8), "IMUPOSE");
  EXPECT_EQ(testing::get_u32(b, 8) & 0xFFFFU, kModelFileMajor);
  EXPECT_EQ(testing::get_u32(b, 12), 4U);  // metadata + 3 GPs
  EXPECT_EQ(testing::get_u64(b, 16), b.size());
  EXPECT_EQ(testing::get_u32(b, 28), detail::crc32(b.data(), 28));
  const auto secs = testing::sections_of(b);
  EXPECT_EQ(secs[0].kind, 1U);
  EXPECT_EQ(secs[1].kind, 2U);
  EXPECT_EQ(secs[0].offset, kModelHeaderSize + 4 * kModelSectionEntrySize + 4);
  EXPECT_EQ(testing::get_u32(b, secs[1].entry + 4), kSectionRequired);
}

TEST(ModelFile, EveryCorruptionIsAFormatErrorNamingWhere) {
  const Bytes good = model_to_bytes(test_model());
  const auto variants = testing::corrupt_model_files(good);
  ASSERT_GT(variants.size(), 30U);
  const char* out_dir = std::getenv("IMUPOSE_WRITE_MODEL_CORPUS");
  for (const auto& [name, bytes] : variants) {
    try {
      (void)model_from_bytes(bytes, name);
      ADD_FAILURE() << name << ": accepted";
    } catch (const FormatError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("model file '" + name + "'"), std::string::npos) << msg;
      const bool located =
          msg.find(" at byte ") != std::string::npos || msg.find("no GP section") != std::string::npos;
      EXPECT_TRUE(located) << name << ": " << msg;
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": wrong exception type: " << e.what();
    }
    if (out_dir != nullptr) {
      std::ofstream f(std::string(out_dir) + "/" + name + ".imp", std::ios::binary);
      f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
  }
  if (out_dir != nullptr) {
    std::ofstream f(std::string(out_dir) + "/valid.imp", std::ios::binary);
    f.write(reinterpret_cast<const char*>(good.data()), static_cast<std::streamsize>(good.size()));
  }
}

TEST(ModelFile, SpecificMessages) {
  const Bytes good = model_to_bytes(test_model());
  auto message = [](const Bytes& b) {
    try {
      (void)model_from_bytes(b, "m");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("<accepted>");
  };
  const std::map<std::string, std::string> expected{
      {"wrong_magic", "wrong magic"},
      {"wrong_major_version", "version 2.0 is not supported"},
      {"bad_header_crc", "header checksum mismatch"},
      {"bad_table_crc", "section table checksum mismatch"},
      {"flipped_bit_section_2", "section 2 (gp) at byte"},
      {"nan_payload", "is not finite"},
      {"huge_dimension_M", "need more bytes than the section holds"},
      {"dimension_inconsistent_with_size", "payload bytes, section has"},
      {"truncated_7", "truncated"},
      {"truncated_20", "truncated: 20 bytes"},
      {"truncated_72", "header says the file has"},
      {"file_size_claim_too_big", "(truncated)"},
      {"trailing_byte", "(trailing data)"},
      {"overlapping_sections", "overlapping the previous section"},
      {"unknown_required_section", "required but not known"},
      {"negative_cholesky_diagonal", "non-positive diagonal"},
      {"tiny_cholesky_diagonal", "Cholesky factor diagonal L(5,5) = 6.6e-312: its square must lie in"},
      {"duplicate_sensor_site", "sensor site 'l_wrist' appears twice"},
      {"huge_string_count", "string count"},
      {"reserved_header_nonzero", "reserved header field"},
      {"undefined_flag_bit", "undefined flag bits"},
  };
  std::size_t seen = 0;
  for (const auto& [name, bytes] : testing::corrupt_model_files(good)) {
    const auto it = expected.find(name);
    if (it == expected.end()) continue;
    ++seen;
    const std::string msg = message(bytes);
    EXPECT_NE(msg.find(it->second), std::string::npos) << name << ": " << msg;
  }
  EXPECT_EQ(seen, expected.size());
}

TEST(ModelFile, UnknownOptionalSectionsAreSkippedAndKept) {
  Model m = test_model();
  m.unknown_sections.push_back({77, 0, {1, 2, 3, 4, 5}});
  const Bytes b = model_to_bytes(m);
  const Model l = model_from_bytes(b);
  ASSERT_EQ(l.unknown_sections.size(), 1U);
  EXPECT_EQ(l.unknown_sections[0].kind, 77U);
  EXPECT_EQ(l.unknown_sections[0].payload, (std::vector<std::uint8_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(model_to_bytes(l), b);
  EXPECT_EQ(l.activities.size(), 3U);
  m.unknown_sections[0].flags = kSectionRequired;
  EXPECT_THROW(model_from_bytes(model_to_bytes(m)), FormatError);
}

TEST(ModelFile, NewerMinorVersionIsAccepted) {
  Bytes b = model_to_bytes(test_model());
  b[10] = 9;  // minor 9
  testing::fix_checksums(b);
  EXPECT_EQ(model_from_bytes(b).activities.size(), 3U);
}

TEST(ModelFile, SaveRejectsInvalidModelsAndLoadReportsMissingFiles) {
  Model m = test_model();
  m.activities[1].activity = "walk";  // duplicate
  EXPECT_THROW(model_to_bytes(m), InvalidArgument);
  m = test_model();
  m.metadata.joint_names.pop_back();
  EXPECT_THROW(model_to_bytes(m), InvalidArgument);
  EXPECT_THROW(model_to_bytes(Model{}), InvalidArgument);
  const std::string path = (temp_dir() / "never_written.imp").string();
  EXPECT_THROW(save_model(m, path), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_THROW(load_model((temp_dir() / "missing.imp").string()), Error);
  EXPECT_THROW(save_model(test_model(), "/nonexistent-dir/x.imp"), Error);
}

TEST(ModelFile, CommittedCorpusIsRejected) {
  const std::filesystem::path dir =
      std::filesystem::path(IMUPOSE_SOURCE_DIR) / "tests/fuzz/corpus/model_file";
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++files;
    if (e.path().filename() == "valid.imp") {
      EXPECT_NO_THROW(load_model(e.path().string()));
    } else {
      EXPECT_THROW(load_model(e.path().string()), FormatError) << e.path();
    }
  }
  EXPECT_GT(files, 30);
}

}  // namespace
}  // namespace imupose
