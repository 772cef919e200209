#!/usr/bin/env python3
"""Reference vectors from libsvm for the SMO solver tests (tests/imupose/learn/test_svm_training.cpp).

Usage:  PY=$(scripts/peer-venv) && $PY tests/peer/libsvm_reference.py [--out tests/data/svm_reference]

For each case: synthetic overlapping clusters (fixed numpy seed), features standardised per column with
the training mean and the population standard deviation (the same numbers go to both solvers, so the
normalisation convention does not matter for the comparison), then one libsvm C-SVC (-s 0 -t 2) per
one-vs-all problem with the given C, gamma, epsilon and shrinking on. Recorded per problem: the dual
objective (computed from the dual coefficients and the RBF kernel, since the Python API does not return
libsvm's printed "obj"), b = -rho in the convention "label +1 is the positive class" (libsvm orders
labels by first appearance, so rho and the decision values are negated when -1 came first), the number
of support vectors and the decision values on a held-out test set.

Output: one text file per case, whitespace separated, read by the C++ test:
    imupose-svm-reference 1
    classes n_train n_test d
    C gamma epsilon
    train: n_train lines "label x_1 .. x_d"
    test:  n_test lines  "label x_1 .. x_d"
    per class k: "k objective b n_sv" then one line of n_test decision values
"""
import argparse
import os

import numpy as np
from libsvm.svmutil import svm_parameter, svm_predict, svm_problem, svm_train

CASES = [
    # name, classes, per_class_train, per_class_test, d, spread, seed, C, gamma, eps
    ("clusters3_c1_g05", 3, 100, 70, 4, 1.2, 11, 1.0, 0.5, 1e-3),
    ("clusters4_c10_g02", 4, 90, 50, 6, 1.4, 23, 10.0, 0.2, 1e-3),
    ("clusters6_c100_g1", 6, 50, 35, 8, 1.0, 37, 100.0, 1.0, 1e-3),
]


def make_clusters(rng, classes, per_class, d, spread, centres=None):
    if centres is None:
        centres = 2.0 * rng.standard_normal((classes, d))
    x = np.empty((classes * per_class, d))
    lab = np.empty(classes * per_class, dtype=int)
    for i in range(per_class):
        for c in range(classes):
            x[i * classes + c] = centres[c] + spread * rng.standard_normal(d)
            lab[i * classes + c] = c
    return x, lab, centres


def dual_objective(model, gamma):
    sv = np.array([[node[k] for k in sorted(node)] for node in model.get_SV()], dtype=float)
    coef = np.array([c[0] for c in model.get_sv_coef()])
    d2 = ((sv[:, None, :] - sv[None, :, :]) ** 2).sum(axis=2)
    k = np.exp(-gamma * d2)
    return 0.5 * coef @ k @ coef - np.abs(coef).sum()


def dense_rows(x):
    # libsvm drops zero features from its sparse nodes; give every feature an explicit index so
    # get_SV() returns full rows (a standardised value of exactly 0.0 is practically impossible anyway).
    return [{j + 1: float(v) for j, v in enumerate(row)} for row in x]


def run_case(out_dir, name, classes, ptr, pte, d, spread, seed, c, gamma, eps):
    rng = np.random.default_rng(seed)
    xtr, ltr, centres = make_clusters(rng, classes, ptr, d, spread)
    xte, lte, _ = make_clusters(rng, classes, pte, d, spread, centres)
    mean = xtr.mean(axis=0)
    scale = xtr.std(axis=0)
    xtr = (xtr - mean) / scale
    xte = (xte - mean) / scale
    lines = ["imupose-svm-reference 1", f"{classes} {len(xtr)} {len(xte)} {d}", f"{c!r} {gamma!r} {eps!r}"]
    for lab, x in ((ltr, xtr), (lte, xte)):
        for i in range(len(x)):
            lines.append(f"{lab[i]} " + " ".join(repr(float(v)) for v in x[i]))
    param = svm_parameter(f"-s 0 -t 2 -c {c!r} -g {gamma!r} -e {eps!r} -h 1 -m 200 -q")
    rtr = dense_rows(xtr)
    rte = dense_rows(xte)
    for k in range(classes):
        ytr = [1 if v == k else -1 for v in ltr]
        yte = [1 if v == k else -1 for v in lte]
        model = svm_train(svm_problem(ytr, rtr), param)
        sign = 1.0 if model.get_labels()[0] == 1 else -1.0
        _, _, dec = svm_predict(yte, rte, model, "-q")
        dec = [sign * v[0] for v in dec]
        b = -sign * model.rho[0]
        obj = dual_objective(model, gamma)
        lines.append(f"{k} {float(obj)!r} {float(b)!r} {model.get_nr_sv()}")
        lines.append(" ".join(repr(float(v)) for v in dec))
        print(f"{name}: class {k}: obj={obj:.6f} b={b:.6f} nSV={model.get_nr_sv()}")
    path = os.path.join(out_dir, name + ".txt")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {path} ({os.path.getsize(path)} bytes)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--out", default=os.path.join(root, "tests", "data", "svm_reference"))
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for case in CASES:
        run_case(args.out, *case)


if __name__ == "__main__":
    main()
