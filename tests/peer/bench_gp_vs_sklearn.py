#!/usr/bin/env python3
"""Times the GP fit (full hyperparameter optimisation) of imupose against scikit-learn on the SAME data.

Usage:
  PY=$(scripts/peer-venv)
  $PY tests/peer/bench_gp_vs_sklearn.py [--bench build-h/tests/bench/bench_gp] [--sizes 250,500,1000,2000]
      [--threads 2] [--optimizer bfgs|cg] [--repetitions 3]

Steps (one run, same machine state): `bench_gp --dump-data=TMP` writes the benchmark's data sets
(M x 8 inputs, M x 35 targets, fixed seed); `bench_gp --benchmark_filter=BM_Fit/<M>/<threads>/<opt>/`
times our fit (median wall and CPU time, NLL); scikit-learn's GaussianProcessRegressor with
ConstantKernel*RBF + WhiteKernel (alpha=0, L-BFGS-B, no restarts) is fitted on the same standardised
inputs and centred targets (what imupose fits), with its BLAS limited to the same number of threads
(threadpoolctl), timed with time.perf_counter / process_time (median of the same number of runs).
The NLLs are the same quantity (Eq. 5 with constant, summed over the 35 outputs) and directly comparable.

Note: scikit-learn's gradient builds an M x M x 3 tensor and K^-1 per fit, so M = 2000 needs about 1 GB.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from threadpoolctl import threadpool_limits
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel


def load(path):
    raw = np.fromfile(path, dtype="<f8")
    m, d, dd = (int(v) for v in raw[:3])
    x = raw[3:3 + m * d].reshape(m, d)
    y = raw[3 + m * d:].reshape(m, dd)
    return x, y


def ours(bench, m, threads, optimizer, reps):
    opt = 1 if optimizer == "cg" else 0
    out = subprocess.run([bench, f"--benchmark_filter=BM_Fit/{m}/{threads}/{opt}/", "--benchmark_format=json",
                          f"--benchmark_repetitions={reps}"], check=True, capture_output=True, text=True)
    runs = [b for b in json.loads(out.stdout)["benchmarks"] if b.get("run_type") == "iteration"]
    def unit(b):
        return {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}[b["time_unit"]]
    wall = float(np.median([b["real_time"] * unit(b) for b in runs]))
    cpu = float(np.median([b["cpu_time"] * unit(b) for b in runs]))
    return wall, cpu, runs[0]["nll"], int(runs[0]["evaluations"])


def sklearn_fit(x, y):
    z = (x - x.mean(axis=0)) / x.std(axis=0)
    yc = y - y.mean(axis=0)
    alpha2 = float(np.mean(yc**2))
    kernel = (ConstantKernel(alpha2, (1e-5, 1e5)) * RBF(float(np.sqrt(x.shape[1])), (1e-5, 1e5))
              + WhiteKernel(0.1 * alpha2, (1e-8, 1e5)))
    gp = GaussianProcessRegressor(kernel=kernel, alpha=0.0, normalize_y=False, n_restarts_optimizer=0)
    t0, c0 = time.perf_counter(), time.process_time()
    gp.fit(z, yc)
    return time.perf_counter() - t0, time.process_time() - c0, -gp.log_marginal_likelihood_value_, gp.kernel_


def main():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default=os.path.join(root, "build-h", "tests", "bench", "bench_gp"))
    ap.add_argument("--sizes", default="250,500,1000,2000")
    ap.add_argument("--threads", type=int, default=2, help="threads of our fit and of scikit-learn's BLAS")
    ap.add_argument("--optimizer", choices=["bfgs", "cg"], default="bfgs")
    ap.add_argument("--repetitions", type=int, default=3, help="runs per size up to M = 500 (larger: 1)")
    args = ap.parse_args()
    if not os.access(args.bench, os.X_OK):
        sys.exit(f"bench_gp not found at {args.bench} (build it: ninja -C <build> bench_gp, or pass --bench)")
    sizes = [int(s) for s in args.sizes.split(",")]
    print(f"threads {args.threads}, ours: {args.optimizer}; ratio = scikit-learn time / ours")
    print(f"{'M':>5} {'ours wall s':>11} {'ours cpu s':>10} {'sk wall s':>9} {'sk cpu s':>9} {'wall ratio':>10} "
          f"{'cpu ratio':>9} {'NLL ours':>14} {'NLL sklearn':>14} {'ours-sk':>10}")
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([args.bench, f"--dump-data={tmp}"], check=True)
        for m in sizes:
            x, y = load(os.path.join(tmp, f"fit_{m}.f64"))
            reps = args.repetitions if m <= 500 else 1
            o_wall, o_cpu, o_nll, evals = ours(args.bench, m, args.threads, args.optimizer, reps)
            with threadpool_limits(limits=args.threads):
                fits = [sklearn_fit(x, y) for _ in range(reps)]
            s_wall = float(np.median([f[0] for f in fits]))
            s_cpu = float(np.median([f[1] for f in fits]))
            s_nll, s_kernel = fits[0][2], fits[0][3]
            print(f"{m:5d} {o_wall:11.3f} {o_cpu:10.3f} {s_wall:9.3f} {s_cpu:9.3f} {s_wall / o_wall:10.1f} "
                  f"{s_cpu / o_cpu:9.1f} {o_nll:14.4f} {s_nll:14.4f} {o_nll - s_nll:10.3g}", flush=True)
            print(f"      sklearn kernel: {s_kernel}; ours: {evals} likelihood evaluations", flush=True)


if __name__ == "__main__":
    main()
