"""control: parity with SciPy and python-control on the ARE, LQR, Lyapunov and ZOH, SciPy's
own CAREX/DAREX cases, and typed errors where python-control answers silently."""

import os

import numpy as np
import pytest

from friction_toolkit import control as ft
from friction_toolkit.errors import (
    ArgumentError,
    ControlInputError,
    FrictionToolkitError,
    NoStabilizingSolutionError,
)

scipy_linalg = pytest.importorskip("scipy.linalg")
ct = pytest.importorskip("control")


def random_system(n, m, seed):
    """A random (generically stabilisable) system with Q = CᵀC + I, R ≻ 0."""
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n))
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((n, n))
    q = c.T @ c + np.eye(n)
    r = np.eye(m) + 0.1 * np.diag(rng.random(m))
    return a, b, q, r


def sorted_eigs(e):
    e = np.asarray(e)
    return e[np.lexsort((e.imag, e.real))]


@pytest.mark.parametrize("n, m, seed", [(2, 1, 0), (4, 1, 1), (4, 2, 2), (10, 3, 3), (20, 2, 4)])
def test_care_and_lqr_match_scipy_and_python_control(n, m, seed):
    a, b, q, r = random_system(n, m, seed)
    x, l, g = ft.care(a, b, q, r)
    x_ref = scipy_linalg.solve_continuous_are(a, b, q, r)
    np.testing.assert_allclose(x, x_ref, rtol=1e-8, atol=1e-10 * np.abs(x_ref).max())
    k, s, e = ft.lqr(a, b, q, r)
    k_ref, s_ref, e_ref = ct.lqr(a, b, q, r)
    np.testing.assert_allclose(k, k_ref, rtol=1e-8, atol=1e-10 * np.abs(k_ref).max())
    np.testing.assert_allclose(s, s_ref, rtol=1e-8, atol=1e-10 * np.abs(s_ref).max())
    np.testing.assert_allclose(sorted_eigs(e), sorted_eigs(e_ref), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(g, k)
    assert np.all(np.real(l) < 0)


@pytest.mark.parametrize("n, m, seed", [(2, 1, 5), (4, 2, 6), (10, 2, 7)])
def test_dare_and_dlqr_match(n, m, seed):
    a, b, q, r = random_system(n, m, seed)
    a = a / (np.abs(np.linalg.eigvals(a)).max()) * 1.05  # slightly unstable: the design matters
    x, l, g = ft.dare(a, b, q, r)
    x_ref = scipy_linalg.solve_discrete_are(a, b, q, r)
    np.testing.assert_allclose(x, x_ref, rtol=1e-8, atol=1e-10 * np.abs(x_ref).max())
    k, s, e = ft.dlqr(a, b, q, r)
    k_ref, s_ref, e_ref = ct.dlqr(a, b, q, r)
    np.testing.assert_allclose(k, k_ref, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(sorted_eigs(e), sorted_eigs(e_ref), rtol=1e-7, atol=1e-9)
    assert np.all(np.abs(l) < 1)


def test_cross_term_and_descriptor_match_scipy():
    a, b, q, r = random_system(4, 2, 8)
    rng = np.random.default_rng(9)
    s = 0.1 * rng.standard_normal((4, 2))
    e = np.eye(4) + 0.1 * rng.standard_normal((4, 4))
    x, l, g = ft.care(a, b, q, r, S=s, E=e)
    assert np.real(l).max() < -1.4  # well posed: the closed-loop poles are at -1.5 ... -3.7
    # SciPy 1.17's default balancing refuses this case ("eigenvalues too close to the
    # imaginary axis"): compare with its unbalanced solve.
    x_ref = scipy_linalg.solve_continuous_are(a, b, q, r, e=e, s=s, balanced=False)
    np.testing.assert_allclose(x, x_ref, rtol=1e-8, atol=1e-10 * np.abs(x_ref).max())
    np.testing.assert_allclose(g, np.linalg.solve(r, b.T @ x @ e + s.T), rtol=1e-8, atol=1e-10)
    ad = a / (np.abs(np.linalg.eigvals(a)).max())
    x, _, g = ft.dare(ad, b, q, r, S=s, E=e)
    x_ref = scipy_linalg.solve_discrete_are(ad, b, q, r, e=e, s=s, balanced=False)
    np.testing.assert_allclose(x, x_ref, rtol=1e-8, atol=1e-10 * np.abs(x_ref).max())
    # python-control's generalised care returns the same X, L, G (a case its SciPy backend,
    # balanced, solves).
    a, b, q, r = random_system(4, 2, 21)
    rng = np.random.default_rng(22)
    s = 0.1 * rng.standard_normal((4, 2))
    e = np.eye(4) + 0.1 * rng.standard_normal((4, 4))
    x_ct, l_ct, g_ct = ct.care(a, b, q, r, s, e)
    x, l, g = ft.care(a, b, q, r, s, e)
    np.testing.assert_allclose(x, x_ct, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(g, g_ct, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(sorted_eigs(l), sorted_eigs(l_ct), rtol=1e-7, atol=1e-9)


def test_lqr_with_n_and_statespace():
    a, b, q, r = random_system(4, 1, 10)
    n = 0.05 * np.ones((4, 1))
    k, s, _ = ft.lqr(a, b, q, r, n)
    k_ref, s_ref, _ = ct.lqr(a, b, q, r, n)
    np.testing.assert_allclose(k, k_ref, rtol=1e-8, atol=1e-10)
    sys = ct.ss(a, b, np.eye(4), np.zeros((4, 1)))
    k2, _, _ = ft.lqr(sys, q, r)
    np.testing.assert_allclose(k2, ct.lqr(sys, q, r)[0], rtol=1e-8, atol=1e-10)


def test_lyap_dlyap_c2d_match_python_control():
    rng = np.random.default_rng(11)
    a = rng.standard_normal((5, 5)) - 4 * np.eye(5)
    q = np.eye(5)
    np.testing.assert_allclose(ft.lyap(a, q), ct.lyap(a, q), rtol=1e-9, atol=1e-12)
    ad = a / (2 * np.abs(np.linalg.eigvals(a)).max())
    np.testing.assert_allclose(ft.dlyap(ad, q), ct.dlyap(ad, q), rtol=1e-9, atol=1e-12)
    b = rng.standard_normal((5, 2))
    ad, bd = ft.c2d(a, b, 0.01)
    sysd = ct.c2d(ct.ss(a, b, np.eye(5), np.zeros((5, 2))), 0.01, "zoh")
    np.testing.assert_allclose(ad, sysd.A, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(bd, sysd.B, rtol=1e-12, atol=1e-14)


def test_double_integrator_known_answer():
    # A = [[0, 1], [0, 0]], B = [0, 1]ᵀ, Q = I, R = 1: K = [1, √3].
    k, s, e = ft.lqr([[0, 1], [0, 0]], [[0], [1]], np.eye(2), 1)
    np.testing.assert_allclose(k, [[1.0, np.sqrt(3.0)]], rtol=1e-12)
    np.testing.assert_allclose(s, [[np.sqrt(3.0), 1.0], [1.0, np.sqrt(3.0)]], rtol=1e-12)


def test_unstabilisable_pair_raises_where_python_control_does_not():
    # The unstable mode at +1 is not reachable from B.
    a = np.diag([1.0, -1.0])
    b = np.array([[0.0], [1.0]])
    with pytest.raises(NoStabilizingSolutionError) as info:
        ft.lqr(a, b, np.eye(2), [[1.0]])
    assert isinstance(info.value, ValueError)
    assert "stabilising" in str(info.value)


@pytest.mark.parametrize(
    "call",
    [
        lambda: ft.care(np.eye(3), np.ones((2, 1)), np.eye(3), 1),  # B has 2 rows, A 3
        lambda: ft.care([[np.nan, 0], [0, 1]], [[1], [1]], np.eye(2), 1),
        lambda: ft.care(-np.eye(2), [[1], [1]], [[1, 2], [0, 1]], 1),  # Q not symmetric
        lambda: ft.care(-np.eye(2), [[1], [1]], np.eye(2), -1.0),  # R not positive definite
        lambda: ft.c2d(np.eye(2), np.ones((2, 1)), -0.1),
        lambda: ft.lyap(np.ones((2, 3)), np.eye(2)),
    ],
)
def test_bad_input_raises_control_input_error(call):
    with pytest.raises(ControlInputError) as info:
        call()
    assert isinstance(info.value, ValueError) and isinstance(info.value, FrictionToolkitError)


def test_unwrapped_options_are_refused():
    # python-control's stabilizing=False is Slycot's anti-stabilising solution; with its
    # SciPy back end python-control refuses it too.
    with pytest.raises(ArgumentError):
        ft.care(-np.eye(1), [[1]], [[1]], stabilizing=False)
    with pytest.raises(ct.ControlArgument):
        ct.care(-np.eye(1), [[1]], [[1]], stabilizing=False, method="scipy")
    with pytest.raises(ArgumentError):
        ft.c2d(-np.eye(1), [[1]], 0.1, method="matched")
    with pytest.raises(ArgumentError):
        ft.cont2discrete((-np.eye(1), [[1]], [[1]], [[0]]), 0.1, method="gbt")  # no alpha
    with pytest.raises(ArgumentError):
        ft.lyap(-np.eye(2), np.eye(2), C=np.eye(2), E=np.eye(2))
    with pytest.raises(ArgumentError):
        ft.lqr(np.eye(1), [[1]])


def test_lyap_dlyap_sylvester_and_generalised_forms():
    rng = np.random.default_rng(12)
    a = rng.standard_normal((4, 4)) - 3 * np.eye(4)
    q = rng.standard_normal((3, 3)) - 3 * np.eye(3)
    c = rng.standard_normal((4, 3))
    # lyap(A, Q, C): AX + XQ + C = 0, python-control's SciPy route.
    x = ft.lyap(a, q, c)
    np.testing.assert_allclose(x, ct.lyap(a, q, c, method="scipy"), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a @ x + x @ q + c, 0, atol=1e-12)
    # dlyap(A, Q, C): AXQᵀ − X + C = 0 (python-control needs Slycot for it).
    ad, qd = a / 8, q / 8
    x = ft.dlyap(ad, qd, c)
    np.testing.assert_allclose(ad @ x @ qd.T - x + c, 0, atol=1e-13)
    # Generalised forms (python-control needs Slycot): against SciPy on E⁻¹A, E⁻¹QE⁻ᵀ.
    e = np.eye(4) + 0.3 * rng.standard_normal((4, 4))
    w = rng.standard_normal((4, 4))
    w = w + w.T
    ei = np.linalg.inv(e)
    x = ft.lyap(a, w, E=e)
    ref = scipy_linalg.solve_continuous_lyapunov(ei @ a, -ei @ w @ ei.T)
    np.testing.assert_allclose(x, ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a @ x @ e.T + e @ x @ a.T + w, 0, atol=1e-12)
    np.testing.assert_array_equal(x, x.T)
    x = ft.dlyap(ad, w, E=e)
    np.testing.assert_allclose(ad @ x @ ad.T - e @ x @ e.T + w, 0, atol=1e-12)
    with pytest.raises(ControlInputError):
        ft.lyap(a, w, E=np.diag([1.0, 1.0, 1.0, 0.0]))


@pytest.mark.parametrize(
    "method, alpha",
    [("zoh", None), ("foh", None), ("impulse", None), ("bilinear", None), ("tustin", None),
     ("euler", None), ("backward_diff", None), ("gbt", 0.3)],
)
def test_cont2discrete_matches_scipy(method, alpha):
    signal = pytest.importorskip("scipy.signal")
    rng = np.random.default_rng(13)
    a = rng.standard_normal((4, 4)) - 2 * np.eye(4)
    b, c, d = rng.standard_normal((4, 2)), rng.standard_normal((3, 4)), rng.standard_normal((3, 2))
    if method == "impulse":
        # Strictly proper systems only, in SciPy as here.
        with pytest.raises(ControlInputError):
            ft.cont2discrete((a, b, c, d), 0.05, method=method)
        d = np.zeros((3, 2))
    ref = signal.cont2discrete((a, b, c, d), 0.05, method=method, alpha=alpha)
    got = ft.cont2discrete((a, b, c, d), 0.05, method=method, alpha=alpha)
    for x, y in zip(got[:4], ref[:4]):
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-14)
    assert got[4] == 0.05
    if method in ("zoh", "foh", "impulse", "tustin", "euler", "backward_diff"):
        # python-control's c2d names; Ad and Bd as ours.
        sysd = ct.c2d(ct.ss(a, b, c, d), 0.05, method)
        ad, bd = ft.c2d(a, b, 0.05, method)
        np.testing.assert_allclose(ad, sysd.A, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(bd, sysd.B, rtol=1e-12, atol=1e-14)


def test_carex11_scipy_answer_is_not_stabilising():
    """CAREX #11 (SciPy's case with ε = 0): the Hamiltonian has ±i twice, so no stabilising
    solution exists. SciPy returns the maximal solution X₊ = [[2, 1], [1, 1]] (closed loop ±i)
    perturbed by about √ε, its closed-loop poles within 1e-7 of the axis; ours refuses by
    default (the Rust tests give X₊ to SciPy's threshold with require_stabilising = false)."""
    a, b = np.array([[3, 1.0], [4, 2]]), np.array([[1.0], [1]])
    q, r = np.array([[-11, -5.0], [-5, -2]]), np.array([[1.0]])
    x_sp = scipy_linalg.solve_continuous_are(a, b, q, r)
    x_max = np.array([[2.0, 1], [1, 1]])
    bound = np.real(np.linalg.eigvals(a - b @ b.T @ x_sp)).max()
    assert -1e-7 < bound < 0, bound
    assert 0 < np.linalg.norm(x_sp - x_max) / np.linalg.norm(x_max) < 1e-6
    with pytest.raises(NoStabilizingSolutionError):
        ft.care(a, b, q, r)


SLOW = os.environ.get("FT_SLOW_TESTS") == "1"


def _scipy_cases(name):
    """SciPy's cases; those with more than 100 states (CAREX #20, n = 421: 37 s for SciPy
    and 31 s for us, measured at a load of 20 on the 2-core machine) only with
    FT_SLOW_TESTS=1."""
    try:
        from scipy.linalg.tests import test_solvers
    except ImportError:  # a SciPy installed without its tests
        return [pytest.param(0, None, marks=pytest.mark.skip("SciPy's tests are not installed"))]
    big = pytest.mark.skipif(not SLOW, reason="n > 100: set FT_SLOW_TESTS=1")
    return [
        pytest.param(j, c, marks=big) if np.asarray(c[0]).shape[0] > 100 else (j, c)
        for j, c in enumerate(getattr(test_solvers, name).cases)
    ]


def _real(*ms):
    return all(not np.iscomplexobj(np.asarray(m)) for m in ms)


def _care_residual(a, b, q, r, x):
    """Absolute residual matrix and the crate's relative residual
    ‖Res‖_F / (‖Q‖_F + 2‖AᵀX‖_F + ‖XBR⁻¹BᵀX‖_F), computed here independently."""
    xb = x @ b
    g = xb @ np.linalg.solve(r, xb.T)
    res = x @ a + a.T @ x + q - g
    scale = np.linalg.norm(q) + 2 * np.linalg.norm(a.T @ x) + np.linalg.norm(g)
    return res, np.linalg.norm(res) / scale


def _dare_residual(a, b, q, r, x):
    xa, xb = x @ a, x @ b
    g = a.T @ xb @ np.linalg.solve(r + b.T @ xb, b.T @ xa)
    res = a.T @ xa - x + q - g
    scale = np.linalg.norm(q) + np.linalg.norm(x) + np.linalg.norm(a.T @ xa) + np.linalg.norm(g)
    return res, np.linalg.norm(res) / scale


def _marginal(poles, a, discrete):
    """Whether a closed loop is on the stability boundary to within 1e-6 (relative)."""
    scale = max(1.0, np.abs(np.linalg.eigvals(a)).max())
    bound = np.abs(poles).max() - 1 if discrete else np.real(poles).max()
    return bound > -1e-6 * scale


@pytest.mark.parametrize("j, case", _scipy_cases("TestSolveContinuousAre"))
def test_scipy_carex_cases(j, case):
    """Every real CAREX case of SciPy's test suite. Ours either solves it — a stable closed
    loop, relative residual <= 1e-10, and SciPy's own absolute test at its decimals where
    SciPy passes it on a closed loop off the stability boundary — or refuses it with a typed
    error, which is right only where SciPy's test marks the case a failure or SciPy's answer
    is itself on the stability boundary (no stabilising solution exists, e.g. CAREX #11 at
    ε = 0 with closed-loop poles ±i)."""
    from scipy.linalg.tests.test_solvers import TestSolveContinuousAre as T

    a, b, q, r, knownfailure = case
    if not _real(a, b, q, r):
        pytest.skip("complex data: the crate's solvers are real")
    a, b, q, r = (np.asarray(m, dtype=float) for m in (a, b, q, np.atleast_2d(r)))
    dec = None if knownfailure else T.min_decimal[j]
    try:
        x_sp = scipy_linalg.solve_continuous_are(a, b, q, r)
        sp_marginal = _marginal(np.linalg.eigvals(a - b @ np.linalg.solve(r, b.T @ x_sp)), a, False)
    except (np.linalg.LinAlgError, ValueError):
        x_sp, sp_marginal = None, True
    try:
        x, poles, _ = ft.care(a, b, q, r)
    except FrictionToolkitError as e:
        assert dec is None or sp_marginal, f"case {j}: refused a case SciPy solves: {e}"
        return
    res, rel = _care_residual(a, b, q, r, x)
    assert np.real(poles).max() < 0 and rel <= 1e-10, (j, rel)
    # SciPy's own test wherever we answer, CAREX #14 (poles −5e-13 ± i) included.
    if dec is not None:
        np.testing.assert_array_almost_equal(res, np.zeros_like(res), decimal=dec)


@pytest.mark.parametrize("j, case", _scipy_cases("TestSolveDiscreteAre"))
def test_scipy_darex_cases(j, case):
    """Every real DAREX case, by the same rules with SciPy's tolerances."""
    from scipy.linalg.tests.test_solvers import TestSolveDiscreteAre as T

    a, b, q, r, knownfailure = case
    if not _real(a, b, q, r):
        pytest.skip("complex data: the crate's solvers are real")
    a, b, q, r = (np.asarray(m, dtype=float) for m in (a, b, q, np.atleast_2d(r)))
    try:
        x_sp = scipy_linalg.solve_discrete_are(a, b, q, r)
        k_sp = np.linalg.solve(r + b.T @ x_sp @ b, b.T @ x_sp @ a)
        sp_marginal = _marginal(np.linalg.eigvals(a - b @ k_sp), a, True)
    except (np.linalg.LinAlgError, ValueError):
        x_sp, sp_marginal = None, True
    try:
        x, poles, _ = ft.dare(a, b, q, r)
    except FrictionToolkitError as e:
        assert knownfailure or sp_marginal, f"case {j}: refused a case SciPy solves: {e}"
        return
    res, rel = _dare_residual(a, b, q, r, x)
    assert np.abs(poles).max() < 1 and rel <= 1e-10, (j, rel)
    if not knownfailure and not sp_marginal:
        np.testing.assert_allclose(res, np.zeros_like(res), atol=T.max_tol[j])
