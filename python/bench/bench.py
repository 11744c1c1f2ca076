"""friction_toolkit beside SciPy and python-control, one thread each, in one run.

    OMP_NUM_THREADS=1 python python/bench/bench.py            # prints a Markdown table

Problems (seeded): the Furuta pendulum's 4-state position-mode design (SPEC §1.2) and
random stabilisable systems with n = 10 and 50 states (m = 2 and 5 inputs). Each call is
timed with timeit (the median of 7 repeats of a loop sized to take >= 0.2 s). The loop row is a
20 s friction-compensated run at h = 1 ms: the registered scenario ``sim-dahl-oracle-pos``
(nonlinear pendulum, Dahl friction, LQ state feedback, Dahl observer with the true
parameters) against the same loop written as a SciPy script (``solve_ivp`` over each sample,
the design from python-control); both J are printed so that the reader sees the script is
the same problem.
"""

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "RAYON_NUM_THREADS"):
    os.environ[_var] = "1"

import statistics  # noqa: E402
import sys  # noqa: E402
import timeit  # noqa: E402

import control as ct  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402
from scipy.linalg import solve_continuous_are, solve_discrete_are  # noqa: E402

import friction_toolkit as ft  # noqa: E402
from friction_toolkit import control as ftc  # noqa: E402

# Lund 2002 pendulum, lumped (control's lib.rs example, SPEC §1.2).
JP, JA, GAMMA, DELTA = 0.003840221667, 0.003544330092, 0.002578625, 0.10325025
Q_POS, R_POS = np.diag([100.0, 1.0, 5.0, 0.1]), np.array([[70.0]])
SIGMA0, FC, FV = 2.0, 0.1, 0.04


def furuta_linear():
    d = JP * JA - GAMMA**2
    a = np.array(
        [[0, 1, 0, 0], [JA * DELTA / d, 0, 0, 0], [0, 0, 0, 1], [-GAMMA * DELTA / d, 0, 0, 0]], float
    )
    b = np.array([[0], [-GAMMA / d], [0], [JP / d]])
    return a, b, Q_POS, R_POS


def random_system(n, m, seed):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n))
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((n, n))
    return a, b, c.T @ c + np.eye(n), np.eye(m)


def per_call(f):
    """Median seconds per call over 7 repeats."""
    t = timeit.Timer(f)
    number, _ = t.autorange()
    number = max(1, number)
    return statistics.median(t.repeat(repeat=7, number=number)) / number


def fmt(s):
    return f"{s * 1e6:.1f} µs" if s < 1e-3 else (f"{s * 1e3:.2f} ms" if s < 1 else f"{s:.2f} s")


def script_loop(horizon=20.0, h=1e-3):
    """The sim-dahl-oracle-pos loop as a SciPy script: J of SPEC §6."""
    a, b, q, r = furuta_linear()
    k, _, _ = ct.lqr(a, b, q, r)
    k = k.ravel()

    def rhs(_t, y, u):
        th, thd, _ph, phd, z = y
        s, c = np.sin(th), np.cos(th)
        f = SIGMA0 * z + FV * phd  # Dahl friction, thesis eq. 1-2
        tau = u - f
        m22 = JA + JP * s * s
        gc = GAMMA * c
        det = JP * m22 - gc * gc
        r1 = JP * s * c * phd * phd + DELTA * s
        r2 = -2 * JP * s * c * thd * phd + GAMMA * s * thd * thd + tau
        return [thd, (m22 * r1 - gc * r2) / det, phd, (JP * r2 - gc * r1) / det, phd - SIGMA0 * abs(phd) * z / FC]

    y = np.array([0.1, 0.0, 0.0, 0.0, 0.0])
    z_hat, cost, n = 0.0, 0.0, int(round(horizon / h))
    for _ in range(n):
        x = y[:4]
        u = -k @ x + SIGMA0 * z_hat + FV * x[3]  # u = v + F̂, the observer with K = 0
        cost += h * (x @ q @ x + r[0, 0] * u * u)
        y = solve_ivp(rhs, (0.0, h), y, args=(u,), rtol=1e-8, atol=1e-10).y[:, -1]
        v = x[3]  # the observer's exact update with φ̇_k held
        zs = np.sign(v) * FC / SIGMA0
        z_hat = zs + (z_hat - zs) * np.exp(-SIGMA0 * abs(v) * h / FC)
    return cost / horizon


def main():
    rows = []
    systems = [("4 (Furuta)", furuta_linear())] + [
        (str(n), random_system(n, m, seed)) for n, m, seed in [(10, 2, 10), (50, 5, 50)]
    ]
    for label, (a, b, q, r) in systems:
        x_ft = ftc.care(a, b, q, r)[0]
        x_sp = solve_continuous_are(a, b, q, r)
        dev = np.abs(x_ft - x_sp).max() / np.abs(x_sp).max()
        t_ft = per_call(lambda: ftc.care(a, b, q, r))
        t_sp = per_call(lambda: solve_continuous_are(a, b, q, r))
        t_ct = per_call(lambda: ct.care(a, b, q, r))
        rows.append((f"CARE n = {label}", t_ft, t_sp, t_ct, dev))
        t_ft = per_call(lambda: ftc.lqr(a, b, q, r))
        t_ct = per_call(lambda: ct.lqr(a, b, q, r))
        rows.append((f"LQR n = {label}", t_ft, None, t_ct, None))
        ad = a / (np.abs(np.linalg.eigvals(a)).max() * 1.01)
        x_ft = ftc.dare(ad, b, q, r)[0]
        x_sp = solve_discrete_are(ad, b, q, r)
        dev = np.abs(x_ft - x_sp).max() / np.abs(x_sp).max()
        t_ft = per_call(lambda: ftc.dare(ad, b, q, r))
        t_sp = per_call(lambda: solve_discrete_are(ad, b, q, r))
        t_ct = per_call(lambda: ct.dare(ad, b, q, r))
        rows.append((f"DARE n = {label}", t_ft, t_sp, t_ct, dev))

    # The script's horizon (s): 20 by default; a shorter one (argument 1) is timed and scaled
    # to 20 s, and J is then compared over that horizon.
    script_horizon = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
    rust = ft.experiments.run("sim-dahl-oracle-pos")
    t_rust = per_call(lambda: ft.experiments.run("sim-dahl-oracle-pos"))
    t0 = timeit.default_timer()
    j_script = script_loop(script_horizon)
    t_script = (timeit.default_timer() - t0) * 20.0 / script_horizon
    j_rust = rust.J if script_horizon == 20.0 else ft.experiments.run("sim-dahl-oracle-pos", horizon=script_horizon).J

    print(f"friction_toolkit {ft.__version__}, SciPy {scipy.__version__}, python-control "
          f"{ct.__version__}, NumPy {np.__version__}, Python {sys.version.split()[0]}; one thread")
    print()
    print("| problem | friction_toolkit | SciPy | python-control | speed-up vs SciPy | vs python-control | max rel. dev. of X from SciPy |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name, t_ft, t_sp, t_ct, dev in rows:
        sp = fmt(t_sp) if t_sp else "–"
        su = f"{t_sp / t_ft:.2g}×" if t_sp else "–"
        print(f"| {name} | {fmt(t_ft)} | {sp} | {fmt(t_ct)} | {su} | {t_ct / t_ft:.2g}× | "
              f"{'–' if dev is None else f'{dev:.1e}'} |")
    scaled = "" if script_horizon == 20.0 else f", timed over {script_horizon:g} s and scaled"
    print(f"| 20 s loop, h = 1 ms | {fmt(t_rust)} | {fmt(t_script)} (solve_ivp script{scaled}) "
          f"| – | {t_script / t_rust:.0f}× | – | J over {script_horizon:g} s: {j_rust:.6f} (ours) vs "
          f"{j_script:.6f} (script), ΔJ/J = {abs(j_script - j_rust) / j_rust:.1e} |")
    print()
    print(f"load average during the run: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
