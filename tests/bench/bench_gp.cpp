// GP benchmarks: fit with full hyperparameter optimisation for M in {100, 250, 500, 1000,
// 2000}, d = 8, D = 35; single-frame mean and mean+variance at M = 500; model load of 6 activities x
// M = 500. Synthetic but realistic data: 8 sensor-like inputs driven by a 3-dof latent motion, 35
// smooth joint-angle-like outputs, noise, fixed seed.
//
//   bench_gp [benchmark flags]          run the benchmarks
//   bench_gp --dump-data=DIR            write the fit data sets (DIR/fit_<M>.f64) for
//                                       tests/peer/bench_gp_vs_sklearn.py, which times scikit-learn on
//                                       exactly the same numbers
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>

#include "imupose/core/detail/random.hpp"
#include "imupose/learn/gp_training.hpp"
#include "imupose/model/model_file.hpp"

namespace {

constexpr int kD = 8;
constexpr int kOut = 35;

struct Data {
  Eigen::MatrixXd x, y;
};

// splitmix64-based uniform [-1, 1), identical on every platform (core/detail/random.hpp).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  double uniform() { return 2.0 * imupose::detail::uniform_below_one(imupose::detail::splitmix64(s_)) - 1.0; }

 private:
  std::uint64_t s_;
};

Data make_data(int m, std::uint64_t seed = 42) {
  Rng rng(seed);
  Eigen::MatrixXd a(3, kD), w(kD, kOut);
  Eigen::VectorXd b(kD);
  for (int i = 0; i < a.size(); ++i) a.data()[i] = 1.5 * rng.uniform();
  for (int i = 0; i < b.size(); ++i) b(i) = rng.uniform();
  for (int i = 0; i < w.size(); ++i) w.data()[i] = 0.8 * rng.uniform();
  Data d;
  Eigen::MatrixXd u(m, 3);
  for (int i = 0; i < u.size(); ++i) u.data()[i] = rng.uniform();
  d.x = ((u * a).rowwise() + b.transpose()).array().sin().matrix();
  for (int i = 0; i < d.x.size(); ++i) d.x.data()[i] += 0.02 * rng.uniform();  // sensor noise
  d.y = 0.5 * (d.x * w).array().sin().matrix();
  for (int i = 0; i < d.y.size(); ++i) d.y.data()[i] += 0.05 * rng.uniform();  // target noise
  return d;
}

const Data& data(int m) {
  static std::map<int, Data> cache;
  auto it = cache.find(m);
  if (it == cache.end()) it = cache.emplace(m, make_data(m)).first;
  return it->second;
}

// Args: M, threads, optimiser (0 BFGS, 1 CG).
void BM_Fit(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  const Data& d = data(m);
  imupose::GpTrainOptions opt;
  opt.threads = static_cast<unsigned>(state.range(1));
  opt.optimizer = state.range(2) != 0 ? imupose::GpOptimizer::kCg : imupose::GpOptimizer::kBfgs;
  imupose::GpTrainReport rep;
  for (auto _ : state) {
    rep = imupose::train_gp("bench", d.x, d.y, opt).report;
    // Not DoNotOptimize(rep.nll): Google Benchmark 1.7's "+r,m" asm constraint corrupts a double
    // held in a register with GCC 12 (the counter then shows garbage).
    benchmark::ClobberMemory();
  }
  state.counters["nll"] = rep.nll;
  state.counters["evaluations"] = rep.evaluations;
  state.counters["gradients"] = rep.gradient_evaluations;
  state.counters["warm_start_evaluations"] = rep.warm_start_evaluations;
  state.counters["iterations"] = rep.iterations;
  state.counters["converged"] = rep.converged ? 1 : 0;
  state.counters["gamma"] = rep.params.gamma();
  state.counters["ms_per_eval"] = 1e3 * rep.seconds / rep.evaluations;
}
BENCHMARK(BM_Fit)
    ->ArgsProduct({{100, 250, 500}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_Fit)
    ->ArgsProduct({{1000, 2000}, {1, 2}, {0, 1}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Args: M, with gradient, threads. θ alternates between two values, so no call reuses the previous
// factor.
void BM_Likelihood(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  const Data& d = data(m);
  const Eigen::MatrixXd yc = d.y.rowwise() - d.y.colwise().mean();
  const imupose::Standardizer s = imupose::Standardizer::fit(d.x);
  imupose::GpLikelihood lik(s.apply(d.x), yc, imupose::KernelKind::kIsotropic,
                            static_cast<unsigned>(state.range(2)));
  const imupose::SeKernelParams p[2] = {imupose::SeKernelParams::isotropic(0.4, 2.0, 0.05),
                                        imupose::SeKernelParams::isotropic(0.4, 2.0, 0.0501)};
  Eigen::VectorXd g;
  int i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(lik.evaluate(p[i++ & 1], state.range(1) != 0 ? &g : nullptr));
}
BENCHMARK(BM_Likelihood)
    ->ArgsProduct({{500, 2000}, {0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

const imupose::GpModel& model500() {
  static const imupose::GpModel m = imupose::train_gp("bench", data(500).x, data(500).y).model;
  return m;
}

void BM_PredictMeanFrame(benchmark::State& state) {
  const imupose::GpModel& m = model500();
  imupose::GpScratch scratch(m);
  Eigen::VectorXd out(kOut);
  const Eigen::MatrixXd probe = make_data(64, 7).x;
  Eigen::VectorXd x(kD);
  int i = 0;
  for (auto _ : state) {
    x = probe.row(i++ & 63).transpose();
    benchmark::DoNotOptimize(imupose::predict_frame(m, x, out, scratch));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PredictMeanFrame)->Unit(benchmark::kMicrosecond);

void BM_PredictMeanVarianceFrame(benchmark::State& state) {
  const imupose::GpModel& m = model500();
  imupose::GpScratch scratch(m);
  Eigen::VectorXd out(kOut);
  const Eigen::MatrixXd probe = make_data(64, 7).x;
  Eigen::VectorXd x(kD);
  double var = 0;
  int i = 0;
  for (auto _ : state) {
    x = probe.row(i++ & 63).transpose();
    benchmark::DoNotOptimize(imupose::predict_frame(m, x, out, scratch, &var));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PredictMeanVarianceFrame)->Unit(benchmark::kMicrosecond);

void BM_PredictMeanBatch(benchmark::State& state) {
  const imupose::GpModel& m = model500();
  const Eigen::MatrixXd probe = make_data(1000, 7).x;
  for (auto _ : state) benchmark::DoNotOptimize(imupose::predict_mean(m, probe));
  state.SetItemsProcessed(state.iterations() * probe.rows());
}
BENCHMARK(BM_PredictMeanBatch)->Unit(benchmark::kMillisecond);

const std::vector<std::uint8_t>& six_activity_file() {
  static const std::vector<std::uint8_t> bytes = [] {
    imupose::Model model;
    const imupose::GpModel& g = model500();
    for (int a = 0; a < 6; ++a) {
      imupose::GpModel c = g;
      c.activity = "activity" + std::to_string(a);
      model.activities.push_back(std::move(c));
    }
    return imupose::model_to_bytes(model);
  }();
  return bytes;
}

void BM_LoadModel6x500(benchmark::State& state) {
  const auto& bytes = six_activity_file();
  const std::string path = "/tmp/imupose_bench_gp_model.imp";
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  for (auto _ : state) benchmark::DoNotOptimize(imupose::load_model(path));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
  state.counters["file_MB"] = static_cast<double>(bytes.size()) / 1e6;
  std::remove(path.c_str());
}
BENCHMARK(BM_LoadModel6x500)->Unit(benchmark::kMillisecond);

int dump_data(const std::string& dir) {
  for (int m : {100, 250, 500, 1000, 2000}) {
    const Data& d = data(m);
    const std::string path = dir + "/fit_" + std::to_string(m) + ".f64";
    std::ofstream f(path, std::ios::binary);
    // Header: M, d, D as f64, then X and Y row-major f64 (little-endian on every supported machine).
    const double dims[3] = {static_cast<double>(m), kD, kOut};
    f.write(reinterpret_cast<const char*>(dims), sizeof dims);
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> x = d.x, y = d.y;
    f.write(reinterpret_cast<const char*>(x.data()), static_cast<std::streamsize>(sizeof(double) * x.size()));
    f.write(reinterpret_cast<const char*>(y.data()), static_cast<std::streamsize>(sizeof(double) * y.size()));
    if (!f) {
      std::fprintf(stderr, "bench_gp: cannot write %s\n", path.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], "--dump-data=", 12) == 0) return dump_data(argv[i] + 12);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
