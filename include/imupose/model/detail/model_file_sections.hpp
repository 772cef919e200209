// Payload codecs of the model-file sections (layout in models/README.md). Every decoder checks each
// count against the bytes that remain BEFORE sizing a container, requires finite values, and requires the
// payload to be consumed exactly; failures are FormatError naming the section and the absolute offset.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "imupose/learn/gp_model.hpp"
#include "imupose/model/detail/binary_io.hpp"
#include "imupose/model/model.hpp"

namespace imupose::detail {

inline constexpr std::size_t kMaxModelString = 1U << 16U;  // names, units, versions
inline constexpr std::size_t kMaxModelStrings = 1U << 20U;

// ---- metadata (section kind 1) ----

inline void encode_metadata(const ModelMetadata& md, ByteWriter& w) {
  w.strings(md.feature_names);
  w.str(md.feature_representation);
  w.strings(md.sensor_sites);
  w.strings(md.joint_names);
  w.str(md.body_model);
  w.str(md.units);
  w.f64(md.sample_rate_hz);
  w.str(md.tool);
  w.str(md.tool_version);
  w.u32(static_cast<std::uint32_t>(md.extra.size()));
  for (const auto& [k, v] : md.extra) {
    w.str(k);
    w.str(v);
  }
}

inline std::vector<std::string> read_strings(ByteReader& r) {
  const std::size_t at = r.position();
  const std::uint32_t n = r.u32();
  if (n > kMaxModelStrings || static_cast<std::uint64_t>(n) * 4U > r.remaining())
    r.fail_at(at, "string count " + std::to_string(n) + " impossible for the remaining " +
                      std::to_string(r.remaining()) + " bytes");
  std::vector<std::string> v;
  v.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) v.push_back(r.str(kMaxModelString));
  return v;
}

inline ModelMetadata decode_metadata(ByteReader& r) {
  ModelMetadata md;
  md.feature_names = read_strings(r);
  md.feature_representation = r.str(kMaxModelString);
  md.sensor_sites = read_strings(r);
  md.joint_names = read_strings(r);
  md.body_model = r.str(kMaxModelString);
  md.units = r.str(kMaxModelString);
  const std::size_t at = r.position();
  md.sample_rate_hz = r.finite_f64("sample rate");
  if (md.sample_rate_hz < 0) r.fail_at(at, "sample rate is negative");
  md.tool = r.str(kMaxModelString);
  md.tool_version = r.str(kMaxModelString);
  const std::size_t at_extra = r.position();
  const std::uint32_t n = r.u32();
  if (static_cast<std::uint64_t>(n) * 8U > r.remaining())
    r.fail_at(at_extra, "key/value count " + std::to_string(n) + " impossible for the remaining " +
                            std::to_string(r.remaining()) + " bytes");
  md.extra.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    std::string k = r.str(kMaxModelString);
    std::string v = r.str(kMaxModelString);
    md.extra.emplace_back(std::move(k), std::move(v));
  }
  return md;
}

// ---- GP (section kind 2) ----

inline void encode_gp(const GpModel& g, ByteWriter& w) {
  const Eigen::Index m = g.num_train();
  const Eigen::Index d = g.input_dim();
  const Eigen::Index dd = g.output_dim();
  w.str(g.activity);
  w.u8(static_cast<std::uint8_t>(g.params.kind));
  w.u8(g.input_standardizer.enabled ? 1 : 0);
  w.u16(0);
  w.u32(static_cast<std::uint32_t>(m));
  w.u32(static_cast<std::uint32_t>(d));
  w.u32(static_cast<std::uint32_t>(dd));
  w.u32(static_cast<std::uint32_t>(g.params.log_beta.size()));
  w.f64(g.params.log_alpha);
  for (Eigen::Index i = 0; i < g.params.log_beta.size(); ++i) w.f64(g.params.log_beta(i));
  w.f64(g.params.log_gamma);
  w.f64(g.jitter);
  for (Eigen::Index i = 0; i < d; ++i) w.f64(g.input_standardizer.mean(i));
  for (Eigen::Index i = 0; i < d; ++i) w.f64(g.input_standardizer.scale(i));
  for (Eigen::Index i = 0; i < dd; ++i) w.f64(g.y_mean(i));
  for (Eigen::Index r = 0; r < m; ++r)
    for (Eigen::Index c = 0; c < d; ++c) w.f64(g.x_train(r, c));
  for (Eigen::Index r = 0; r < m; ++r)
    for (Eigen::Index c = 0; c < dd; ++c) w.f64(g.weights(r, c));
  for (Eigen::Index r = 0; r < m; ++r)
    for (Eigen::Index c = 0; c <= r; ++c) w.f64(g.chol_lower(r, c));
}

inline GpModel decode_gp(ByteReader& r) {
  GpModel g;
  g.activity = r.str(kMaxModelString);
  if (g.activity.empty()) r.fail("activity name is empty");
  const std::size_t at_kind = r.position();
  const std::uint8_t kind = r.u8();
  if (kind > 1) r.fail_at(at_kind, "unknown kernel kind " + std::to_string(kind) + " (0 isotropic, 1 ard)");
  const std::size_t at_std = r.position();
  const std::uint8_t standardized = r.u8();
  if (standardized > 1)
    r.fail_at(at_std, "standardisation flag " + std::to_string(standardized) + " is not 0 or 1");
  if (r.u16() != 0) r.fail_at(at_std + 1, "reserved field is not zero");
  const std::size_t at_dims = r.position();
  const std::uint64_t m = r.u32();
  const std::uint64_t d = r.u32();
  const std::uint64_t dd = r.u32();
  const std::uint64_t nb = r.u32();
  if (m < 1 || d < 1 || dd < 1) r.fail_at(at_dims, "dimensions M, d, D must be >= 1");
  const std::uint64_t want_nb = kind == 1 ? d : 1;
  if (nb != want_nb)
    r.fail_at(at_dims, std::to_string(nb) + " length-scales for a " +
                           kernel_kind_name(static_cast<KernelKind>(kind)) +
                           " kernel with d = " + std::to_string(d));
  // Exact payload size, computed term by term so nothing overflows (each product of two u32 fits u64)
  // and compared with what remains before anything is allocated.
  const std::uint64_t avail = r.remaining() / 8U;
  const std::uint64_t terms[] = {nb + 3U, 2U * d, dd, m * d, m * dd, m * (m + 1U) / 2U};
  std::uint64_t need = 0;
  for (const std::uint64_t t : terms) {
    if (t > avail || need > avail - t)
      r.fail_at(at_dims, "dimensions M=" + std::to_string(m) + " d=" + std::to_string(d) +
                             " D=" + std::to_string(dd) + " need more bytes than the section holds (" +
                             std::to_string(r.remaining()) + ")");
    need += t;
  }
  if (need * 8U != r.remaining())
    r.fail_at(at_dims, "dimensions M=" + std::to_string(m) + " d=" + std::to_string(d) +
                           " D=" + std::to_string(dd) + " need " + std::to_string(need * 8U) +
                           " payload bytes, section has " + std::to_string(r.remaining()));
  const auto mi = static_cast<Eigen::Index>(m);
  const auto di = static_cast<Eigen::Index>(d);
  const auto ddi = static_cast<Eigen::Index>(dd);
  g.params.kind = static_cast<KernelKind>(kind);
  g.params.log_alpha = r.finite_f64("log alpha");
  g.params.log_beta.resize(static_cast<Eigen::Index>(nb));
  for (Eigen::Index i = 0; i < g.params.log_beta.size(); ++i) g.params.log_beta(i) = r.finite_f64("log beta");
  g.params.log_gamma = r.finite_f64("log gamma");
  const std::size_t at_jitter = r.position();
  g.jitter = r.finite_f64("jitter");
  if (g.jitter < 0) r.fail_at(at_jitter, "jitter is negative");
  g.input_standardizer.enabled = standardized == 1;
  g.input_standardizer.mean.resize(di);
  g.input_standardizer.scale.resize(di);
  for (Eigen::Index i = 0; i < di; ++i) g.input_standardizer.mean(i) = r.finite_f64("input mean");
  for (Eigen::Index i = 0; i < di; ++i) {
    const std::size_t at = r.position();
    g.input_standardizer.scale(i) = r.finite_f64("input scale");
    if (g.input_standardizer.scale(i) <= 0) r.fail_at(at, "input scale is not positive");
  }
  g.y_mean.resize(ddi);
  for (Eigen::Index i = 0; i < ddi; ++i) g.y_mean(i) = r.finite_f64("output mean");
  g.x_train.resize(mi, di);
  for (Eigen::Index i = 0; i < mi; ++i)
    for (Eigen::Index c = 0; c < di; ++c) g.x_train(i, c) = r.finite_f64("training input X");
  g.weights.resize(mi, ddi);
  for (Eigen::Index i = 0; i < mi; ++i)
    for (Eigen::Index c = 0; c < ddi; ++c) g.weights(i, c) = r.finite_f64("weights K^-1 (Y - ybar)");
  g.chol_lower.setZero(mi, mi);
  for (Eigen::Index i = 0; i < mi; ++i) {
    for (Eigen::Index c = 0; c <= i; ++c) {
      const std::size_t at = r.position();
      g.chol_lower(i, c) = r.finite_f64("Cholesky factor L");
      if (c == i && g.chol_lower(i, c) <= 0) r.fail_at(at, "Cholesky factor L has a non-positive diagonal");
    }
  }
  return g;
}

}  // namespace imupose::detail
