"""The thesis's experiments on the simulated Furuta pendulum: run a registered scenario, a
TOML text or a dict (the TOML file's keys), get ``J``, its parts, the identified parameters
and the traces as arrays; run a sweep file.

>>> from friction_toolkit import experiments
>>> r = experiments.run("sim-dahl-pos", horizon=2.0)
>>> r.status, r.summary["samples"]
('ok', 2000)
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Union

import numpy as np

from ._native import experiments as _e

__all__ = ["ScenarioResult", "SweepResult", "ids", "scenario_toml", "run", "run_sweep"]


@dataclass(frozen=True)
class ScenarioResult:
    """A scenario's result: ``J = J_state + J_control`` (None when the run diverged), the
    identified parameters, the whole summary entry and the traces as arrays."""

    id: str
    status: str
    J: Optional[float]
    J_state: Optional[float]
    J_control: Optional[float]
    identified: Dict[str, float]
    summary: Dict[str, Any]
    trace: Dict[str, np.ndarray]
    identification_trace: Optional[Dict[str, np.ndarray]]


@dataclass(frozen=True)
class SweepResult:
    """A sweep's run report and its cells (one dict per row of ``cells.csv``)."""

    report: Dict[str, Any]
    columns: List[str]
    cells: List[Dict[str, str]]


def ids() -> List[str]:
    """The registered scenario ids."""
    return _e.ids()


def scenario_toml(id: str) -> str:
    """A registered scenario as TOML text, to edit and pass to :func:`run`."""
    return _e.scenario_toml(id)


def run(
    scenario: Union[str, Mapping[str, Any], "os.PathLike[str]"],
    *,
    horizon: Optional[float] = None,
    seed: Optional[int] = None,
) -> ScenarioResult:
    """Runs a scenario: a registered id (``"sim-dahl-pos"``), TOML text (anything with
    ``=``), a path to a TOML file, or a dict with the TOML file's keys. ``horizon`` (s) and
    ``seed`` override the scenario's. The simulation runs without the GIL."""
    if isinstance(scenario, Mapping):
        source, kind = json.dumps(scenario), "json"
    elif isinstance(scenario, os.PathLike):
        with open(scenario, encoding="utf-8") as f:
            source, kind = f.read(), "toml"
    elif isinstance(scenario, str):
        source, kind = scenario, ("toml" if "=" in scenario else "id")
    else:
        from .errors import ArgumentError

        raise ArgumentError(f"scenario must be an id, TOML text, a path or a dict, not {type(scenario).__name__}")
    summary, trace, ident = _e.run_scenario(source, kind, horizon, seed)
    s = json.loads(summary)
    return ScenarioResult(
        id=s["id"],
        status=s["status"],
        J=s["J"],
        J_state=s["J_state"],
        J_control=s["J_control"],
        identified=dict(s["identified"]),
        summary=s,
        trace=trace,
        identification_trace=ident,
    )


def run_sweep(
    file: Union[str, "os.PathLike[str]"],
    out: Union[str, "os.PathLike[str]"],
    *,
    threads: Optional[int] = None,
    max_cells: Optional[int] = None,
) -> SweepResult:
    """Runs the cells of a sweep file into the folder ``out`` (``cells.csv``,
    ``manifest.json``; cells already there are skipped, so a rerun resumes)."""
    report, columns, rows = _e.run_sweep(os.fspath(file), os.fspath(out), threads, max_cells)
    return SweepResult(report=report, columns=columns, cells=[dict(zip(columns, r)) for r in rows])

