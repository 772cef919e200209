// SvmModel: one-vs-all with a shared support-vector union, agreement with libsvm, allocation-free
// prediction, Platt scaling, and the binary codec of the model file's SVM section.
#include "support/alloc_counter.hpp"  // first: replaces operator new, enables Eigen's malloc check

#include "imupose/learn/svm_training.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/svm_test_support.hpp"

namespace imupose {
namespace {

using test::make_clusters;
using test::one_vs_all;

std::vector<std::string> names(int n) {
  std::vector<std::string> v;
  v.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) v.push_back("class" + std::to_string(k));
  return v;
}

SvmModel small_model(OneVsAllReport* rep = nullptr) {
  const auto data = make_clusters(4, 40, 3, 1.2, 21);
  OneVsAllOptions o;
  o.c = 10;
  o.gamma = 0.5;
  return train_one_vs_all(data.x, data.label, names(4), o, rep);
}

TEST(SvmModel, UnionStorageReproducesEveryBinaryMachine) {
  const auto data = make_clusters(4, 50, 3, 1.2, 21);
  OneVsAllOptions o;
  o.c = 10;
  o.gamma = 0.5;
  OneVsAllReport rep;
  const SvmModel m = train_one_vs_all(data.x, data.label, names(4), o, &rep);
  ASSERT_EQ(rep.machines.size(), 4U);
  Eigen::Index max_sv = 0;
  Eigen::Index sum_sv = 0;
  for (const auto& r : rep.machines) {
    max_sv = std::max(max_sv, r.support_vectors);
    sum_sv += r.support_vectors;
  }
  EXPECT_EQ(m.num_support_vectors(), rep.union_support_vectors);
  EXPECT_GE(m.num_support_vectors(), max_sv);
  EXPECT_LT(m.num_support_vectors(), sum_sv);  // overlapping machines share vectors
  for (Eigen::Index k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    // Column k is alpha*y of machine k: its nonzeros are machine k's support vectors, y'alpha = 0.
    EXPECT_EQ((m.coefficients.col(k).array() != 0).count(),
              rep.machines[static_cast<std::size_t>(k)].support_vectors);
    EXPECT_NEAR(m.coefficients.col(k).sum(), 0.0, 1e-9);
    // Same machine trained alone gives the same decision values.
    const Eigen::VectorXi y = one_vs_all(data.label, static_cast<int>(k));
    SmoOptions so;
    so.c = o.c;
    so.gamma = o.gamma;
    const SmoResult r = train_csvc(data.x, y, so);
    EXPECT_EQ(r.b, m.bias(k));
    SvmWorkspace ws = m.workspace();
    for (Eigen::Index t = 0; t < data.x.rows(); t += 7) {
      const double f = test::binary_decision(data.x, y, r.alpha, r.b, o.gamma, data.x.row(t));
      m.decision_values(data.x.row(t).transpose(), ws, ws.decision);
      EXPECT_NEAR(ws.decision(k), f, 1e-10);
    }
  }
}

class SvmModelVsLibsvm : public ::testing::TestWithParam<const char*> {};

TEST_P(SvmModelVsLibsvm, DecisionValuesAgreeWithLibsvm) {
  test::LibsvmReference ref;
  const std::string missing = test::load_libsvm_case(GetParam(), ref);
  ASSERT_TRUE(missing.empty()) << "cannot read " << missing;
  OneVsAllOptions o;
  o.c = ref.c;
  o.gamma = ref.gamma;
  o.epsilon = ref.epsilon;
  o.threads = 2;
  const SvmModel m = train_one_vs_all(ref.train_x, ref.train_label, names(ref.classes), o);
  SvmWorkspace ws = m.workspace();
  std::vector<int> agree(static_cast<std::size_t>(ref.classes), 0);
  int same_class = 0;
  double max_diff = 0;
  for (Eigen::Index t = 0; t < ref.test_x.rows(); ++t) {
    m.decision_values(ref.test_x.row(t).transpose(), ws, ws.decision);
    Eigen::VectorXd libsvm_dec(ref.classes);
    for (int k = 0; k < ref.classes; ++k) {
      const double d = ref.decision[static_cast<std::size_t>(k)](t);
      libsvm_dec(k) = d;
      if ((ws.decision(k) >= 0) == (d >= 0)) ++agree[static_cast<std::size_t>(k)];
      max_diff = std::max(max_diff, std::abs(ws.decision(k) - d));
    }
    if (SvmModel::argmax(ws.decision) == SvmModel::argmax(libsvm_dec)) ++same_class;
  }
  for (int k = 0; k < ref.classes; ++k)
    EXPECT_GE(agree[static_cast<std::size_t>(k)], 0.995 * static_cast<double>(ref.test_x.rows()))
        << "class " << k;
  EXPECT_GE(same_class, 0.995 * static_cast<double>(ref.test_x.rows()));
  // Both solutions are epsilon-optimal; decision values stay within a few epsilon * C.
  EXPECT_LT(max_diff, 0.05) << "largest |f - f_libsvm| on the test set";
}

INSTANTIATE_TEST_SUITE_P(Reference, SvmModelVsLibsvm,
                         ::testing::Values("clusters3_c1_g05", "clusters4_c10_g02", "clusters6_c100_g1"));

TEST(SvmModel, PredictionIsAllocationFreeAndMatchesArgmax) {
  const SvmModel m = small_model();
  SvmWorkspace ws = m.workspace();
  Eigen::VectorXd x(3);
  x << 0.3, -0.2, 1.0;
  Eigen::VectorXd out(m.num_classes());
  Eigen::Index cls = -1;
  long allocations = 0;
  {
    test::AllocationScope scope;
    m.decision_values(x, ws, out);
    cls = m.predict(x, ws);
    allocations = scope.allocations();
  }
  EXPECT_EQ(allocations, 0);
  Eigen::Index best = 0;
  for (Eigen::Index k = 1; k < out.size(); ++k)
    if (out(k) > out(best)) best = k;
  EXPECT_EQ(cls, best);
}

// Far from every support vector the RBF values underflow and are flushed to exactly 0
// (detail/kernel_exp.hpp): the decision values are then the biases, bit for bit.
TEST(SvmModel, FarFromTheSupportVectorsTheDecisionIsTheBias) {
  const SvmModel m = small_model();
  SvmWorkspace ws = m.workspace();
  Eigen::VectorXd out(m.num_classes());
  m.decision_values(Eigen::Vector3d::Constant(1e4), ws, out);
  EXPECT_EQ(out, m.bias);
  EXPECT_EQ(ws.kernel, Eigen::VectorXd::Zero(ws.kernel.size()));
}

TEST(SvmModel, StandardizerIsAppliedBeforeTheKernel) {
  SvmModel m = small_model();
  SvmWorkspace ws = m.workspace();
  Eigen::VectorXd z(3);
  z << 0.1, 0.5, -0.4;
  Eigen::VectorXd ref(m.num_classes());
  m.decision_values(z, ws, ref);
  m.standardizer.enabled = true;
  m.standardizer.mean = Eigen::Vector3d(1, 2, 3);
  m.standardizer.scale = Eigen::Vector3d(2, 0.5, 4);
  const Eigen::VectorXd x = z.cwiseProduct(m.standardizer.scale) + m.standardizer.mean;
  Eigen::VectorXd out(m.num_classes());
  m.decision_values(x, ws, out);
  EXPECT_LT((out - ref).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PlattScaling, RecoversAKnownSigmoid) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uf(-3, 3);
  std::uniform_real_distribution<double> u01(0, 1);
  const double a = -2.0;
  const double b = 0.5;
  const int n = 20000;
  Eigen::VectorXd f(n);
  Eigen::VectorXi y(n);
  for (int i = 0; i < n; ++i) {
    f(i) = uf(rng);
    y(i) = u01(rng) < SvmModel::sigmoid(a * f(i) + b) ? 1 : -1;
  }
  const PlattSigmoid s = fit_platt(f, y);
  EXPECT_TRUE(s.converged);
  EXPECT_NEAR(s.a, a, 0.1);
  EXPECT_NEAR(s.b, b, 0.1);
  EXPECT_THROW(fit_platt(f.head(3), y.head(2)), InvalidArgument);
}

TEST(PlattScaling, SeparableDataStaysFinite) {
  Eigen::VectorXd f(6);
  f << -3, -2, -1, 1, 2, 3;
  Eigen::VectorXi y(6);
  y << -1, -1, -1, 1, 1, 1;
  const PlattSigmoid s = fit_platt(f, y);
  EXPECT_TRUE(std::isfinite(s.a) && std::isfinite(s.b));
  EXPECT_LT(s.a, 0);  // larger decision value -> higher probability of the positive class
  // Regularised targets (N+ + 1)/(N+ + 2) keep the probabilities away from exactly 0 and 1.
  EXPECT_LT(SvmModel::sigmoid(s.a * 3 + s.b), 1.0);
}

TEST(SvmModel, ProbabilitiesAreNormalised) {
  SvmModel m = small_model();
  m.platt_a = Eigen::VectorXd::Constant(4, -1.5);
  m.platt_b = Eigen::VectorXd::LinSpaced(4, -0.2, 0.2);
  Eigen::VectorXd dec(4);
  dec << 1.2, -0.5, -1.1, 0.1;
  Eigen::VectorXd p(4);
  m.probabilities(dec, p);
  EXPECT_NEAR(p.sum(), 1.0, 1e-15);
  EXPECT_EQ(SvmModel::argmax(p), 0);
  EXPECT_TRUE((p.array() > 0).all());
}

// ---- codec ----

std::vector<std::uint8_t> encode(const SvmModel& m) {
  detail::ByteWriter w;
  m.encode(w);
  return w.release();
}

SvmModel decode(const std::vector<std::uint8_t>& bytes) {
  detail::ByteReader r(bytes.data(), bytes.size(), "SVM section", 100);
  return SvmModel::decode(r);
}

TEST(SvmModelCodec, RoundTripIsBitIdentical) {
  SvmModel m = small_model();
  m.standardizer.enabled = true;
  m.standardizer.mean = Eigen::Vector3d(0.5, -1, 2);
  m.standardizer.scale = Eigen::Vector3d(1.5, 0.25, 3);
  m.platt_a = Eigen::VectorXd::Constant(4, -1.25);
  m.platt_b = Eigen::VectorXd::LinSpaced(4, -0.3, 0.3);
  const SvmModel back = decode(encode(m));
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
  EXPECT_FALSE(decode(encode(small_model())).has_probability());
}

void expect_format_error(const std::vector<std::uint8_t>& bytes, const std::string& fragment) {
  try {
    decode(bytes);
    ADD_FAILURE() << "no FormatError; expected '" << fragment << "'";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("SVM section at byte "), std::string::npos) << e.what();
  }
}

void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f64(std::vector<std::uint8_t>& b, std::size_t at, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  for (int i = 0; i < 8; ++i)
    b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(bits >> (8 * i));
}

TEST(SvmModelCodec, EveryTruncationIsAFormatError) {
  const auto bytes = encode(small_model());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_THROW(decode(cut), FormatError) << "length " << n;
  }
  EXPECT_NO_THROW(decode(bytes));
}

TEST(SvmModelCodec, CorruptFieldsAreRejectedWithOffsets) {
  const SvmModel m = small_model();
  const auto good = encode(m);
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
    decode(b);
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
  EXPECT_THROW(encode(dup), InvalidArgument);
}

TEST(SvmModel, ValidateNamesTheProblem) {
  SvmModel m = small_model();
  EXPECT_NO_THROW(m.validate());
  SvmModel bad = m;
  bad.bias.resize(3);
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = m;
  bad.coefficients(0, 0) = std::nan("");
  EXPECT_THROW(bad.validate(), InvalidArgument);
  bad = m;
  bad.class_names.resize(1);
  EXPECT_THROW(bad.validate(), InvalidArgument);
}

TEST(OneVsAll, AbsentClassGetsAConstantMachine) {
  const auto data = make_clusters(3, 30, 2, 1.0, 4);
  OneVsAllOptions o;
  const SvmModel m = train_one_vs_all(data.x, data.label, names(4), o);  // class3 has no frames
  EXPECT_EQ(m.bias(3), -1.0);
  EXPECT_TRUE((m.coefficients.col(3).array() == 0).all());
  Eigen::VectorXi bad = data.label;
  bad(0) = 9;
  EXPECT_THROW(train_one_vs_all(data.x, bad, names(4), o), InvalidArgument);
}

}  // namespace
}  // namespace imupose
