"""Friction observers (thesis §3): step them sample by sample or run them over arrays.

>>> from friction_toolkit import models, observers
>>> obs = observers.dahl(models.dahl(2.0, 0.1, 0.04), k=15.0)
>>> est, state = obs.run(1e-3, [0.5] * 2000)
>>> round(float(est[-1]), 4)
0.12
"""

from ._native import observers as _o

Observer = _o.Observer
dahl = _o.dahl
lugre = _o.lugre
disturbance = _o.disturbance
adaptive_lugre = _o.adaptive_lugre

__all__ = ["Observer", "dahl", "lugre", "disturbance", "adaptive_lugre"]
