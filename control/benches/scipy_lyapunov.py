"""SciPy side of the Lyapunov speed comparison (control/benches/lyapunov.rs): the same
problems (the bench's 64-bit LCG, filled column by column as faer's Mat::from_fn does),
timed with scipy.linalg on one thread.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 python3 control/benches/scipy_lyapunov.py

control's lyap solves A X + X Aᵀ + Q = 0, SciPy's solve_continuous_lyapunov(a, q) solves
A X + X Aᴴ = Q, so SciPy is given −Q; dlyap and solve_discrete_lyapunov solve the same
equation. Prints the median of repeated solves and the relative residual of SciPy's answer.
"""
import sys
import time

import numpy as np
import scipy
import scipy.linalg as sl

MASK = 2**64 - 1


def pseudo_random(n, seed):
    state = seed
    a = np.empty((n, n))
    for j in range(n):
        for i in range(n):
            state = (state * 6364136223846793005 + 1442695040888963407) & MASK
            a[i, j] = (state >> 11) / float(1 << 53) * 2.0 - 1.0
    return a


def median_time(f, min_total=1.0, min_reps=5):
    times = []
    start = time.perf_counter()
    while len(times) < min_reps or time.perf_counter() - start < min_total:
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    times.sort()
    return times[len(times) // 2]


def rel(res, *terms):
    return np.linalg.norm(res, 1) / max(sum(np.linalg.norm(t, 1) for t in terms), 1e-300)


def main():
    sizes = [int(s) for s in sys.argv[1:]] or [4, 50, 200]
    print(f"scipy {scipy.__version__}, numpy {np.__version__}")
    for n in sizes:
        a = pseudo_random(n, 7 + n)
        b = pseudo_random(n, 1000 + n)
        q = np.eye(n)
        ad = a * (1.5 / np.sqrt(n))
        x = sl.solve_continuous_lyapunov(a, -q)
        xd = sl.solve_discrete_lyapunov(ad, q)
        xs = sl.solve_sylvester(a, b, q)
        r = rel(a @ x + x @ a.T + q, a @ x, x @ a.T, q)
        rd = rel(ad @ xd @ ad.T - xd + q, ad @ xd @ ad.T, xd, q)
        rs = rel(a @ xs + xs @ b - q, a @ xs, xs @ b, q)
        t = median_time(lambda: sl.solve_continuous_lyapunov(a, -q))
        td = median_time(lambda: sl.solve_discrete_lyapunov(ad, q))
        ts = median_time(lambda: sl.solve_sylvester(a, b, q))
        print(
            f"n = {n}: lyap {t * 1e6:.1f} µs (residual {r:.1e}), "
            f"dlyap {td * 1e6:.1f} µs ({rd:.1e}), sylvester {ts * 1e6:.1f} µs ({rs:.1e})"
        )


if __name__ == "__main__":
    main()
