// SVM training and per-frame classification speed.
//
// Training data: 6 classes x 3000 frames x 8 features, overlapping Gaussian clusters. When
// IMUPOSE_SVM_BENCH_DATA names a file written by tests/peer/bench_svm_vs_libsvm.py, that file is used, so
// the script can time libsvm on exactly the same data in the same run and print the ratio; otherwise
// an equivalent set is generated here (fixed seed). Features are standardised before timing starts.
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "imupose/core/standardizer.hpp"
#include "imupose/learn/estimator.hpp"
#include "imupose/learn/gp_training.hpp"
#include "imupose/learn/svm_cross_validation.hpp"
#include "imupose/learn/svm_training.hpp"

namespace {

struct BenchData {
  Eigen::MatrixXd train_x;
  Eigen::VectorXi train_label;
  Eigen::MatrixXd test_x;
  Eigen::VectorXi test_label;
  int classes = 6;
  std::string source;
};

bool read_file(const std::string& path, BenchData& d) {
  std::ifstream in(path);
  int n_train = 0;
  int n_test = 0;
  int dim = 0;
  if (!(in >> n_train >> n_test >> dim >> d.classes)) return false;
  auto read = [&](Eigen::MatrixXd& x, Eigen::VectorXi& lab, int n) {
    x.resize(n, dim);
    lab.resize(n);
    for (int i = 0; i < n; ++i) {
      in >> lab(i);
      for (int k = 0; k < dim; ++k) in >> x(i, k);
    }
  };
  read(d.train_x, d.train_label, n_train);
  read(d.test_x, d.test_label, n_test);
  d.source = path;
  return static_cast<bool>(in);
}

void generate(BenchData& d) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n01;
  const int k = 6;
  const int dim = 8;
  Eigen::MatrixXd centres(k, dim);
  for (int c = 0; c < k; ++c)
    for (int j = 0; j < dim; ++j) centres(c, j) = 1.5 * n01(rng);
  auto make = [&](Eigen::MatrixXd& x, Eigen::VectorXi& lab, int per) {
    x.resize(Eigen::Index{k} * per, dim);
    lab.resize(Eigen::Index{k} * per);
    for (int c = 0; c < k; ++c)
      for (int i = 0; i < per; ++i) {
        for (int j = 0; j < dim; ++j) x(c * per + i, j) = centres(c, j) + n01(rng);
        lab(c * per + i) = c;
      }
  };
  make(d.train_x, d.train_label, 3000);
  make(d.test_x, d.test_label, 500);
  d.source = "generated";
}

const BenchData& data() {
  static const BenchData cached = [] {
    BenchData b;
    const char* path = std::getenv("IMUPOSE_SVM_BENCH_DATA");
    if (path == nullptr || !read_file(path, b)) generate(b);
    const imupose::Standardizer s = imupose::Standardizer::fit(b.train_x);
    b.train_x = s.apply(b.train_x);
    b.test_x = s.apply(b.test_x);
    return b;
  }();
  return cached;
}

std::vector<std::string> class_names(int n) {
  std::vector<std::string> v;
  v.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) v.push_back("c" + std::to_string(k));
  return v;
}

// Six one-vs-all problems, C = 1, gamma = 1/d (libsvm defaults), epsilon 1e-3, 100 MB cache, shrinking.
void BM_TrainSixOneVsAll(benchmark::State& state) {
  const BenchData& d = data();
  imupose::OneVsAllOptions o;
  o.c = 1.0;
  o.gamma = 1.0 / static_cast<double>(d.train_x.cols());
  o.epsilon = 1e-3;
  o.cache_bytes = 100U << 20U;
  o.threads = static_cast<unsigned>(state.range(0));
  imupose::SvmModel m;
  imupose::OneVsAllReport rep;
  for (auto _ : state) {
    m = imupose::train_one_vs_all(d.train_x, d.train_label, class_names(d.classes), o, &rep);
    benchmark::DoNotOptimize(m.bias.data());
  }
  imupose::SvmWorkspace ws = m.workspace();
  int correct = 0;
  for (Eigen::Index i = 0; i < d.test_x.rows(); ++i)
    if (m.predict(d.test_x.row(i).transpose(), ws) == d.test_label(i)) ++correct;
  std::int64_t iterations = 0;
  for (const auto& r : rep.machines) iterations += r.iterations;
  state.counters["test_accuracy"] = static_cast<double>(correct) / static_cast<double>(d.test_x.rows());
  state.counters["union_sv"] = static_cast<double>(m.num_support_vectors());
  state.counters["smo_iterations"] = static_cast<double>(iterations);
  state.counters["frames"] = static_cast<double>(d.train_x.rows());
  state.SetLabel(d.source);
}
BENCHMARK(BM_TrainSixOneVsAll)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3);

// Cross-validated training (2 C x 2 gamma, 3 folds, 1 thread) on an even stride of about 2400 frames
// (2571 of the generated 18000), with one shared kernel table per gamma (arg 1) or kernel rows
// computed in every solver (arg 0). The results are bit-identical, so the difference is the repeated
// distance and exponential work alone.
void BM_CrossValidate(benchmark::State& state) {
  const BenchData& d = data();
  const Eigen::Index stride = std::max<Eigen::Index>(1, d.train_x.rows() / 2400);
  Eigen::MatrixXd x(d.train_x.rows() / stride, d.train_x.cols());
  Eigen::VectorXi label(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    x.row(i) = d.train_x.row(i * stride);
    label(i) = d.train_label(i * stride);
  }
  imupose::SvmTrainOptions o;
  o.standardize = false;  // already standardised
  o.c_grid = {1, 30};
  o.gamma_grid = {0.05, 0.5};
  o.folds = 3;
  o.threads = 1;
  o.cv_kernel_table_bytes = state.range(0) != 0 ? imupose::SvmTrainOptions{}.cv_kernel_table_bytes : 0;
  imupose::SvmTrainResult r;
  for (auto _ : state) {
    r = imupose::train_svm(x, label, class_names(d.classes), o);
    benchmark::DoNotOptimize(r.model.bias.data());
  }
  state.counters["cv_accuracy"] = r.report.cv_accuracy;
  state.counters["kernel_table"] = state.range(0);
  state.counters["frames"] = static_cast<double>(x.rows());
  state.SetLabel(d.source);
}
BENCHMARK(BM_CrossValidate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3);

// Per-frame classification with a given number of support vectors (union), 6 classes, d = 8.
void BM_ClassifyFrame(benchmark::State& state) {
  const Eigen::Index s = state.range(0);
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  imupose::SvmModel m;
  m.class_names = class_names(6);
  m.gamma = 0.125;
  m.c = 1;
  m.support_vectors = Eigen::MatrixXd::NullaryExpr(s, 8, [&] { return n01(rng); });
  m.coefficients = Eigen::MatrixXd::NullaryExpr(s, 6, [&] { return n01(rng); });
  m.bias = Eigen::VectorXd::Zero(6);
  m.standardizer = imupose::Standardizer::fit(m.support_vectors);
  m.validate();
  imupose::SvmWorkspace ws = m.workspace();
  Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(8, [&] { return n01(rng); });
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.predict(x, ws));
    x(0) += 1e-9;
  }
}
BENCHMARK(BM_ClassifyFrame)->Arg(500)->Arg(2000)->Arg(4000)->Unit(benchmark::kMicrosecond);

imupose::SvmModel synthetic_svm(Eigen::Index s, int classes, int dim, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  imupose::SvmModel m;
  m.class_names = class_names(classes);
  m.gamma = 1.0 / dim;
  m.c = 1;
  m.support_vectors = Eigen::MatrixXd::NullaryExpr(s, dim, [&] { return n01(rng); });
  m.coefficients = Eigen::MatrixXd::NullaryExpr(s, classes, [&] { return 0.01 * n01(rng); });
  m.bias = Eigen::VectorXd::Constant(classes, -1.0);
  m.standardizer = imupose::Standardizer::fit(m.support_vectors);
  return m;
}

// The Estimator of the update benchmarks: SVM with `support_vectors` (6 classes) + 15-frame histogram +
// 6 activity GPs of M = 500, d = 8, D = 35; `active` = 1: class 0 always wins, 2: classes 0 and 1
// share the decision by the SV terms, so the window blends two GPs.
imupose::Estimator update_benchmark_estimator(Eigen::Index support_vectors, int active) {
  const int classes = 6;
  const int dim = 8;
  const int outputs = 35;
  const Eigen::Index m_train = 500;
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  std::vector<imupose::GpModel> gps;
  for (int a = 0; a < classes; ++a) {
    const Eigen::MatrixXd x = Eigen::MatrixXd::NullaryExpr(m_train, dim, [&] { return n01(rng); });
    const Eigen::MatrixXd y = Eigen::MatrixXd::NullaryExpr(m_train, outputs, [&] { return n01(rng); });
    imupose::GpTrainOptions o;
    o.optimize = false;
    o.initial = imupose::SeKernelParams::isotropic(1.0, 2.0, 0.1);
    gps.push_back(imupose::train_gp("c" + std::to_string(a), x, y, o).model);
  }
  imupose::SvmModel svm = synthetic_svm(support_vectors, classes, dim, 11);
  svm.bias(0) = 100.0;
  if (active == 2) svm.bias(1) = 100.0;
  return imupose::Estimator(gps, svm, imupose::WindowSettings{});
}

std::vector<Eigen::VectorXd> update_benchmark_frames() {
  std::mt19937 rng(8);
  std::normal_distribution<double> n01;
  std::vector<Eigen::VectorXd> frames;
  for (int i = 0; i < 64; ++i) frames.push_back(Eigen::VectorXd::NullaryExpr(8, [&] { return n01(rng); }));
  return frames;
}

void set_percentiles(benchmark::State& state, std::vector<double>& us) {
  std::sort(us.begin(), us.end());
  if (us.empty()) return;
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[us.size() * 99 / 100];
}

// Full Estimator::update (update_benchmark_estimator with range(0) support vectors and range(1)
// active GPs). Counters p50/p99 are per-update wall times measured around each call.
void BM_EstimatorUpdate(benchmark::State& state) {
  imupose::Estimator est = update_benchmark_estimator(state.range(0), static_cast<int>(state.range(1)));
  const std::vector<Eigen::VectorXd> frames = update_benchmark_frames();
  std::vector<double> us;
  us.reserve(1 << 20);
  std::size_t i = 0;
  double evaluated = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    est.update(frames[i++ % frames.size()]);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(est.mean().data());
    evaluated += est.evaluated_models();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  set_percentiles(state, us);
  state.counters["gps_evaluated"] = evaluated / static_cast<double>(state.iterations());
}
BENCHMARK(BM_EstimatorUpdate)
    ->Args({500, 1})
    ->Args({2000, 1})
    ->Args({2000, 2})
    ->Unit(benchmark::kMicrosecond);

// The same update, with the calls that overlap a pre-emption left out of p50/p99: those during which
// the kernel switched the thread out, and those right after it was (its caches then hold the other
// task's data: the update's ~0.5 MB of packed models come back from L3). Both are told by the thread's
// involuntary context-switch count (getrusage RUSAGE_THREAD, read outside the timed interval) and
// counted in `preempted_share` and `after_preemption_share`. On a machine shared with other work this
// separates the update's own spread from the waits for a core and their cold caches. Per-iteration
// times include the two getrusage calls; use BM_EstimatorUpdate for those.
void BM_EstimatorUpdateUnpreempted(benchmark::State& state) {
  imupose::Estimator est = update_benchmark_estimator(state.range(0), static_cast<int>(state.range(1)));
  const std::vector<Eigen::VectorXd> frames = update_benchmark_frames();
  std::vector<double> us;
  us.reserve(1 << 20);
  std::size_t i = 0;
  std::int64_t during = 0;
  std::int64_t after_switch = 0;
  rusage before{};
  rusage after{};
  getrusage(RUSAGE_THREAD, &after);
  for (auto _ : state) {
    const long last = after.ru_nivcsw;
    getrusage(RUSAGE_THREAD, &before);
    const auto t0 = std::chrono::steady_clock::now();
    est.update(frames[i++ % frames.size()]);
    const auto t1 = std::chrono::steady_clock::now();
    getrusage(RUSAGE_THREAD, &after);
    benchmark::DoNotOptimize(est.mean().data());
    if (after.ru_nivcsw != before.ru_nivcsw)
      ++during;
    else if (before.ru_nivcsw != last)
      ++after_switch;
    else if (us.size() < us.capacity())
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  set_percentiles(state, us);
  const auto n = static_cast<double>(state.iterations());
  state.counters["preempted_share"] = static_cast<double>(during) / n;
  state.counters["after_preemption_share"] = static_cast<double>(after_switch) / n;
}
BENCHMARK(BM_EstimatorUpdateUnpreempted)->Args({2000, 1})->Args({2000, 2})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
