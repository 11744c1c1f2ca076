"""Friction identification from arrays: the fits of the Rust crate ``estimation``, each
with a report that gives standard errors and says which parameter combination the data
do not pin down (singular values of the relative-sensitivity Jacobian).

Bad or too few data raise :class:`friction_toolkit.errors.EstimationInputError` (a
``ValueError``); a fit that breaks down or recovers a non-physical value raises
:class:`friction_toolkit.errors.IdentificationError`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

from ._native import identify as _i

__all__ = [
    "IdentifiedParameter",
    "FrictionIdentification",
    "identify_friction",
    "Parameter",
    "FitReport",
    "StribeckFit",
    "fit_stribeck",
    "fit_presliding_stiffness",
    "fit_lugre_dynamics",
    "fit_coulomb_viscous",
    "friction_estimate",
]


@dataclass(frozen=True)
class IdentifiedParameter:
    """A parameter identified from a log: ``value`` is None, with the reason in
    ``not_identified``, where the log does not pin it down (never a number then)."""

    name: str
    value: Optional[float]
    std_error: float
    not_identified: Optional[str]


@dataclass(frozen=True)
class FrictionIdentification:
    """The result of :func:`identify_friction`: the same fits and report as
    ``furuta identify``. ``toml`` is the ``[friction]`` table of a scenario config;
    ``per_direction`` holds coulomb-viscous's levels per direction of motion (``obj[name]``
    finds a name in either list)."""

    model: str
    inertia: IdentifiedParameter
    inertia_identified: bool
    parameters: List[IdentifiedParameter]
    per_direction: List[IdentifiedParameter]
    fit: Dict[str, Any]
    samples: int
    toml: str

    def __getitem__(self, name: str) -> IdentifiedParameter:
        for p in self.parameters + self.per_direction:
            if p.name == name:
                return p
        raise KeyError(name)

    @property
    def values(self) -> Dict[str, Optional[float]]:
        """``{name: value}`` (None where not identified)."""
        return {p.name: p.value for p in self.parameters}

    @property
    def not_identified(self) -> List[IdentifiedParameter]:
        """The parameters the log does not pin down."""
        return [p for p in self.parameters if p.value is None]


def identify_friction(
    t: Any,
    u: Any,
    *,
    x: Any = None,
    v: Any = None,
    model: str = "coulomb-viscous",
    inertia: Optional[float] = None,
    block: int = 10,
    dead_band: Optional[float] = None,
    max_relative_std_error: float = 0.25,
    min_levels: int = 3,
) -> FrictionIdentification:
    """Identifies an axis's friction from its log (``J a = u - F``): time ``t``, applied
    force/torque ``u`` and the position ``x`` and/or velocity ``v``. ``model`` is
    ``"coulomb-viscous"`` (per direction), ``"stribeck"``, ``"dahl"`` or ``"lugre"``;
    ``inertia`` the known inertia, or None to identify it (the log then needs acceleration
    content). A parameter whose relative standard error exceeds ``max_relative_std_error``
    is reported as not identified."""
    d = _i.identify_friction(
        t, u, x, v, model, inertia, block, dead_band, max_relative_std_error, min_levels
    )
    return FrictionIdentification(
        model=d["model"],
        inertia=IdentifiedParameter(**d["inertia"]),
        inertia_identified=d["inertia_identified"],
        parameters=[IdentifiedParameter(**p) for p in d["parameters"]],
        per_direction=[IdentifiedParameter(**p) for p in d["per_direction"]],
        fit=d["fit"],
        samples=d["samples"],
        toml=d["toml"],
    )


@dataclass(frozen=True)
class Parameter:
    """A fitted parameter: value and standard error (``inf`` if the data do not
    determine it at all)."""

    name: str
    value: float
    std_error: float

    @property
    def relative_std_error(self) -> float:
        """``std_error / |value|``."""
        return self.std_error / abs(self.value)


@dataclass(frozen=True)
class FitReport:
    """How well a least-squares fit pins its parameters down.

    ``singular_values`` (largest first) are those of the Jacobian with each column scaled
    by its parameter; a small last one (a large ``condition_number``) means the
    combination ``weakest_direction`` (in relative changes of the parameters) is not
    determined by the data, whatever the noise.
    """

    parameters: List[Parameter]
    rms_residual: float
    singular_values: List[float]
    weakest_direction: List[float]
    condition_number: float
    evaluations: int

    @classmethod
    def _from(cls, d: Dict[str, Any]) -> "FitReport":
        return cls(
            parameters=[Parameter(**p) for p in d["parameters"]],
            rms_residual=d["rms_residual"],
            singular_values=list(d["singular_values"]),
            weakest_direction=list(d["weakest_direction"]),
            condition_number=d["condition_number"],
            evaluations=d["evaluations"],
        )

    def __getitem__(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)


@dataclass(frozen=True)
class StribeckFit:
    """The Stribeck curve fitted to steady-state friction."""

    coulomb: float
    stiction: float
    stribeck_velocity: float
    viscous: float
    report: FitReport


def fit_stribeck(velocity: Any, force: Any) -> StribeckFit:
    """Fits ``F = sgn(v)(fc + (fs - fc) exp(-(v/vs)^2)) + fv v`` to steady-state
    velocity/friction pairs (SPEC §4.4 stage 1)."""
    d = _i.fit_stribeck(velocity, force)
    return StribeckFit(
        coulomb=d["coulomb"],
        stiction=d["stiction"],
        stribeck_velocity=d["stribeck_velocity"],
        viscous=d["viscous"],
        report=FitReport._from(d["report"]),
    )


def fit_presliding_stiffness(displacement: Any, force: Any, stiction: float) -> Tuple[float, FitReport]:
    """``sigma0, report``: the bristle stiffness from the presliding slope ``F ≈ σ0 x``
    (forces below ``stiction``; SPEC §4.4 stage 2)."""
    sigma0, r = _i.fit_presliding_stiffness(displacement, force, stiction)
    return sigma0, FitReport._from(r)


def fit_lugre_dynamics(
    velocity: Any,
    force: Any,
    h: float,
    *,
    coulomb: float,
    stiction: float,
    stribeck_velocity: float,
    viscous: float,
    sigma0_start: float,
) -> Tuple[float, float, FitReport]:
    """``sigma0, sigma1, report``: output-error fit of the LuGre dynamics to a record
    sampled every ``h`` that starts at rest, the steady-state part held (SPEC §4.4 stage 3)."""
    s0, s1, r = _i.fit_lugre_dynamics(
        velocity, force, h, coulomb, stiction, stribeck_velocity, viscous, sigma0_start
    )
    return s0, s1, FitReport._from(r)


def fit_coulomb_viscous(velocity: Any, force: Any, dead_band: float) -> Dict[str, Dict[str, float]]:
    """Coulomb + viscous friction per direction and symmetric (SPEC §4.2), least squares
    on the samples outside ``|v| <= dead_band``: ``{"positive"|"negative"|"symmetric":
    {"coulomb", "viscous", "samples"}}``."""
    return _i.fit_coulomb_viscous(velocity, force, dead_band)


def friction_estimate(
    t: Any,
    u: Any,
    v: Any,
    inertia: float,
    saturation: Optional[float] = None,
    time_constant: Optional[float] = None,
) -> Tuple[Any, Any, Any]:
    """The friction force of an axis ``J a = u - F`` from its samples (thesis §5.1):
    ``F = u[k-1] - J (v[k] - v[k-1]) / (t[k] - t[k-1])`` per interval (the command held
    over it), clipped to ``±saturation`` and low-passed by ``1/(T s + 1)`` with
    ``T = time_constant`` when given, as the thesis's estimate ("a saturation followed by a
    low pass filter"). The same estimator as the closed loops and :func:`identify_friction`
    (``estimation::AxisFrictionEstimator``). Returns ``(t_mid, v_mid, f)`` arrays, one value
    per interval, at its midpoint time and velocity."""
    return _i.friction_estimate(t, u, v, inertia, saturation, time_constant)
