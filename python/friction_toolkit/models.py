"""Friction models with checked parameters, evaluated over whole arrays in one call.

Every constructor returns a :class:`FrictionModel`; a bad parameter raises
:class:`friction_toolkit.errors.FrictionModelError` (a ``ValueError``) naming the model, the
field and the value. ``F(v, z)`` opposes the motion: a plant applies ``u - F``.

>>> from friction_toolkit import models
>>> m = models.coulomb_viscous(0.1, 0.04)
>>> m.force([-1.0, 0.5]).round(3).tolist()
[-0.14, 0.12]
"""

from ._native import models as _m

FrictionModel = _m.FrictionModel
none = _m.none
coulomb_viscous = _m.coulomb_viscous
stribeck = _m.stribeck
regularised = _m.regularised
karnopp = _m.karnopp
directional = _m.directional
filtered = _m.filtered
dahl = _m.dahl
lugre = _m.lugre
lugre_canudas_1995 = _m.lugre_canudas_1995
asymmetric_lugre = _m.asymmetric_lugre
presliding = _m.presliding
frictional_lag = _m.frictional_lag
breakaway = _m.breakaway
stick_slip = _m.stick_slip


def coulomb(level: float) -> FrictionModel:
    """Coulomb friction ``fc sgn(v)`` (``coulomb_viscous(level, 0)``)."""
    return _m.coulomb_viscous(level, 0.0)


def viscous(coefficient: float) -> FrictionModel:
    """Viscous friction ``fv v`` (``coulomb_viscous(0, coefficient)``)."""
    return _m.coulomb_viscous(0.0, coefficient)


__all__ = [
    "FrictionModel",
    "none",
    "coulomb",
    "viscous",
    "coulomb_viscous",
    "stribeck",
    "regularised",
    "karnopp",
    "directional",
    "filtered",
    "dahl",
    "lugre",
    "lugre_canudas_1995",
    "asymmetric_lugre",
    "presliding",
    "frictional_lag",
    "breakaway",
    "stick_slip",
]
