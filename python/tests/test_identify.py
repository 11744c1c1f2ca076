"""identify: round trips from arrays to parameters (with standard errors), bad data."""

import numpy as np
import pytest

from friction_toolkit import identify, models
from friction_toolkit.errors import ArgumentError, EstimationInputError, IdentificationError


def test_stribeck_round_trip():
    truth = models.stribeck(0.1, 0.15, 0.02, viscous=0.04)
    v = np.concatenate([np.geomspace(1e-3, 1.0, 30), -np.geomspace(1e-3, 1.0, 30)])
    rng = np.random.default_rng(1)
    f = truth.force(v) + 1e-4 * rng.standard_normal(v.size)
    fit = identify.fit_stribeck(v, f)
    for name, want in [("coulomb", 0.1), ("stiction", 0.15), ("stribeck_velocity", 0.02), ("viscous", 0.04)]:
        got = getattr(fit, name)
        p = fit.report[name]
        assert p.value == got
        # Within four standard errors of the truth, and the errors are informative.
        assert abs(got - want) < 4 * p.std_error, (name, got, want, p.std_error)
        assert p.relative_std_error < 0.1
    assert fit.report.condition_number >= 1.0
    assert len(fit.report.weakest_direction) == 4


def test_exact_data_pin_the_parameters():
    truth = models.stribeck(0.1, 0.15, 0.02, viscous=0.04)
    v = np.concatenate([np.geomspace(1e-3, 1.0, 25), -np.geomspace(1e-3, 1.0, 25)])
    fit = identify.fit_stribeck(v, truth.force(v))
    assert abs(fit.stiction - 0.15) < 1e-6 and abs(fit.stribeck_velocity - 0.02) < 1e-6


def test_presliding_and_dynamics_round_trip():
    model = models.lugre_canudas_1995()
    # The bristle force of a slow loading from rest, fs (1 - exp(-σ0 x / fs)).
    x = np.linspace(1e-7, 5e-6, 20)
    sigma0, report = identify.fit_presliding_stiffness(x, 1.5 * -np.expm1(-1e5 * x / 1.5), stiction=1.5)
    assert abs(sigma0 - 1e5) < 1e-6 * 1e5
    assert report["sigma0"].value == sigma0
    # A small-amplitude record from rest: the dynamic fit recovers σ0, σ1.
    h = 1e-4
    t = np.arange(4000) * h
    v = 2e-4 * np.sin(2 * np.pi * 2.0 * t) * (1 - np.exp(-t / 0.01))
    f, _ = model.simulate(v, h)
    s0, s1, rep = identify.fit_lugre_dynamics(
        v, f, h, coulomb=1.0, stiction=1.5, stribeck_velocity=1e-3, viscous=0.4, sigma0_start=5e4
    )
    assert abs(s0 - 1e5) < 0.01 * 1e5, (s0, s1)
    assert abs(s1 - 1e5 ** 0.5) < 0.05 * 1e5 ** 0.5, (s0, s1)


def test_coulomb_viscous_per_direction():
    d = models.directional(models.coulomb_viscous(0.12, 0.05), models.coulomb_viscous(0.08, 0.03))
    v = np.concatenate([np.linspace(0.05, 1.0, 40), -np.linspace(0.05, 1.0, 40)])
    est = identify.fit_coulomb_viscous(v, d.force(v), 0.01)
    assert abs(est["positive"]["coulomb"] - 0.12) < 1e-6 and abs(est["negative"]["viscous"] - 0.03) < 1e-6
    assert est["positive"]["samples"] == 40


def test_bad_data():
    with pytest.raises(EstimationInputError) as info:
        identify.fit_stribeck([0.1, 0.2], [0.1])
    assert isinstance(info.value, ValueError)
    with pytest.raises(EstimationInputError):
        identify.fit_stribeck([0.1, float("nan"), 0.3, 0.4, 0.5], [0.1] * 5)
    with pytest.raises(EstimationInputError):
        identify.fit_presliding_stiffness([1e-6, 2e-6], [0.1, 0.2], stiction=-1.0)
    with pytest.raises((EstimationInputError, IdentificationError)):
        identify.fit_presliding_stiffness([1e-6, 2e-6, 3e-6], [-0.1, -0.2, -0.3], stiction=1.5)


def axis_log(j=0.01, h=1e-3, n=20_000, sub=20):
    """An axis J = 0.01 with Coulomb 0.12 / 0.08 and viscous 0.05 / 0.03 per direction,
    driven by a slow sinusoid, simulated finely (sticking while |u| <= fc) and logged every
    h (estimation's identify_friction example, with directional friction)."""
    t = np.arange(n) * h
    u = 0.4 * np.sin(2.0 * t)
    v = np.empty(n)
    w = 0.0
    for k in range(n):
        v[k] = w
        for _ in range(sub):
            fc, fv = (0.12, 0.05) if (w > 0 or (w == 0 and u[k] > 0)) else (0.08, 0.03)
            if abs(w) < 1e-9 and abs(u[k]) <= fc:
                f = u[k]
            else:
                f = fc * np.sign(w) + fv * w
            nxt = w + h / sub * (u[k] - f) / j
            w = 0.0 if nxt * w < 0 else nxt
    return t, u, v


@pytest.fixture(scope="module")
def log():
    return axis_log()


def test_identify_friction_round_trip(log):
    t, u, v = log
    id_ = identify.identify_friction(t, u, v=v, inertia=0.01)
    vals = {p.name: p.value for p in id_.per_direction}
    for name, want in [("positive.coulomb", 0.12), ("negative.coulomb", 0.08), ("positive.viscous", 0.05), ("negative.viscous", 0.03)]:
        p = id_[name]
        assert p.value is not None and abs(p.value - want) < 0.03 * want + 4 * p.std_error, (name, vals)
    assert id_.model == "coulomb-viscous" and not id_.inertia_identified
    assert "[friction]" in id_.toml and id_.samples == len(t)
    assert not id_.not_identified and {"coulomb", "viscous"} <= set(id_.values)
    # The symmetric table values are the means of the two directions (the symmetric line
    # alone gave coulomb = 0.243 on this log).
    assert abs(id_["coulomb"].value - 0.10) < 1e-3 and abs(id_["viscous"].value - 0.04) < 1e-3, vals


def test_identify_friction_refuses(log):
    t, u, v = log
    with pytest.raises(EstimationInputError, match="unknown model"):
        identify.identify_friction(t, u, v=v, inertia=0.01, model="coulomb")
    with pytest.raises(EstimationInputError):
        identify.identify_friction(t, u, v=v, inertia=-1.0)
    with pytest.raises(EstimationInputError):
        identify.identify_friction(t, u)  # neither x nor v


def test_friction_estimate_is_u_minus_j_a():
    # J = 0.01, u = 0.3 held, against a friction of 0.1: a = 20, sampled unevenly.
    t = np.cumsum([0.0, 1e-3, 2e-3, 1e-3, 5e-4])
    v = 20.0 * t
    u = np.full_like(t, 0.3)
    tm, vm, f = identify.friction_estimate(t, u, v, 0.01)
    assert len(f) == len(t) - 1
    assert np.allclose(f, 0.1, atol=1e-12) and np.allclose(tm, 0.5 * (t[1:] + t[:-1]))
    assert np.allclose(vm, 0.5 * (v[1:] + v[:-1]))
    # The thesis's saturation, then the low pass (its first value passes).
    _, _, f = identify.friction_estimate(t, u, v, 0.01, saturation=0.05, time_constant=0.01)
    assert np.all(np.abs(f) <= 0.05) and f[0] == 0.05
    with pytest.raises(ArgumentError):
        identify.friction_estimate(t, u[:-1], v, 0.01)
    with pytest.raises(EstimationInputError):
        identify.friction_estimate(t, u, v, 0.0)
    with pytest.raises(EstimationInputError):
        identify.friction_estimate(t[::-1], u, v, 0.01)
