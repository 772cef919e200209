// Corrupt variants of a valid model file, shared by tests/imupose/model/test_model_file.cpp (each must be
// rejected with a FormatError) and the fuzz corpus in tests/fuzz/corpus/model_file/ (written by that test
// when IMUPOSE_WRITE_MODEL_CORPUS names a folder). fix_checksums() re-seals edited bytes so that the checks
// behind the CRCs (dimensions, NaN, kinds, offsets) are reached.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "imupose/learn/gp_training.hpp"
#include "imupose/model/detail/crc32.hpp"
#include "imupose/model/model.hpp"
#include "imupose/model/model_file.hpp"

namespace imupose::testing {

using Bytes = std::vector<std::uint8_t>;

inline std::uint32_t get_u32(const Bytes& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(b.at(at + static_cast<std::size_t>(i))) << (8 * i);
  return v;
}
inline std::uint64_t get_u64(const Bytes& b, std::size_t at) {
  return get_u32(b, at) | (static_cast<std::uint64_t>(get_u32(b, at + 4)) << 32U);
}
inline void put_u32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    b.at(at + static_cast<std::size_t>(i)) = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void put_u64(Bytes& b, std::size_t at, std::uint64_t v) {
  put_u32(b, at, static_cast<std::uint32_t>(v));
  put_u32(b, at + 4, static_cast<std::uint32_t>(v >> 32U));
}

struct SectionSpan {
  std::size_t entry;  // byte offset of the table entry
  std::uint32_t kind;
  std::size_t offset, size;
};

inline std::vector<SectionSpan> sections_of(const Bytes& b) {
  std::vector<SectionSpan> out;
  const std::uint32_t n = get_u32(b, 12);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::size_t e = kModelHeaderSize + i * kModelSectionEntrySize;
    out.push_back({e, get_u32(b, e), static_cast<std::size_t>(get_u64(b, e + 8)),
                   static_cast<std::size_t>(get_u64(b, e + 16))});
  }
  return out;
}

/// Recomputes the payload CRCs, the table CRC and the header CRC (assumes the table itself is sane).
inline void fix_checksums(Bytes& b) {
  const std::uint32_t n = get_u32(b, 12);
  for (const auto& s : sections_of(b))
    if (s.offset + s.size <= b.size()) put_u32(b, s.entry + 24, detail::crc32(b.data() + s.offset, s.size));
  const std::size_t table_end = kModelHeaderSize + n * kModelSectionEntrySize;
  put_u32(b, table_end, detail::crc32(b.data() + kModelHeaderSize, table_end - kModelHeaderSize));
  put_u32(b, 28, detail::crc32(b.data(), 28));
}

/// Payload offset of the first GP section's dimension fields (after the activity name, kind, flags).
inline std::size_t gp_dims_offset(const Bytes& b, const SectionSpan& s) {
  return s.offset + 4 + get_u32(b, s.offset) + 4;
}

inline std::vector<std::pair<std::string, Bytes>> corrupt_model_files(const Bytes& good) {
  std::vector<std::pair<std::string, Bytes>> out;
  auto add = [&](std::string name, Bytes b) { out.emplace_back(std::move(name), std::move(b)); };
  const auto secs = sections_of(good);
  // Truncations at structural boundaries and inside payloads.
  for (std::size_t cut : {std::size_t{0}, std::size_t{7}, std::size_t{20}, kModelHeaderSize,
                          kModelHeaderSize + 40, secs[0].offset, secs[0].offset + secs[0].size / 2,
                          secs[1].offset + 3, secs[1].offset + secs[1].size - 1, good.size() - 1})
    add("truncated_" + std::to_string(cut),
        Bytes(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(cut)));
  {
    Bytes b = good;
    b[1] = 'X';
    add("wrong_magic", b);
  }
  {
    Bytes b = good;
    b[8] = 2;  // major 2
    fix_checksums(b);
    add("wrong_major_version", b);
  }
  {
    Bytes b = good;
    b[25] ^= 0x01U;  // reserved header byte, CRC not fixed
    add("bad_header_crc", b);
  }
  {
    Bytes b = good;
    b[25] = 1;  // reserved header field, CRC fixed
    fix_checksums(b);
    add("reserved_header_nonzero", b);
    Bytes f = good;
    f[secs[1].entry + 4] |= 0x02U;  // undefined flag bit
    fix_checksums(f);
    add("undefined_flag_bit", f);
  }
  {
    Bytes b = good;
    b[kModelHeaderSize + 5] ^= 0x10U;  // flags of entry 0, table CRC not fixed
    add("bad_table_crc", b);
  }
  for (std::size_t i = 0; i < secs.size(); ++i) {
    Bytes b = good;
    b[secs[i].offset + secs[i].size / 2] ^= 0x04U;
    add("flipped_bit_section_" + std::to_string(i), b);
  }
  {
    Bytes b = good;
    b.push_back(0);
    add("trailing_byte", b);
  }
  {
    Bytes b = good;
    put_u64(b, 16, get_u64(b, 16) * 1000);
    fix_checksums(b);
    add("file_size_claim_too_big", b);
  }
  {
    Bytes b = good;
    put_u32(b, 12, 0xFFFFFFF0U);
    put_u32(b, 28, detail::crc32(b.data(), 28));  // header CRC only: the count check comes first
    add("huge_section_count", b);
  }
  {
    Bytes b = good;
    put_u64(b, secs[1].entry + 16, std::uint64_t{1} << 62U);
    fix_checksums(b);
    add("huge_section_size", b);
  }
  {
    Bytes b = good;
    put_u64(b, secs[2].entry + 8, secs[1].offset + 8);  // overlaps section 1
    fix_checksums(b);
    add("overlapping_sections", b);
  }
  {
    const std::size_t dims = gp_dims_offset(good, secs[1]);
    for (const auto& [what, at] : {std::pair<const char*, std::size_t>{"M", 0}, {"d", 4}, {"D", 8}}) {
      Bytes b = good;
      put_u32(b, dims + at, 0xFFFFFFFFU);
      fix_checksums(b);
      add(std::string("huge_dimension_") + what, b);
      Bytes z = good;
      put_u32(z, dims + at, 0);
      fix_checksums(z);
      add(std::string("zero_dimension_") + what, z);
    }
    Bytes b = good;
    put_u32(b, dims, get_u32(good, dims) - 1);  // M - 1: sizes no longer match the section
    fix_checksums(b);
    add("dimension_inconsistent_with_size", b);
    Bytes k = good;
    k[dims - 4] = 7;  // kernel kind
    fix_checksums(k);
    add("unknown_kernel_kind", k);
  }
  {
    // NaN in the middle of the last section's matrices (a GP), CRC fixed.
    Bytes b = good;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::uint64_t bits = 0;
    std::memcpy(&bits, &nan, 8);
    const auto& s = secs.back();
    put_u64(b, s.offset + s.size - 8 * 3, bits);
    fix_checksums(b);
    add("nan_payload", b);
    Bytes i = good;
    const double inf = std::numeric_limits<double>::infinity();
    std::memcpy(&bits, &inf, 8);
    put_u64(i, secs[1].offset + secs[1].size - 8, bits);
    fix_checksums(i);
    add("inf_payload", i);
    Bytes neg = good;
    const double minus_one = -1.0;
    std::memcpy(&bits, &minus_one, 8);
    put_u64(neg, secs[1].offset + secs[1].size - 8, bits);  // last L entry is a diagonal element
    fix_checksums(neg);
    add("negative_cholesky_diagonal", neg);
    Bytes tiny = good;
    const double subnormal = 6.6e-312;  // positive and finite, but no factor of this kernel: var = NaN
    std::memcpy(&bits, &subnormal, 8);
    put_u64(tiny, secs[1].offset + secs[1].size - 8, bits);
    fix_checksums(tiny);
    add("tiny_cholesky_diagonal", tiny);
  }
  {
    Bytes b = good;
    put_u32(b, secs[0].entry, 99);  // metadata becomes an unknown REQUIRED kind
    fix_checksums(b);
    add("unknown_required_section", b);
    Bytes g = good;
    put_u32(g, secs[1].entry, 1);  // a GP payload labelled metadata
    fix_checksums(g);
    add("gp_labelled_metadata", g);
  }
  {
    // The site list {l_wrist, r_ankle} becomes {l_wrist, l_wrist}: a model poseserver could never feed.
    Bytes b = good;
    const std::string from = std::string("\x07\0\0\0", 4) + "r_ankle";
    const auto first = b.begin() + static_cast<std::ptrdiff_t>(secs[0].offset);
    const auto at =
        std::search(first, first + static_cast<std::ptrdiff_t>(secs[0].size), from.begin(), from.end());
    if (at != first + static_cast<std::ptrdiff_t>(secs[0].size)) {
      std::memcpy(&*(at + 4), "l_wrist", 7);
      fix_checksums(b);
      add("duplicate_sensor_site", b);
    }
  }
  {
    Bytes b = good;
    put_u32(b, secs[0].offset, 0x7FFFFFFFU);  // first feature-name count
    fix_checksums(b);
    add("huge_string_count", b);
    Bytes s = good;
    put_u32(s, secs[0].offset + 4, 0x7FFFFFFFU);  // first feature-name length
    fix_checksums(s);
    add("huge_string_length", s);
  }
  return out;
}

/// A small but complete model: two isotropic GPs and one ARD GP, d = 3 inputs, D = 4 outputs.
inline Model small_test_model() {
  Model model;
  model.metadata.feature_names = {"l_wrist.pitch", "l_wrist.roll", "r_ankle.pitch"};
  model.metadata.feature_representation = "pitch_roll";
  model.metadata.sensor_sites = {"l_wrist", "r_ankle"};
  model.metadata.joint_names = {"lknee.rx", "rknee.rx", "lelbow.ry", "spine.rz"};
  model.metadata.body_model = "cmu31";
  model.metadata.units = "rad";
  model.metadata.sample_rate_hz = 120.0;
  model.metadata.tool = "test_model_file";
  model.metadata.tool_version = "0.1.0";
  model.metadata.extra = {{"note", "unit test"}, {"empty", ""}};
  const char* names[] = {"walk", "run", "jump"};
  for (int a = 0; a < 3; ++a) {
    std::srand(static_cast<unsigned>(17 + a));
    const Eigen::MatrixXd x = Eigen::MatrixXd::Random(6 + a, 3) * 2.0;
    const Eigen::MatrixXd y = (x * Eigen::MatrixXd::Random(3, 4)).array().sin().matrix();
    GpTrainOptions opt;
    opt.kernel = a == 2 ? KernelKind::kArd : KernelKind::kIsotropic;
    opt.cg.max_iterations = 20;
    model.activities.push_back(train_gp(names[a], x, y, opt).model);
  }
  return model;
}

}  // namespace imupose::testing
