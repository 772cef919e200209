#!/usr/bin/env python3
"""Times libsvm and imupose's SMO on the same six one-vs-all problems in the same run.

Usage:  PY=$(scripts/peer-venv) && $PY tests/peer/bench_svm_vs_libsvm.py [--bench build/tests/bench/bench_svm]

Generates 6 classes x 3000 training frames x 8 features (overlapping Gaussian clusters, fixed seed) plus
500 test frames per class, writes them once to a text file that both sides read, standardises with the
training mean / population std (bench_svm does the same), then:
  * libsvm: svm_train -s 0 -t 2 -c 1 -g 1/8 -e 0.001 -m 100 -h 1 for each class against the rest
    (single thread; the time covers svm_train only), test accuracy = argmax of the 6 decision values;
  * imupose: bench_svm's BM_TrainSixOneVsAll/1 (single thread, same C, gamma, epsilon, cache,
    shrinking), with IMUPOSE_SVM_BENCH_DATA pointing at the file.
Prints the medians over --repeats runs, the time ratio imupose/libsvm and both test accuracies.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

# The libsvm-official wheels are built with OpenMP and use every core for the kernel evaluations
# unless told otherwise; the comparison is one thread against one (set before libsvm is loaded).
os.environ["OMP_NUM_THREADS"] = "1"

import numpy as np
from libsvm.svmutil import svm_parameter, svm_predict, svm_problem, svm_train


def make_data(path, seed=1, classes=6, per_train=3000, per_test=500, d=8):
    rng = np.random.default_rng(seed)
    centres = 1.5 * rng.standard_normal((classes, d))
    def make(per):
        x = np.vstack([centres[c] + rng.standard_normal((per, d)) for c in range(classes)])
        return x, np.repeat(np.arange(classes), per)
    xtr, ltr = make(per_train)
    xte, lte = make(per_test)
    with open(path, "w") as f:
        f.write(f"{len(xtr)} {len(xte)} {d} {classes}\n")
        for lab, x in ((ltr, xtr), (lte, xte)):
            for i in range(len(x)):
                f.write(f"{lab[i]} " + " ".join(repr(float(v)) for v in x[i]) + "\n")
    return xtr, ltr, xte, lte


def libsvm_run(xtr, ltr, xte, lte, classes):
    mean, std = xtr.mean(axis=0), xtr.std(axis=0)
    ztr = (xtr - mean) / std
    zte = (xte - mean) / std
    rtr = [{j + 1: float(v) for j, v in enumerate(r)} for r in ztr]
    rte = [{j + 1: float(v) for j, v in enumerate(r)} for r in zte]
    gamma = 1.0 / xtr.shape[1]
    param = svm_parameter(f"-s 0 -t 2 -c 1 -g {gamma!r} -e 0.001 -m 100 -h 1 -q")
    problems = [svm_problem([1 if v == k else -1 for v in ltr], rtr) for k in range(classes)]
    t0, c0 = time.perf_counter(), time.process_time()
    models = [svm_train(p, param) for p in problems]
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    dec = np.zeros((len(zte), classes))
    nsv = 0
    for k, m in enumerate(models):
        sign = 1.0 if m.get_labels()[0] == 1 else -1.0
        _, _, v = svm_predict([0] * len(rte), rte, m, "-q")
        dec[:, k] = sign * np.array([x[0] for x in v])
        nsv += m.get_nr_sv()
    acc = float((dec.argmax(axis=1) == lte).mean())
    return wall, cpu, acc, nsv


def imupose_run(bench, path):
    env = dict(os.environ, IMUPOSE_SVM_BENCH_DATA=path)
    out = subprocess.run([bench, "--benchmark_filter=BM_TrainSixOneVsAll/1/", "--benchmark_format=json",
                          "--benchmark_repetitions=1"], env=env, check=True, capture_output=True,
                         text=True).stdout
    runs = [b for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]
    if not runs or runs[0].get("label") != path:
        sys.exit(f"bench_svm did not read {path} (label {runs[0].get('label') if runs else None})")
    to_s = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}
    r = runs[0]
    return (r["real_time"] * to_s[r["time_unit"]], r["cpu_time"] * to_s[r["time_unit"]], r["test_accuracy"],
            r["union_sv"])


def main():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default=os.path.join(root, "build", "tests", "bench", "bench_svm"))
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    if not os.access(args.bench, os.X_OK):
        sys.exit(f"{args.bench} not found: build the bench_svm target first")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "svm_bench_data.txt")
        xtr, ltr, xte, lte = make_data(path)
        # Alternate the two sides so a change of machine load affects both alike; CPU time (single
        # thread on both sides) is the steadier measure on a shared machine, wall time is shown too.
        ours, lib = [], []
        for _ in range(args.repeats):
            ours.append(imupose_run(args.bench, path))
            lib.append(libsvm_run(xtr, ltr, xte, lte, 6))
    med = lambda rows, i: statistics.median(r[i] for r in rows)
    print("data: 6 classes x 3000 frames x 8 features, test 6 x 500; C=1 gamma=1/8 eps=1e-3 cache=100MB")
    print(f"libsvm : median wall {med(lib, 0):.3f} s  cpu {med(lib, 1):.3f} s  test accuracy {lib[0][2]:.4f}  "
          f"SVs (sum over machines) {lib[0][3]}")
    print(f"imupose: median wall {med(ours, 0):.3f} s  cpu {med(ours, 1):.3f} s  test accuracy {ours[0][2]:.4f}  "
          f"SVs (union) {int(ours[0][3])}")
    print(f"time ratio imupose/libsvm: wall {med(ours, 0) / med(lib, 0):.3f}  cpu {med(ours, 1) / med(lib, 1):.3f}"
          " (target <= 1.0)")


if __name__ == "__main__":
    main()
