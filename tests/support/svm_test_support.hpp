// Shared helpers for the SVM tests: deterministic synthetic clusters, numbered class names, a small
// trained one-vs-all model, and a double-precision KKT check.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "imupose/learn/svm_training.hpp"

namespace imupose::test {

/// `per_class` samples per class around `classes` centres spread in d dimensions (overlapping).
struct Clusters {
  Eigen::MatrixXd x;
  Eigen::VectorXi label;  // 0..classes-1
};

inline Clusters make_clusters(int classes, int per_class, int d, double spread, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::MatrixXd centres(classes, d);
  for (int c = 0; c < classes; ++c)
    for (int k = 0; k < d; ++k) centres(c, k) = 2.0 * n01(rng);
  Clusters out;
  out.x.resize(classes * per_class, d);
  out.label.resize(classes * per_class);
  // Interleave classes so every prefix holds all of them.
  for (int i = 0; i < per_class; ++i)
    for (int c = 0; c < classes; ++c) {
      const int row = i * classes + c;
      for (int k = 0; k < d; ++k) out.x(row, k) = centres(c, k) + spread * n01(rng);
      out.label(row) = c;
    }
  return out;
}

/// "<prefix>0", "<prefix>1", ...: n class names.
inline std::vector<std::string> numbered_names(const std::string& prefix, int n) {
  std::vector<std::string> v;
  v.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) v.push_back(prefix + std::to_string(k));
  return v;
}

/// Four overlapping classes "class0".."class3" in 3 dimensions, C = 10, gamma = 0.5.
inline SvmModel small_one_vs_all_model(OneVsAllReport* report = nullptr) {
  const Clusters data = make_clusters(4, 40, 3, 1.2, 21);
  OneVsAllOptions o;
  o.c = 10;
  o.gamma = 0.5;
  return train_one_vs_all(data.x, data.label, numbered_names("class", 4), o, report);
}

inline Eigen::VectorXi one_vs_all(const Eigen::VectorXi& label, int positive) {
  Eigen::VectorXi y(label.size());
  for (Eigen::Index i = 0; i < label.size(); ++i) y(i) = label(i) == positive ? 1 : -1;
  return y;
}

struct KktReport {
  double violation = 0;     // m(alpha) - M(alpha) with an exactly computed gradient
  double equality = 0;      // |y' alpha|
  double bound_excess = 0;  // max amount alpha leaves [0, C_i]
  double objective = 0;     // 1/2 a'Qa - e'a
};

/// Recomputes the gradient of the dual in double from scratch (no cache, no shrinking).
inline KktReport check_kkt(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, const Eigen::VectorXd& alpha,
                           double gamma, double c_pos, double c_neg) {
  const Eigen::Index l = x.rows();
  Eigen::VectorXd grad = -Eigen::VectorXd::Ones(l);
  for (Eigen::Index j = 0; j < l; ++j) {
    if (alpha(j) == 0) continue;
    for (Eigen::Index i = 0; i < l; ++i)
      grad(i) += y(i) * y(j) * std::exp(-gamma * (x.row(i) - x.row(j)).squaredNorm()) * alpha(j);
  }
  KktReport r;
  double up = -std::numeric_limits<double>::infinity();
  double low = -std::numeric_limits<double>::infinity();
  for (Eigen::Index t = 0; t < l; ++t) {
    const double c = y(t) > 0 ? c_pos : c_neg;
    const bool at_upper = alpha(t) >= c;
    const bool at_lower = alpha(t) <= 0;
    const double yg = -y(t) * grad(t);  // -y_t grad_t
    if ((y(t) > 0 && !at_upper) || (y(t) < 0 && !at_lower)) up = std::max(up, yg);
    if ((y(t) > 0 && !at_lower) || (y(t) < 0 && !at_upper)) low = std::max(low, -yg);
    r.equality += y(t) * alpha(t);
    r.bound_excess = std::max({r.bound_excess, -alpha(t), alpha(t) - c});
  }
  r.equality = std::abs(r.equality);
  r.violation = up + low;
  r.objective = 0.5 * alpha.dot(grad - Eigen::VectorXd::Ones(l));
  return r;
}

}  // namespace imupose::test

#include <fstream>
#include <string>
#include <vector>

namespace imupose::test {

/// One case written by tests/peer/libsvm_reference.py.
struct LibsvmReference {
  int classes = 0;
  double c = 0;
  double gamma = 0;
  double epsilon = 0;
  Eigen::MatrixXd train_x;
  Eigen::VectorXi train_label;
  Eigen::MatrixXd test_x;
  Eigen::VectorXi test_label;
  std::vector<double> objective;
  std::vector<double> b;
  std::vector<int> n_sv;
  std::vector<Eigen::VectorXd> decision;  // per class, on test_x
};

inline bool read_libsvm_reference(const std::string& path, LibsvmReference& ref) {
  std::ifstream in(path);
  std::string magic;
  int version = 0;
  int n_train = 0;
  int n_test = 0;
  int d = 0;
  if (!(in >> magic >> version) || magic != "imupose-svm-reference" || version != 1) return false;
  if (!(in >> ref.classes >> n_train >> n_test >> d >> ref.c >> ref.gamma >> ref.epsilon)) return false;
  auto read_set = [&](Eigen::MatrixXd& x, Eigen::VectorXi& lab, int n) {
    x.resize(n, d);
    lab.resize(n);
    for (int i = 0; i < n; ++i) {
      in >> lab(i);
      for (int k = 0; k < d; ++k) in >> x(i, k);
    }
    return static_cast<bool>(in);
  };
  if (!read_set(ref.train_x, ref.train_label, n_train) || !read_set(ref.test_x, ref.test_label, n_test))
    return false;
  for (int k = 0; k < ref.classes; ++k) {
    int idx = 0;
    double obj = 0;
    double b = 0;
    int nsv = 0;
    if (!(in >> idx >> obj >> b >> nsv) || idx != k) return false;
    Eigen::VectorXd dec(n_test);
    for (int i = 0; i < n_test; ++i) in >> dec(i);
    ref.objective.push_back(obj);
    ref.b.push_back(b);
    ref.n_sv.push_back(nsv);
    ref.decision.push_back(dec);
  }
  return static_cast<bool>(in);
}

inline std::string source_dir() {
#ifdef IMUPOSE_SOURCE_DIR
  return IMUPOSE_SOURCE_DIR;
#else
  return ".";
#endif
}

/// Reads tests/data/svm_reference/<name>.txt; returns the path on failure (empty on success).
inline std::string load_libsvm_case(const std::string& name, LibsvmReference& ref) {
  const std::string path = source_dir() + "/tests/data/svm_reference/" + name + ".txt";
  return read_libsvm_reference(path, ref) ? std::string() : path;
}

/// f(p) = sum_i alpha_i y_i exp(-gamma |x_i - p|^2) + b, computed directly from a binary solution.
template <typename P>
double binary_decision(const Eigen::MatrixXd& x, const Eigen::VectorXi& y, const Eigen::VectorXd& alpha,
                       double b, double gamma, const Eigen::MatrixBase<P>& p) {
  double f = b;
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    if (alpha(i) > 0) f += alpha(i) * y(i) * std::exp(-gamma * (x.row(i) - p).squaredNorm());
  return f;
}

}  // namespace imupose::test
