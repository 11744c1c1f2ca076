"""models: the Rust tests' known answers through the bindings, array semantics, golden
LuGre experiments (the numbers friction-models' docs report), bad parameters."""

import math

import numpy as np
import pytest

from friction_toolkit import models
from friction_toolkit.errors import ArgumentError, FrictionModelError


def test_static_maps_known_values():
    cv = models.coulomb_viscous(0.1, 0.04)
    np.testing.assert_allclose(cv.force([2.0, -2.0, 0.0]), [0.18, -0.18, 0.0], rtol=1e-15)
    assert models.coulomb(0.3).force([1e-9])[0] == 0.3
    assert models.viscous(0.5).force([-4.0])[0] == -2.0
    s = models.stribeck(1.0, 1.5, 1e-3, viscous=0.4)
    expected = 1.0 + 0.5 * math.exp(-1.0) + 0.4e-3
    np.testing.assert_allclose(s.force([1e-3, -1e-3]), [expected, -expected], rtol=1e-15)
    s1 = models.stribeck(1.0, 2.0, 0.5, exponent=1.0)
    np.testing.assert_allclose(s1.force([-1.0]), [-(1.0 + math.exp(-2.0))], rtol=1e-15)


def test_karnopp_sticks_up_to_the_breakaway_force():
    k = models.karnopp(models.stribeck(1.0, 1.5, 0.01, viscous=0.2), 1e-4)
    f = k.force_with_applied([0.0, 5e-5, 0.0, -5e-5], [1.2, -1.4, 2.0, -3.0])
    np.testing.assert_array_equal(f, [1.2, -1.4, 1.5, -1.5])


def test_directional_and_filtered():
    d = models.directional(models.coulomb_viscous(0.2, 0.05), models.coulomb_viscous(0.1, 0.03))
    np.testing.assert_allclose(d.force([2.0, -2.0, 0.0]), [0.3, -0.16, 0.0], rtol=1e-15)
    f = models.filtered(models.coulomb_viscous(0.1, 0.04), 0.01)
    state = f.advance([0.5], [0.0], 0.02)
    np.testing.assert_allclose(state, [0.12 * (1 - math.exp(-2.0))], rtol=1e-14)
    assert f.is_dynamic and not models.coulomb(0.1).is_dynamic


def test_lugre_steady_state_is_the_stribeck_curve_plus_viscous():
    m = models.lugre_canudas_1995()
    v = np.array([1e-3, -2e-3, 0.01])
    z = m.steady_state(v)
    g = 1.0 + 0.5 * np.exp(-((v / 1e-3) ** 2))
    np.testing.assert_allclose(m.force(v, z), np.sign(v) * g + 0.4 * v, rtol=1e-12)
    np.testing.assert_allclose(m.state_derivative(v, z), 0.0, atol=1e-12)
    assert m.is_dissipative is False  # the 1995 set does not satisfy the sufficient condition


def test_dahl_exact_update_stays_bounded_for_any_step():
    m = models.dahl(1e5, 0.1, 0.0)
    for dt in (1e-6, 1e-3, 1.0, 1e3):
        assert abs(m.advance([1.0], [0.0], dt)[0]) <= 0.1 / 1e5 * (1 + 1e-12)


def test_simulate_settles_on_the_sliding_force_and_matches_advance():
    m = models.lugre_canudas_1995()
    v = np.full(2000, 1e-2)
    f, z = m.simulate(v, 1e-4)
    assert z[0] == 0.0
    np.testing.assert_allclose(z[1], m.advance([1e-2], [0.0], 1e-4)[0], rtol=1e-15)
    np.testing.assert_allclose(f[-1], 1.0 + 0.5 * math.exp(-100.0) + 0.4e-2, rtol=1e-9)
    # A position ramp is the same motion.
    x = 1e-2 * 1e-4 * np.arange(2000)
    vp, fp, zp = m.simulate_position(x, 1e-4)
    np.testing.assert_allclose(vp, 1e-2, rtol=1e-9)
    np.testing.assert_allclose(fp[-1], f[-1], rtol=1e-9)


def test_golden_presliding_and_stick_slip_match_the_documented_numbers():
    p = models.presliding()
    assert abs(np.abs(p["displacement"]).max() - 46.5e-6) < 0.05e-6
    assert np.abs(p["velocity"]).max() < 1e-3  # no gross sliding
    s = models.stick_slip()
    assert abs(s["period"] - 6.363) < 5e-4


def test_golden_lag_and_breakaway_match_the_documented_numbers():
    loops = models.frictional_lag([1.0, 10.0, 25.0])
    areas = [l["loop_area"] for l in loops]
    for got, want in zip(areas, [5.2e-6, 4.8e-5, 9.4e-5]):
        assert abs(got - want) < 0.05 * want, areas
    b = models.breakaway([0.5, 50.0])
    assert abs(b[0]["breakaway_force"] - 1.457) < 5e-4
    assert abs(b[1]["breakaway_force"] - 1.007) < 5e-4


def test_golden_with_another_model_and_bad_rate():
    d = models.presliding(models.dahl(1e5, 1.0, 0.4))
    assert len(d["time"]) == len(d["displacement"]) > 10
    with pytest.raises(FrictionModelError):
        models.breakaway([0.0])
    with pytest.raises(FrictionModelError):
        models.frictional_lag([0.0])


@pytest.mark.parametrize(
    "build, field",
    [
        (lambda: models.dahl(0.0, 0.1, 0.04), "sigma0"),
        (lambda: models.dahl(1.0, 0.1, -0.1), "viscous"),
        (lambda: models.lugre(1e5, 316.0, 0.4, 1.0, 0.5, 1e-3), "stiction"),
        (lambda: models.lugre(1e5, 316.0, 0.4, 1.0, 1.5, 0.0), "stribeck_velocity"),
        (lambda: models.lugre(1e5, 316.0, 0.4, 1.0, 1.5, 1e-3, vd=-1.0), "vd"),
        (lambda: models.stribeck(1.0, 1.5, 1e-3, exponent=0.0), "exponent"),
        (lambda: models.coulomb_viscous(-1.0, 0.0), "coulomb"),
        (lambda: models.coulomb_viscous(float("nan"), 0.0), "coulomb"),
        (lambda: models.filtered(models.coulomb(0.1), 0.0), "time_constant"),
        (lambda: models.regularised(models.coulomb(0.1), 0.0), "epsilon"),
    ],
)
def test_bad_parameters_name_the_field(build, field):
    with pytest.raises(FrictionModelError, match=f"`{field}`") as info:
        build()
    assert isinstance(info.value, ValueError)


def test_bad_composition_and_arguments():
    with pytest.raises(ArgumentError):
        models.karnopp(models.dahl(1.0, 0.1), 1e-3)
    with pytest.raises(ArgumentError):
        models.regularised(models.coulomb(0.1), 1e-3, kind="cubic")
    with pytest.raises(ArgumentError):
        models.coulomb(0.1).force([1.0, 2.0], [0.0, 0.0, 0.0])
    with pytest.raises(ArgumentError):
        models.dahl(1.0, 0.1).simulate([1.0, 2.0], 0.0)
    m = models.lugre(1e5, 316.0, 0.4, 1.0, 1.5, 1e-3, vd=1e-3)
    assert m.params["vd"] == 1e-3 and m.kind == "lugre"
    # σ2 is `viscous`, as in coulomb_viscous, stribeck and dahl.
    assert m.params["viscous"] == 0.4 and "sigma2" not in m.params
    k = models.lugre(sigma0=1e5, sigma1=316.0, viscous=0.4, coulomb=1.0, stiction=1.5, stribeck_velocity=1e-3, vd=1e-3)
    assert k.params == m.params
    assert "lugre" in repr(m)
