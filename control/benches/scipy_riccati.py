"""SciPy side of the Riccati speed comparison (control/benches/riccati.rs, group
`scaling`): the same scalable problems (32-bit LCG, see
control/tests/common/riccati_problems.rs::scalable) and CAREX 20, timed with
scipy.linalg.solve_continuous_are / solve_discrete_are on one thread.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 python3 control/benches/scipy_riccati.py

Prints the median of repeated solves and the relative residual of SciPy's answer
(the same definition as control's care_residual / dare_residual).
"""
import os
import sys
import time

import numpy as np
import scipy
import scipy.linalg as sl


def lcg(seed):
    state = seed
    while True:
        state = (state * 1664525 + 1013904223) % 2**32
        yield state / 4294967296.0 - 0.5


def scalable(n, discrete):
    m = max(1, n // 10)
    rng = lcg(1)
    c = (4.0 if discrete else 3.0) / np.sqrt(n)
    a = np.array([next(rng) for _ in range(n * n)]).reshape((n, n), order="F") * c
    b = np.array([next(rng) for _ in range(n * m)]).reshape((n, m), order="F")
    return a, b, np.eye(n), np.eye(m)


def care_residual(a, b, q, r, x):
    atx = a.T @ x
    xgx = x @ b @ np.linalg.solve(r, b.T @ x)
    res = atx + atx.T - xgx + q
    return np.linalg.norm(res) / (np.linalg.norm(q) + 2 * np.linalg.norm(atx) + np.linalg.norm(xgx))


def dare_residual(a, b, q, r, x):
    xa, xb = x @ a, x @ b
    atxa = a.T @ xa
    corr = a.T @ xb @ np.linalg.solve(r + b.T @ xb, b.T @ xa)
    res = atxa - x - corr + q
    return np.linalg.norm(res) / (
        np.linalg.norm(q) + np.linalg.norm(x) + np.linalg.norm(atxa) + np.linalg.norm(corr)
    )


def timeit(f, budget=3.0, max_runs=50):
    f()  # warm-up
    times = []
    start = time.perf_counter()
    while len(times) < 3 or (time.perf_counter() - start < budget and len(times) < max_runs):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), len(times)


def fmt(t):
    return f"{t * 1e6:.1f} µs" if t < 1e-3 else (f"{t * 1e3:.2f} ms" if t < 1 else f"{t:.2f} s")


def main():
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    sizes = [int(s) for s in sys.argv[1:]] or [4, 10, 50, 100, 200, 400]
    for n in sizes:
        for discrete, name in [(False, "care"), (True, "dare")]:
            a, b, q, r = scalable(n, discrete)
            solver = sl.solve_discrete_are if discrete else sl.solve_continuous_are
            t, runs = timeit(lambda: solver(a, b, q, r))
            x = solver(a, b, q, r)
            res = (dare_residual if discrete else care_residual)(a, b, q, r, x)
            print(f"{name}/n={n}: {fmt(t)} (median of {runs}), relative residual {res:.1e}")
    data = load_triplets(os.path.join(os.path.dirname(__file__), "..", "tests", "data", "carex20.txt"))
    a, b, q, r = data["A"], data["B"], data["Q"], data["R"]
    t, runs = timeit(lambda: sl.solve_continuous_are(a, b, q, r))
    x = sl.solve_continuous_are(a, b, q, r)
    print(f"care/carex20 (n=421): {fmt(t)} (median of {runs}), relative residual "
          f"{care_residual(a, b, q, r, x):.1e}")


def load_triplets(path):
    out = {}
    with open(path) as f:
        lines = [l for l in f if l.strip() and not l.startswith("#")]
    k = 0
    while k < len(lines):
        name, rows, cols, nnz = lines[k].split()
        m = np.zeros((int(rows), int(cols)))
        for line in lines[k + 1:k + 1 + int(nnz)]:
            i, j, v = line.split()
            m[int(i), int(j)] = float(v)
        out[name] = m
        k += 1 + int(nnz)
    return out


if __name__ == "__main__":
    main()
