// The per-frame kernels with a runtime-dispatched AVX2 path (detail/cpu_dispatch.hpp), each as its
// portable (SSE2 in the default build) and its AVX2 version (the kernel expansion also AVX-512), at the sizes
// of the daemon's 6×500 model: the SVM's kernel row (2205 support vectors, d = 12) and one GP (M = 500, 35
// outputs), and the packed kernel expansion that the per-frame GP mean and SVM decision values run on.
// BM_LowerSolve500 path:2 is the packed layout the Estimator uses. BM_PredictFrame/far is a GP frame far from
// the training data, whose kernel values underflow: the case the subnormal flush of kernel_exp.hpp is for. In
// builds that target AVX2 themselves (or other CPUs) only the portable rows run. IMUPOSE_NO_AVX2=1 makes the
// library itself take the portable path.
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <chrono>
#include <random>
#include <vector>

#include "imupose/learn/detail/kernel_exp.hpp"
#include "imupose/learn/detail/kernel_expansion.hpp"
#include "imupose/learn/detail/lower_solve.hpp"
#include "imupose/learn/detail/squared_distances.hpp"
#include "imupose/learn/gp_training.hpp"

namespace {

using imupose::detail::kernel_exp_generic;
using imupose::detail::lower_solve_in_place_generic;
using imupose::detail::weighted_squared_distances_generic;

Eigen::MatrixXd gaussian(Eigen::Index rows, Eigen::Index cols, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  return Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return n01(rng); });
}

enum class Isa { kPortable, kAvx2, kAvx512 };

// True (and the benchmark marked skipped) when this build or CPU lacks the path.
bool skip_unless_available(benchmark::State& state, Isa isa) {
  if (isa == Isa::kPortable) return false;
#ifdef IMUPOSE_AVX2_DISPATCH
  if (isa == Isa::kAvx2 && imupose::detail::cpu_has_avx2()) return false;
  if (isa == Isa::kAvx512 && imupose::detail::cpu_has_avx512()) return false;
#endif
  state.SkipWithError(isa == Isa::kAvx2 ? "no AVX2 path in this build or on this CPU"
                                        : "no AVX-512 path in this build or on this CPU");
  return true;
}

// range(0): 0 portable, 1 AVX2.
bool skip_unless_available(benchmark::State& state) {
  return skip_unless_available(state, state.range(0) == 0 ? Isa::kPortable : Isa::kAvx2);
}

void BM_KernelExp2205(benchmark::State& state) {
  if (skip_unless_available(state)) return;
  const Eigen::VectorXd args = -gaussian(2205, 1, 1).array().abs();
  Eigen::VectorXd v(2205);
  for (auto _ : state) {
    v = args;
    if (state.range(0) == 0) kernel_exp_generic(v.data(), v.size());
#ifdef IMUPOSE_AVX2_DISPATCH
    else
      imupose::detail::kernel_exp_avx2(v.data(), v.size());
#endif
    benchmark::DoNotOptimize(v.data());
  }
}
BENCHMARK(BM_KernelExp2205)->ArgName("avx2")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_SquaredDistances2205x12(benchmark::State& state) {
  if (skip_unless_available(state)) return;
  const Eigen::MatrixXd x = gaussian(2205, 12, 2);
  const Eigen::VectorXd z = gaussian(12, 1, 3);
  Eigen::VectorXd out(2205);
  for (auto _ : state) {
    if (state.range(0) == 0) weighted_squared_distances_generic(x, z.data(), nullptr, out);
#ifdef IMUPOSE_AVX2_DISPATCH
    else
      imupose::detail::weighted_squared_distances_avx2(x.data(), x.outerStride(), x.rows(), x.cols(),
                                                       z.data(), nullptr, out.data());
#endif
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_SquaredDistances2205x12)->ArgName("avx2")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// range(0): 0 Eigen's solve, 1 AVX2 on column-major L, 2 AVX2 on the packed copy. range(1) = 1: L is
// evicted from the caches before each solve (a 64 MB sweep, not timed), as between frames of a
// daemon whose machine does other work; manual timing of the solve alone.
void BM_LowerSolve500(benchmark::State& state) {
  if (state.range(0) > 0 && skip_unless_available(state)) return;
  const Eigen::MatrixXd a = gaussian(500, 500, 4);
  const Eigen::MatrixXd l =
      Eigen::MatrixXd((a * a.transpose() / 500.0 + Eigen::MatrixXd::Identity(500, 500)).llt().matrixL());
  const imupose::detail::PackedLowerFactor packed(l);
  const Eigen::VectorXd b = gaussian(500, 1, 5);
  Eigen::VectorXd v(500);
  std::vector<char> sweep(state.range(1) == 1 ? 64U << 20U : 0U);
  for (auto _ : state) {
    for (std::size_t i = 0; i < sweep.size(); i += 64) sweep[i] = static_cast<char>(sweep[i] + 1);
    v = b;
    const auto t0 = std::chrono::steady_clock::now();
    if (state.range(0) == 0) lower_solve_in_place_generic(l, v);
#ifdef IMUPOSE_AVX2_DISPATCH
    else if (state.range(0) == 1)
      imupose::detail::lower_solve_in_place_avx2(l.data(), l.outerStride(), 500, v.data());
    else
      imupose::detail::packed_lower_solve_avx2(packed, v.data());
#endif
    benchmark::DoNotOptimize(v.data());
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
}
BENCHMARK(BM_LowerSolve500)
    ->ArgNames({"path", "cold"})
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

// The per-frame kernel expansion (detail/kernel_expansion.hpp) as the GP mean (range(1) = 0: M = 500,
// d = 8, D = 35) and the SVM decision values (1: 2000 support vectors, d = 8, 6 classes) evaluate it.
void BM_KernelExpansion(benchmark::State& state) {
  if (skip_unless_available(state, static_cast<Isa>(state.range(0)))) return;
  const bool gp = state.range(1) == 0;
  const Eigen::Index n = gp ? 500 : 2000;
  const Eigen::Index outputs = gp ? 35 : 6;
  const Eigen::MatrixXd x = gaussian(n, 8, 8);
  const Eigen::MatrixXd c = gaussian(n, outputs, 9);
  const imupose::detail::PackedKernelExpansion e(x, Eigen::VectorXd::Constant(8, gp ? 0.35 : 0.354), 0.0, c);
  const Eigen::MatrixXd probes = gaussian(8, 64, 10);  // one frame per column
  Eigen::VectorXd scaled(8);
  Eigen::VectorXd out(outputs);
  Eigen::Index i = 0;
  for (auto _ : state) {
    const double* z = probes.data() + 8 * (i++ & 63);
    if (state.range(0) == 0) e.evaluate_generic(z, scaled.data(), nullptr, out.data());
#ifdef IMUPOSE_AVX2_DISPATCH
    else if (state.range(0) == 1)
      e.evaluate_avx2(z, scaled.data(), nullptr, out.data());
    else
      e.evaluate_avx512(z, scaled.data(), nullptr, out.data());
#endif
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
// isa: 0 portable, 1 AVX2, 2 AVX-512.
BENCHMARK(BM_KernelExpansion)
    ->ArgNames({"isa", "svm"})
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

// One GP frame (mean + variance, M = 500, d = 12, D = 35) through the library's dispatch, near the
// training data (range(0) = 0) or far from it (1: every kernel value below 1e-300, flushed to 0).
void BM_PredictFrame(benchmark::State& state) {
  const Eigen::MatrixXd x = gaussian(500, 12, 6);
  const Eigen::MatrixXd y = gaussian(500, 35, 7);
  imupose::GpTrainOptions o;
  o.optimize = false;
  o.initial = imupose::SeKernelParams::isotropic(1.0, 0.5, 0.1);
  const imupose::GpModel m = imupose::train_gp("bench", x, y, o).model;
  imupose::GpScratch scratch(m);
  Eigen::VectorXd probe = x.row(3).transpose();
  if (state.range(0) == 1) probe.array() += 60.0;
  Eigen::VectorXd mean(35);
  double var = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(imupose::predict_frame(m, probe, mean, scratch, &var));
    benchmark::ClobberMemory();
  }
  state.counters["variance"] = var;
}
BENCHMARK(BM_PredictFrame)->ArgName("far")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
BENCHMARK_MAIN();
