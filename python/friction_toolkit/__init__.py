"""friction_toolkit: friction models, identification, friction observers, LQ control and the
Furuta-pendulum friction-compensation experiments of the Rust workspace friction-toolkit,
with NumPy arrays in and out.

Submodules (each a thin layer over one Rust crate):

- :mod:`friction_toolkit.models` — Coulomb, viscous, Stribeck, regularised, Karnopp,
  directional, filtered, Dahl, LuGre, asymmetric LuGre; golden LuGre experiments.
- :mod:`friction_toolkit.identify` — Stribeck, presliding-stiffness, LuGre-dynamics and
  Coulomb+viscous fits with standard errors and what the data do not pin down.
- :mod:`friction_toolkit.observers` — Dahl, LuGre, disturbance and adaptive LuGre observers.
- :mod:`friction_toolkit.control` — ``care``, ``dare``, ``lqr``, ``dlqr``, ``lyap``,
  ``dlyap``, ``c2d`` with python-control's signatures (``K, S, E = lqr(A, B, Q, R)``).
- :mod:`friction_toolkit.experiments` — run a registered or TOML/dict scenario, a sweep.

Errors are the classes of :mod:`friction_toolkit.errors`.
"""

from . import control, errors, experiments, identify, models, observers
from ._native import __version__

__all__ = ["control", "errors", "experiments", "identify", "models", "observers", "__version__"]
