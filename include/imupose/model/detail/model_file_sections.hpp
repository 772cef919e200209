// Payload codecs of the model-file sections (layout in models/README.md), one encode_X/decode_X pair per
// section kind: metadata (1), GP (2), SVM classifier (3), activity window (4), body skeleton (5), per-joint
// uncertainty (6). Every decoder checks each count against the bytes that remain BEFORE sizing a container,
// requires finite values, and requires the payload to be consumed exactly; failures are FormatError naming
// the section and the absolute offset.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/core/standardizer.hpp"
#include "imupose/learn/activity_window.hpp"
#include "imupose/learn/gp_model.hpp"
#include "imupose/learn/svm_model.hpp"
#include "imupose/model/detail/binary_io.hpp"
#include "imupose/model/model.hpp"
#include "imupose/motion/body_skeleton.hpp"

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
  // Name lists must be unique (Model::validate), checked here too so the message names the byte.
  auto unique_names = [&r](const char* what) {
    const std::size_t at = r.position();
    std::vector<std::string> names = read_strings(r);
    try {
      Model::require_unique(names, what);
    } catch (const InvalidArgument& e) {
      r.fail_at(at, e.what());
    }
    return names;
  };
  md.feature_names = unique_names("feature name");
  md.feature_representation = r.str(kMaxModelString);
  md.sensor_sites = unique_names("sensor site");
  md.joint_names = unique_names("joint name");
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

// ---- pieces of the GP and SVM payloads ----

/// The f64 values of `m` in row-major order, without a size prefix (the counts are in the section).
inline void write_rows(const Eigen::MatrixXd& m, ByteWriter& w) {
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) w.f64(m(r, c));
}

/// Reads what write_rows() wrote for a rows x cols matrix; every value must be finite.
inline Eigen::MatrixXd read_rows(ByteReader& r, Eigen::Index rows, Eigen::Index cols, const char* what) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index c = 0; c < cols; ++c) m(i, c) = r.finite_f64(what);
  return m;
}

/// A standardizer's d means, then its d scales (its enabled flag sits with the section's other flags).
inline void write_moments(const Standardizer& s, ByteWriter& w) {
  for (Eigen::Index i = 0; i < s.mean.size(); ++i) w.f64(s.mean(i));
  for (Eigen::Index i = 0; i < s.scale.size(); ++i) w.f64(s.scale(i));
}

/// Reads what write_moments() wrote for d features into `s`; scales must be > 0. `what` names the
/// features in messages ("input": "input scale is not positive").
inline void read_moments(ByteReader& r, Eigen::Index d, const std::string& what, Standardizer& s) {
  const std::string mean_name = what + " mean";
  const std::string scale_name = what + " scale";
  s.mean.resize(d);
  s.scale.resize(d);
  for (Eigen::Index i = 0; i < d; ++i) s.mean(i) = r.finite_f64(mean_name.c_str());
  for (Eigen::Index i = 0; i < d; ++i) {
    const std::size_t at = r.position();
    s.scale(i) = r.finite_f64(scale_name.c_str());
    if (s.scale(i) <= 0) r.fail_at(at, scale_name + " is not positive");
  }
}

/// The number of f64 a payload holds, summed term by term so nothing overflows (each term, a product of
/// two u32, fits u64) and checked against the bytes that remain before anything is allocated. `counts`
/// ("dimensions M=.. d=..") starts the message that names the offset `at` of the section's counts.
inline std::uint64_t payload_doubles(ByteReader& r, std::size_t at,
                                     std::initializer_list<std::uint64_t> terms, const std::string& counts) {
  const std::uint64_t avail = r.remaining() / 8U;
  std::uint64_t need = 0;
  for (const std::uint64_t t : terms) {
    if (t > avail || need > avail - t)
      r.fail_at(at,
                counts + " need more bytes than the section holds (" + std::to_string(r.remaining()) + ")");
    need += t;
  }
  return need;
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
  write_moments(g.input_standardizer, w);
  for (Eigen::Index i = 0; i < dd; ++i) w.f64(g.y_mean(i));
  write_rows(g.x_train, w);
  write_rows(g.weights, w);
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
  const std::string dims =
      "dimensions M=" + std::to_string(m) + " d=" + std::to_string(d) + " D=" + std::to_string(dd);
  const std::uint64_t need =
      payload_doubles(r, at_dims, {nb + 3U, 2U * d, dd, m * d, m * dd, m * (m + 1U) / 2U}, dims);
  if (need * 8U != r.remaining())
    r.fail_at(at_dims, dims + " need " + std::to_string(need * 8U) + " payload bytes, section has " +
                           std::to_string(r.remaining()));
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
  read_moments(r, di, "input", g.input_standardizer);
  g.y_mean.resize(ddi);
  for (Eigen::Index i = 0; i < ddi; ++i) g.y_mean(i) = r.finite_f64("output mean");
  g.x_train = read_rows(r, mi, di, "training input X");
  g.weights = read_rows(r, mi, ddi, "weights K^-1 (Y - ybar)");
  g.chol_lower.setZero(mi, mi);
  for (Eigen::Index i = 0; i < mi; ++i) {
    for (Eigen::Index c = 0; c <= i; ++c) {
      const std::size_t at = r.position();
      g.chol_lower(i, c) = r.finite_f64("Cholesky factor L");
      if (c == i && g.chol_lower(i, c) <= 0) r.fail_at(at, "Cholesky factor L has a non-positive diagonal");
      if (c == i) {
        const std::string problem = g.cholesky_pivot_problem(i);
        if (!problem.empty()) r.fail_at(at, problem);
      }
    }
  }
  return g;
}

// ---- SVM activity classifier (section kind 3) ----
//   u32 N, u32 d, u32 S, u8 standardised, u8 probability, u16 reserved (0), f64 gamma, f64 C,
//   N x str class names, d x f64 mean, d x f64 scale, S*d x f64 support vectors (row-major),
//   S*N x f64 coefficients (row-major), N x f64 biases, [N x f64 Platt A, N x f64 Platt B].

inline void encode_svm(const SvmModel& m, ByteWriter& w) {
  m.validate();
  const Eigen::Index n = m.num_classes();
  const Eigen::Index d = m.dim();
  const Eigen::Index s = m.num_support_vectors();
  w.u32(static_cast<std::uint32_t>(n));
  w.u32(static_cast<std::uint32_t>(d));
  w.u32(static_cast<std::uint32_t>(s));
  w.u8(m.standardizer.enabled ? 1 : 0);
  w.u8(m.has_probability() ? 1 : 0);
  w.u16(0);
  w.f64(m.gamma);
  w.f64(m.c);
  for (const auto& name : m.class_names) w.str(name);
  write_moments(m.standardizer, w);
  write_rows(m.support_vectors, w);
  write_rows(m.coefficients, w);
  for (Eigen::Index k = 0; k < n; ++k) w.f64(m.bias(k));
  if (m.has_probability()) {
    for (Eigen::Index k = 0; k < n; ++k) w.f64(m.platt_a(k));
    for (Eigen::Index k = 0; k < n; ++k) w.f64(m.platt_b(k));
  }
}

/// Reads what encode_svm() wrote. The counts are checked against the exact remaining payload size before
/// anything is allocated; NaN/Inf, gamma/C/scale <= 0, empty or duplicate class names, non-zero
/// reserved bits and trailing bytes are FormatErrors naming the absolute byte offset.
inline SvmModel decode_svm(ByteReader& r) {
  const std::size_t at_counts = r.position();
  const std::uint64_t n = r.u32();
  const std::uint64_t d = r.u32();
  const std::uint64_t s = r.u32();
  if (n < 2 || n > 65536) r.fail_at(at_counts, "class count " + std::to_string(n) + " not in [2, 65536]");
  if (d < 1 || d > 65536)
    r.fail_at(at_counts + 4, "feature count " + std::to_string(d) + " not in [1, 65536]");
  const std::size_t at_flags = r.position();
  const std::uint8_t enabled = r.u8();
  const std::uint8_t prob = r.u8();
  if (enabled > 1) r.fail_at(at_flags, "standardisation flag " + std::to_string(enabled) + " is not 0 or 1");
  if (prob > 1) r.fail_at(at_flags + 1, "probability flag " + std::to_string(prob) + " is not 0 or 1");
  if (r.u16() != 0) r.fail_at(at_flags + 2, "reserved field is not zero");
  // The doubles, then every class name takes >= 5 bytes (length + one character).
  const std::string counts =
      "counts N=" + std::to_string(n) + " d=" + std::to_string(d) + " S=" + std::to_string(s);
  const std::uint64_t need =
      payload_doubles(r, at_counts, {2U, 2U * d, s * d, s * n, n, prob == 1 ? 2U * n : 0U}, counts);
  if (need * 8U + 5U * n > r.remaining())
    r.fail_at(at_counts, counts + " need at least " + std::to_string(need * 8U + 5U * n) +
                             " bytes, section holds " + std::to_string(r.remaining()));
  SvmModel m;
  const std::size_t at_gamma = r.position();
  m.gamma = r.finite_f64("gamma");
  if (m.gamma <= 0) r.fail_at(at_gamma, "gamma must be > 0");
  m.c = r.finite_f64("C");
  if (m.c <= 0) r.fail_at(at_gamma + 8, "C must be > 0");
  std::set<std::string> seen;
  m.class_names.reserve(static_cast<std::size_t>(n));
  for (std::uint64_t k = 0; k < n; ++k) {
    const std::size_t at = r.position();
    std::string name = r.str(kMaxModelString);
    if (name.empty() || !seen.insert(name).second)
      r.fail_at(at, "class name '" + name + "' is empty or not unique");
    m.class_names.push_back(std::move(name));
  }
  const std::uint64_t need_after_names = (need - 2U) * 8U;  // gamma and C are read
  if (need_after_names != r.remaining())
    r.fail_at(at_counts, counts + " need " + std::to_string(need_after_names) +
                             " bytes after the class names, section has " + std::to_string(r.remaining()));
  const auto ni = static_cast<Eigen::Index>(n);
  const auto di = static_cast<Eigen::Index>(d);
  const auto si = static_cast<Eigen::Index>(s);
  m.standardizer.enabled = enabled == 1;
  read_moments(r, di, "feature", m.standardizer);
  m.support_vectors = read_rows(r, si, di, "support vector");
  m.coefficients = read_rows(r, si, ni, "coefficient");
  m.bias.resize(ni);
  for (Eigen::Index k = 0; k < ni; ++k) m.bias(k) = r.finite_f64("bias");
  if (prob == 1) {
    m.platt_a.resize(ni);
    m.platt_b.resize(ni);
    for (Eigen::Index k = 0; k < ni; ++k) m.platt_a(k) = r.finite_f64("Platt A");
    for (Eigen::Index k = 0; k < ni; ++k) m.platt_b(k) = r.finite_f64("Platt B");
  }
  return m;
}

// ---- activity-window settings (section kind 4) ----
//   u8 mode, u8 probability_weighted, u16 reserved (0), u32 frames, then f64 seconds, max_rate_hz,
//   hmm_stay, hmm_emission_floor, hmm_hard_confidence, prune_below: 56 bytes.
inline constexpr std::size_t kWindowPayloadSize = 56;

inline void encode_window(const WindowSettings& s, ByteWriter& w) {
  s.validate();
  w.u8(static_cast<std::uint8_t>(s.mode));
  w.u8(s.probability_weighted ? 1 : 0);
  w.u16(0);
  w.u32(static_cast<std::uint32_t>(s.frames));
  w.f64(s.seconds);
  w.f64(s.max_rate_hz);
  w.f64(s.hmm_stay);
  w.f64(s.hmm_emission_floor);
  w.f64(s.hmm_hard_confidence);
  w.f64(s.prune_below);
}

/// Reads what encode_window() wrote; the payload must be exactly kWindowPayloadSize bytes and pass
/// validate().
inline WindowSettings decode_window(ByteReader& r) {
  const std::size_t at = r.position();
  if (r.remaining() != kWindowPayloadSize)
    r.fail_at(at, "window settings payload has " + std::to_string(r.remaining()) + " bytes, expected " +
                      std::to_string(kWindowPayloadSize));
  WindowSettings s;
  const std::uint8_t mode = r.u8();
  if (mode > 2)
    r.fail_at(at, "window mode " + std::to_string(mode) + " is not 0 (frame), 1 (histogram) or 2 (hmm)");
  s.mode = static_cast<WindowMode>(mode);
  const std::uint8_t pw = r.u8();
  if (pw > 1) r.fail_at(at + 1, "probability flag " + std::to_string(pw) + " is not 0 or 1");
  s.probability_weighted = pw == 1;
  if (r.u16() != 0) r.fail_at(at + 2, "reserved field is not zero");
  const std::uint32_t frames = r.u32();
  if (frames < 1 || frames > 1000000)
    r.fail_at(at + 4, "window frames " + std::to_string(frames) + " not in [1, 1000000]");
  s.frames = static_cast<int>(frames);
  s.seconds = r.finite_f64("window seconds");
  s.max_rate_hz = r.finite_f64("window max rate");
  s.hmm_stay = r.finite_f64("hmm stay");
  s.hmm_emission_floor = r.finite_f64("hmm emission floor");
  s.hmm_hard_confidence = r.finite_f64("hmm hard confidence");
  s.prune_below = r.finite_f64("prune threshold");
  try {
    s.validate();
  } catch (const InvalidArgument& e) {
    r.fail_at(at + 8, e.what());
  }
  return s;
}

// ---- body skeleton (section kind 5) ----
//   str body model, u8 up axis (1 = Y, 2 = Z), u8 + u16 reserved (0), u32 S segments, u32 J joints;
//   S x (str name, i32 parent, 3 f64 offset, 4 f64 rest rotation w x y z, u32 E, E x 3 f64 end site);
//   J x (str name, u8 chain, 3 u8 Euler axes, u32 segment, u32 K, K x (str dof name, u8 component,
//   3 u8 reserved)). The smallest segment takes 68 bytes, the smallest joint 16 + 8 per dof.
inline constexpr std::size_t kMinBodySegmentBytes = 4 + 4 + 24 + 32 + 4;
inline constexpr std::size_t kMinBodyJointBytes = 4 + 4 + 4 + 4;
inline constexpr std::uint32_t kMaxBodySegments = 1U << 16U;

inline void encode_body(const BodySkeleton& b, ByteWriter& w) {
  b.validate();
  w.str(b.body_model);
  w.u8(b.up_axis == UpAxis::kZ ? 2 : 1);
  w.u8(0);
  w.u16(0);
  w.u32(static_cast<std::uint32_t>(b.segments.size()));
  w.u32(static_cast<std::uint32_t>(b.joints.size()));
  for (const BodySegment& s : b.segments) {
    w.str(s.name);
    w.i32(s.parent);
    for (int a = 0; a < 3; ++a) w.f64(s.offset[a]);
    const Eigen::Quaterniond q = s.rest_rotation.normalized();
    for (double v : {q.w(), q.x(), q.y(), q.z()}) w.f64(v);
    w.u32(static_cast<std::uint32_t>(s.end_sites.size()));
    for (const Eigen::Vector3d& e : s.end_sites) {
      for (int a = 0; a < 3; ++a) w.f64(e[a]);
    }
  }
  for (const BodySkeletonJoint& j : b.joints) {
    w.str(j.name);
    w.u8(static_cast<std::uint8_t>(j.chain));
    for (int a : j.order.axes) w.u8(static_cast<std::uint8_t>(a));
    w.u32(static_cast<std::uint32_t>(j.segment));
    w.u32(static_cast<std::uint32_t>(j.dofs.size()));
    for (const BodyDof& d : j.dofs) {
      w.str(d.name);
      w.u8(static_cast<std::uint8_t>(d.component));
      w.u8(0);
      w.u16(0);
    }
  }
}

inline Eigen::Vector3d read_vector3(ByteReader& r, const char* what) {
  Eigen::Vector3d v;
  for (int a = 0; a < 3; ++a) v[a] = r.finite_f64(what);
  return v;
}

/// Reads what encode_body() wrote; the result must pass BodySkeleton::problems() (the first problem is
/// reported). Whether its dofs match the model's outputs is Model::validate()'s check.
inline BodySkeleton decode_body(ByteReader& r) {
  BodySkeleton b;
  b.body_model = r.str(kMaxModelString);
  const std::size_t at_axis = r.position();
  const std::uint8_t up = r.u8();
  if (up != 1 && up != 2) r.fail_at(at_axis, "up axis " + std::to_string(up) + " is not 1 (Y) or 2 (Z)");
  b.up_axis = up == 2 ? UpAxis::kZ : UpAxis::kY;
  if (r.u8() != 0 || r.u16() != 0) r.fail_at(at_axis + 1, "reserved field is not zero");
  const std::size_t at_counts = r.position();
  const std::uint32_t ns = r.u32();
  const std::uint32_t nj = r.u32();
  if (ns < 1 || ns > kMaxBodySegments ||
      static_cast<std::uint64_t>(ns) * kMinBodySegmentBytes > r.remaining())
    r.fail_at(at_counts, "segment count " + std::to_string(ns) + " impossible for the remaining " +
                             std::to_string(r.remaining()) + " bytes");
  if (nj > ns || static_cast<std::uint64_t>(nj) * kMinBodyJointBytes > r.remaining())
    r.fail_at(at_counts + 4, "joint count " + std::to_string(nj) + " impossible for " + std::to_string(ns) +
                                 " segments and the remaining " + std::to_string(r.remaining()) + " bytes");
  b.segments.reserve(ns);
  for (std::uint32_t i = 0; i < ns; ++i) {
    BodySegment s;
    s.name = r.str(kMaxModelString);
    s.parent = r.i32();
    s.offset = read_vector3(r, "segment offset");
    const std::size_t at_q = r.position();
    double q[4];
    for (double& v : q) v = r.finite_f64("rest rotation");
    s.rest_rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    if (std::abs(s.rest_rotation.norm() - 1.0) > 1e-9)
      r.fail_at(at_q, "rest rotation of segment " + std::to_string(i) + " is not a unit quaternion");
    const std::size_t at_e = r.position();
    const std::uint32_t ne = r.u32();
    if (static_cast<std::uint64_t>(ne) * 24U > r.remaining())
      r.fail_at(at_e, "end-site count " + std::to_string(ne) + " impossible for the remaining " +
                          std::to_string(r.remaining()) + " bytes");
    s.end_sites.reserve(ne);
    for (std::uint32_t e = 0; e < ne; ++e) s.end_sites.push_back(read_vector3(r, "end site"));
    b.segments.push_back(std::move(s));
  }
  b.joints.reserve(nj);
  for (std::uint32_t k = 0; k < nj; ++k) {
    BodySkeletonJoint j;
    j.name = r.str(kMaxModelString);
    const std::size_t at_chain = r.position();
    const std::uint8_t chain = r.u8();
    if (chain > 4) r.fail_at(at_chain, "chain " + std::to_string(chain) + " is not 0..4");
    j.chain = static_cast<Chain>(chain);
    for (int& a : j.order.axes) {
      const std::uint8_t axis = r.u8();
      if (axis > 2) r.fail_at(at_chain + 1, "Euler axis " + std::to_string(axis) + " is not 0, 1 or 2");
      a = axis;
    }
    j.segment = static_cast<int>(r.u32());
    const std::size_t at_k = r.position();
    const std::uint32_t nd = r.u32();
    if (nd < 1 || nd > 3)
      r.fail_at(at_k, "joint '" + j.name + "' has " + std::to_string(nd) + " dofs; expected 1..3");
    for (std::uint32_t d = 0; d < nd; ++d) {
      BodyDof dof;
      dof.name = r.str(kMaxModelString);
      dof.component = r.u8();
      if (r.u8() != 0 || r.u16() != 0) r.fail("reserved field of dof '" + dof.name + "' is not zero");
      j.dofs.push_back(std::move(dof));
    }
    b.joints.push_back(std::move(j));
  }
  const std::vector<std::string> problems = b.problems();
  if (!problems.empty()) r.fail_at(0, "invalid body skeleton: " + problems.front());
  return b;
}

// ---- per-joint uncertainty (section kind 6) ----

/// Layout version of the uncertainty payload: a layout change bumps it (a reader fails cleanly on one it
/// does not know instead of misreading the factors).
inline constexpr std::uint16_t kUncertaintyPayloadVersion = 1;

inline void encode_uncertainty(const JointUncertainty& u, ByteWriter& w) {
  const Eigen::Index outputs = u.activities.empty() ? 0 : u.activities.front().signal_scale.size();
  w.u16(kUncertaintyPayloadVersion);
  w.u16(0);
  w.u32(static_cast<std::uint32_t>(u.activities.size()));
  w.u32(static_cast<std::uint32_t>(outputs));
  w.f64(u.low_confidence_sigma);
  w.f64(u.low_confidence_quantile);
  for (const JointVarianceScale& a : u.activities) {
    w.str(a.activity);
    for (Eigen::Index j = 0; j < outputs; ++j) w.f64(a.signal_scale(j));
    for (Eigen::Index j = 0; j < outputs; ++j) w.f64(a.calibration(j));
  }
}

/// Reads what encode_uncertainty() wrote: counts checked against the bytes that remain before any
/// allocation, factors finite and > 0. Whether the activities and D match the GPs is Model::validate()'s.
inline JointUncertainty decode_uncertainty(ByteReader& r) {
  JointUncertainty u;
  const std::size_t at_version = r.position();
  const std::uint16_t version = r.u16();
  if (version != kUncertaintyPayloadVersion)
    r.fail_at(at_version, "uncertainty payload version " + std::to_string(version) +
                              " is not supported (this "
                              "build reads " +
                              std::to_string(kUncertaintyPayloadVersion) + ")");
  if (r.u16() != 0) r.fail_at(at_version + 2, "reserved field is not zero");
  const std::size_t at_counts = r.position();
  const std::uint64_t n = r.u32();
  const std::uint64_t outputs = r.u32();
  if (n < 1 || n > (1U << 16U) || outputs < 1)
    r.fail_at(at_counts, "activity count " + std::to_string(n) + " or output count " +
                             std::to_string(outputs) + " out of range (1..65536, >= 1)");
  // Every activity takes at least a 4-byte name length and 2·D doubles.
  if (outputs > r.remaining() / 16U || n * (4U + 16U * outputs) > r.remaining())
    r.fail_at(at_counts, "counts N=" + std::to_string(n) + " D=" + std::to_string(outputs) +
                             " need more bytes than the section holds (" + std::to_string(r.remaining()) +
                             ")");
  const std::size_t at_threshold = r.position();
  u.low_confidence_sigma = r.finite_f64("low-confidence threshold");
  u.low_confidence_quantile = r.finite_f64("low-confidence quantile");
  if (u.low_confidence_sigma < 0 || u.low_confidence_quantile < 0 || u.low_confidence_quantile >= 1)
    r.fail_at(at_threshold, "low-confidence threshold must be >= 0 and its quantile in [0, 1)");
  u.activities.reserve(static_cast<std::size_t>(n));
  for (std::uint64_t i = 0; i < n; ++i) {
    JointVarianceScale a;
    a.activity = r.str(kMaxModelString);
    if (a.activity.empty()) r.fail("activity name is empty");
    for (Eigen::VectorXd* v : {&a.signal_scale, &a.calibration}) {
      v->resize(static_cast<Eigen::Index>(outputs));
      for (Eigen::Index j = 0; j < v->size(); ++j) {
        const std::size_t at = r.position();
        (*v)(j) = r.finite_f64("variance factor");
        if ((*v)(j) <= 0) r.fail_at(at, "variance factor of '" + a.activity + "' is not positive");
      }
    }
    u.activities.push_back(std::move(a));
  }
  return u;
}

}  // namespace imupose::detail
