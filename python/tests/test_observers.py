"""observers: the crate's documented settling, run == step-by-step, bad input."""

import numpy as np
import pytest

from friction_toolkit import models, observers
from friction_toolkit.errors import ArgumentError, ObserverError


def test_dahl_observer_settles_on_the_sliding_friction():
    # observers' lib.rs example: fc + fv v after 2000 samples of 1 ms at 0.5 rad/s.
    obs = observers.dahl(models.dahl(2.0, 0.1, 0.04), k=15.0)
    est, state = obs.run(1e-3, np.full(2000, 0.5))
    assert abs(obs.estimate(0.5) - (0.1 + 0.04 * 0.5)) < 1e-6
    assert state[0] == 0.0 and len(est) == 2000


def test_run_equals_stepping():
    model = models.lugre_canudas_1995()
    rng = np.random.default_rng(0)
    v = 1e-3 * np.sin(np.linspace(0, 20, 500))
    u = 0.1 * rng.standard_normal(500)
    a = observers.lugre(model, rho=2.0)
    b = observers.lugre(model, rho=2.0)
    est, _ = a.run(1e-3, v, passive_output=u)
    stepped = []
    for vk, uk in zip(v, u):
        stepped.append(b.estimate(vk, passive_output=uk))
        b.update(1e-3, vk, passive_output=uk)
    np.testing.assert_array_equal(est, stepped)
    assert a.state == b.state
    a.reset()
    assert a.state == 0.0


def test_disturbance_and_adaptive_observers_run():
    d = observers.disturbance(0.01, 50.0)
    est, _ = d.run(1e-3, np.zeros(3000), applied=np.full(3000, 0.2))
    # J ω̇ = u − d with ω ≡ 0 and u = 0.2: the disturbance is 0.2.
    assert abs(est[-1] - 0.2) < 1e-6
    ad = observers.adaptive_lugre(models.lugre_canudas_1995(), 1.0, 0.1, 0.2, 5.0)
    ad.run(1e-3, np.full(100, 1e-3), passive_output=np.zeros(100))
    assert ad.level == 1.0  # no passive output, no adaptation


def test_bad_observer_input():
    with pytest.raises(ObserverError):
        observers.dahl(models.dahl(2.0, 0.1, 0.04), k=-1.0)
    with pytest.raises(ObserverError) as info:
        observers.dahl(models.dahl(2.0, 0.1, 0.04), k=1.0).update(float("nan"), 0.1)
    assert isinstance(info.value, ValueError)
    with pytest.raises(ObserverError):
        observers.dahl(models.dahl(2.0, 0.1, 0.04), k=1.0).run(1e-3, [0.1, float("inf")])
    with pytest.raises(ArgumentError):
        observers.dahl(models.dahl(2.0, 0.1, 0.04), k=1.0, rho=1.0)
    with pytest.raises(ArgumentError):
        observers.lugre(models.dahl(2.0, 0.1, 0.04))
    with pytest.raises(ArgumentError):
        observers.dahl(models.dahl(2.0, 0.1), k=1.0).run(1e-3, [0.1, 0.2], control=[0.0])
