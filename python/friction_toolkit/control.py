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

__all__ = ["care", "dare", "lqr", "dlqr", "lyap", "dlyap", "c2d"]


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
    if not stabilizing:
        raise ArgumentError("only the stabilising solution is computed (stabilizing=True)")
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


def lyap(A: Any, Q: Any, C: Any = None, E: Any = None) -> np.ndarray:
    """Continuous Lyapunov equation ``AX + XA' + Q = 0``, python-control's ``lyap(A, Q)``
    (Bartels–Stewart, checked residual). The Sylvester (``C``) and generalised (``E``)
    forms of python-control are not wrapped and raise ``ArgumentError``."""
    if C is not None or E is not None:
        raise ArgumentError("lyap: only lyap(A, Q) is wrapped (no C or E)")
    X, _ = _c.lyap(_mat("A", A), _mat("Q", Q))
    return X


def dlyap(A: Any, Q: Any, C: Any = None, E: Any = None) -> np.ndarray:
    """Discrete Lyapunov (Stein) equation ``AXA' - X + Q = 0``, python-control's
    ``dlyap(A, Q)``. ``C`` and ``E`` are not wrapped and raise ``ArgumentError``."""
    if C is not None or E is not None:
        raise ArgumentError("dlyap: only dlyap(A, Q) is wrapped (no C or E)")
    X, _ = _c.dlyap(_mat("A", A), _mat("Q", Q))
    return X


def c2d(A: Any, B: Any, Ts: float, method: str = "zoh") -> Tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation ``Ad, Bd = c2d(A, B, Ts)`` of ``x' = Ax + Bu``
    (python-control's ``c2d(sys, Ts, 'zoh')`` on the state matrices; ``C`` and ``D`` are
    unchanged by a ZOH). Only ``method='zoh'``."""
    if method != "zoh":
        raise ArgumentError(f"c2d: method = {method!r}: only 'zoh' is wrapped")
    return _c.zoh(_mat("A", A), _mat("B", B), float(Ts))
