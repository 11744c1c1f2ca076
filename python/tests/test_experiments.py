"""experiments: registered, TOML and dict scenarios give the same run; sweeps; bad input."""

import numpy as np
import pytest

from friction_toolkit import experiments
from friction_toolkit.errors import ExperimentInputError


@pytest.fixture(scope="module")
def short_dahl():
    return experiments.run("sim-dahl-observer-pos", horizon=2.0)


def test_registered_scenario(short_dahl):
    r = short_dahl
    assert r.status == "ok" and r.summary["samples"] == 2000
    assert r.J > 0 and abs(r.J - (r.J_state + r.J_control)) < 1e-12 * r.J
    assert set(r.identified) >= {"sigma0"}, r.identified  # identified by RLS first
    assert abs(r.identified["sigma0"] - 2.0) < 0.1
    cols = list(r.trace)
    assert "t" in cols or "time" in cols
    lengths = {len(v) for v in r.trace.values()}
    assert len(lengths) == 1 and all(isinstance(v, np.ndarray) for v in r.trace.values())
    assert r.identification_trace is not None


def test_toml_and_dict_give_the_same_run(short_dahl):
    text = experiments.scenario_toml("sim-dahl-observer-pos")
    assert "sim-dahl-observer-pos" in experiments.ids()
    r = experiments.run(text, horizon=2.0)
    assert r.J == short_dahl.J and r.identified == short_dahl.identified
    import tomllib

    r2 = experiments.run(tomllib.loads(text), horizon=2.0)
    assert r2.J == short_dahl.J


def test_sweep(tmp_path):
    sweep = tmp_path / "s.toml"
    sweep.write_text(
        '[sweep]\nname = "py"\nseeds = [1, 2]\nhorizon = 0.5\nidentification_horizon = 0.5\n'
        'outputs = ["status", "J"]\n[template]\nscenario = "sim-dahl-pos"\n'
        '[[factor]]\nname = "h"\npath = "sample_period"\nlevels = [0.001, 0.002]\n',
        encoding="utf-8",
    )
    try:
        res = experiments.run_sweep(sweep, tmp_path / "out", threads=1)
    except ExperimentInputError as e:
        pytest.fail(f"sweep file rejected: {e}")
    assert res.report["complete"] and res.report["ran"] == 4
    assert len(res.cells) == 4 and all(c["status"] == "ok" and float(c["J"]) > 0 for c in res.cells)
    again = experiments.run_sweep(sweep, tmp_path / "out", threads=1)
    assert again.report["skipped"] == 4 and again.cells == res.cells


def test_bad_scenarios():
    with pytest.raises(ExperimentInputError, match="unknown scenario"):
        experiments.run("no-such-scenario")
    with pytest.raises(ExperimentInputError):
        experiments.run('id = "x"\nnonsense = 1\n')
    with pytest.raises(ExperimentInputError):
        experiments.run({"id": "x", "nonsense": 1})
    with pytest.raises(ValueError):
        experiments.run("sim-dahl-pos", horizon=-1.0)
