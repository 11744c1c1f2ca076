"""LQ control with python-control's signatures and return order, solved by the Rust crate
``control`` (checked: relative residual <= 1e-10 and a stable closed loop, or an error).

>>> import numpy as np
>>> from friction_toolkit.control import lqr
>>> K, S, E = lqr([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], np.eye(2), [[1.0]])
>>> np.round(K, 4).tolist()
[[1.0, 1.7321]]

Where python-control returns a silently wrong answer for an unstabilisable pair, these
functions raise :class:`friction_toolkit.errors.NoStabilizingSolutionError`.
"""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np

from ._native import control as _c
from .errors import ArgumentError, ControlInputError

__all__ = ["care", "dare", "lqr", "dlqr", "lyap", "dlyap", "c2d", "cont2discrete"]


def _mat(name: str, x: Any) -> np.ndarray:
    """A float matrix: a scalar is 1 x 1 and a 1-D array a row, as in python-control."""
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ControlInputError(f"{name} is not a real matrix: {e}") from None
    if a.ndim == 0:
        return a.reshape(1, 1)
    if a.ndim == 1:
        return a.reshape(1, -1)
    if a.ndim != 2:
        raise ControlInputError(f"{name} must be a matrix (2-D), but it is {a.ndim}-D")
    return a


def _opt(name: str, x: Any) -> Optional[np.ndarray]:
    return None if x is None else _mat(name, x)


def _r_or_identity(R: Any, B: np.ndarray) -> np.ndarray:
    return np.eye(B.shape[1]) if R is None else _mat("R", R)


def _only_stabilizing(stabilizing: bool, method: Optional[str]) -> None:
    # python-control's stabilizing=False asks Slycot for the anti-stabilising solution
    # (sort='U'); with its SciPy back end it raises ControlArgument, as this does.
    if not stabilizing:
        raise ArgumentError(
            "stabilizing=False (python-control: the anti-stabilising solution, Slycot only) "
            "is not provided: only the stabilising solution is computed"
        )
    if method is not None:
        raise ArgumentError(
            f"method = {method!r}: the solver is friction-toolkit's own (leave method=None)"
        )


def care(
    A: Any,
    B: Any,
    Q: Any,
    R: Any = None,
    S: Any = None,
    E: Any = None,
    stabilizing: bool = True,
    method: Optional[str] = None,
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous-time algebraic Riccati equation, python-control's ``care``.

    Solves ``A'XE + E'XA - (E'XB + S) R^-1 (B'XE + S') + Q = 0`` for its stabilising
    solution. Returns ``X, L, G``: ``L`` the closed-loop eigenvalues (of ``E^-1(A - BG)``),
    ``G = R^-1 (B'XE + S')``. ``R`` defaults to the identity, ``S`` to zero, ``E`` to I.
    """
    _only_stabilizing(stabilizing, method)
    B = _mat("B", B)
    X, L, G, _ = _c.care(_mat("A", A), B, _mat("Q", Q), _r_or_identity(R, B), _opt("S", S), _opt("E", E))
    return X, L, G


def dare(
    A: Any,
    B: Any,
    Q: Any,
    R: Any,
    S: Any = None,
    E: Any = None,
    stabilizing: bool = True,
    method: Optional[str] = None,
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Discrete-time algebraic Riccati equation, python-control's ``dare``.

    Solves ``A'XA - E'XE - (A'XB + S)(R + B'XB)^-1 (B'XA + S') + Q = 0``. Returns
    ``X, L, G`` with ``G = (R + B'XB)^-1 (B'XA + S')`` and ``L`` the closed-loop eigenvalues.
    """
    _only_stabilizing(stabilizing, method)
    B = _mat("B", B)
    X, L, G, _ = _c.dare(_mat("A", A), B, _mat("Q", Q), _r_or_identity(R, B), _opt("S", S), _opt("E", E))
    return X, L, G


def _system_args(name: str, args: Tuple[Any, ...], kwargs: dict) -> Tuple[Any, ...]:
    """``(A, B, Q, R, N)`` from ``(A, B, Q, R[, N])`` or ``(sys, Q, R[, N])``."""
    unknown = set(kwargs) - {"N", "method"}
    if unknown:
        raise ArgumentError(f"{name}: unknown keyword argument(s) {sorted(unknown)}")
    if kwargs.get("method") is not None:
        raise ArgumentError(f"{name}: method = {kwargs['method']!r}: leave method=None")
    if args and hasattr(args[0], "A") and hasattr(args[0], "B"):
        args = (args[0].A, args[0].B) + tuple(args[1:])
    if len(args) == 4:
        args = args + (kwargs.get("N"),)
    elif len(args) == 5:
        if "N" in kwargs:
            raise ArgumentError(f"{name}: N given twice")
    else:
        raise ArgumentError(f"{name} takes (A, B, Q, R[, N]) or (sys, Q, R[, N])")
    return args


def lqr(*args: Any, **kwargs: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous LQ design, python-control's ``K, S, E = lqr(A, B, Q, R[, N])``.

    Minimises ``∫ x'Qx + u'Ru + 2x'Nu dt``; ``u = -Kx``. Also ``lqr(sys, Q, R[, N])`` for an
    object with ``A`` and ``B`` attributes (a python-control ``StateSpace``). Returns the gain
    ``K``, the Riccati solution ``S`` and the closed-loop eigenvalues ``E``.
    """
    A, B, Q, R, N = _system_args("lqr", args, kwargs)
    S, E, K = care(A, B, Q, R, S=N)
    return K, S, E


def dlqr(*args: Any, **kwargs: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Discrete LQ design, python-control's ``K, S, E = dlqr(A, B, Q, R[, N])``.

    Minimises ``Σ x'Qx + u'Ru + 2x'Nu``; ``u[k] = -K x[k]``. Returns ``K, S, E``.
    """
    A, B, Q, R, N = _system_args("dlqr", args, kwargs)
    S, E, K = dare(A, B, Q, R, S=N)
    return K, S, E


def lyap(A: Any, Q: Any, C: Any = None, E: Any = None, method: Optional[str] = None) -> np.ndarray:
    """Continuous Lyapunov equation, python-control's ``lyap``.

    ``lyap(A, Q)`` solves ``AX + XA' + Q = 0``; ``lyap(A, Q, C)`` the Sylvester equation
    ``AX + XQ + C = 0`` (``A`` n x n, ``Q`` m x m, ``C`` n x m); ``lyap(A, Q, None, E)`` the
    generalised equation ``AXE' + EXA' + Q = 0`` (``E`` nonsingular). Bartels–Stewart on
    real Schur forms, residual checked."""
    _no_method("lyap", method)
    A, Q = _mat("A", A), _mat("Q", Q)
    if C is not None and E is not None:
        raise ArgumentError("lyap: give C (Sylvester) or E (generalised), not both")
    if C is not None:
        X, _ = _c.sylvester(A, Q, _mat("C", C))
    elif E is not None:
        X, _ = _c.lyap_descriptor(A, Q, _mat("E", E), False)
    else:
        X, _ = _c.lyap(A, Q)
    return X


def dlyap(A: Any, Q: Any, C: Any = None, E: Any = None, method: Optional[str] = None) -> np.ndarray:
    """Discrete Lyapunov equation, python-control's ``dlyap``.

    ``dlyap(A, Q)`` solves ``AXA' - X + Q = 0``; ``dlyap(A, Q, C)`` the Stein (discrete
    Sylvester) equation ``AXQ' - X + C = 0``; ``dlyap(A, Q, None, E)`` the generalised
    equation ``AXA' - EXE' + Q = 0`` (``E`` nonsingular)."""
    _no_method("dlyap", method)
    A, Q = _mat("A", A), _mat("Q", Q)
    if C is not None and E is not None:
        raise ArgumentError("dlyap: give C (Sylvester) or E (generalised), not both")
    if C is not None:
        X, _ = _c.stein(A, Q, _mat("C", C))
    elif E is not None:
        X, _ = _c.lyap_descriptor(A, Q, _mat("E", E), True)
    else:
        X, _ = _c.dlyap(A, Q)
    return X


def _no_method(name: str, method: Optional[str]) -> None:
    if method is not None:
        raise ArgumentError(f"{name}: method = {method!r}: the solver is friction-toolkit's own (leave method=None)")


def cont2discrete(
    system: Tuple[Any, Any, Any, Any], dt: float, method: str = "zoh", alpha: Optional[float] = None
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """SciPy's ``cont2discrete((A, B, C, D), dt, method, alpha)`` on a state-space tuple.

    ``method``: ``'zoh'``, ``'foh'``, ``'impulse'``, ``'bilinear'`` (``'tustin'``),
    ``'euler'`` (``'forward_diff'``), ``'backward_diff'`` or ``'gbt'`` with ``alpha`` in
    [0, 1]. Returns ``(Ad, Bd, Cd, Dd, dt)`` as SciPy does."""
    if len(system) != 4:
        raise ArgumentError("cont2discrete: only the state-space form (A, B, C, D) is wrapped")
    A, B, C, D = (_mat(n, x) for n, x in zip("ABCD", system))
    Ad, Bd, Cd, Dd = _c.cont2discrete(A, B, C, D, float(dt), method, alpha)
    return Ad, Bd, Cd, Dd, float(dt)


def c2d(A: Any, B: Any, Ts: float, method: str = "zoh") -> Tuple[np.ndarray, np.ndarray]:
    """Discretisation ``Ad, Bd = c2d(A, B, Ts, method)`` of ``x' = Ax + Bu`` (python-control's
    ``c2d(sys, Ts, method)`` on the state matrices). ``method`` as in :func:`cont2discrete`;
    only ``'zoh'`` leaves ``C`` and ``D`` unchanged, so for the others use
    :func:`cont2discrete` to get ``Cd`` and ``Dd`` too."""
    A, B = _mat("A", A), _mat("B", B)
    if method == "zoh":
        return _c.zoh(A, B, float(Ts))
    n, m = A.shape[0], B.shape[1]
    Ad, Bd, _, _, _ = cont2discrete((A, B, np.zeros((1, n)), np.zeros((1, m))), Ts, method)
    return Ad, Bd
