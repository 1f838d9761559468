"""Replay a condition's optimized solution: find its parameters, re-simulate, keep everything.

A results folder (written by :func:`stsbio.scenario.optimize_scenario`) holds the scenario
as run (``scenario.toml``) and its best parameters: ``best.par`` (newer code) or the newest
``NNNN_<fitness>.par`` (one per new best).  A batch of several runs keeps one ``seed_<k>``
folder per run; the run with the lowest best fitness is replayed.

The replay adds a knee :class:`~stsbio.measures.JointLoad` measure with weight 0 (and no
threshold) when the scenario has none, so every solution's knee load is sampled and
reported; it changes no fitness.
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from .definition import StudyCondition, StudyError

__all__ = ["Solution", "Replay", "find_solution", "replay", "REPORT_KNEE_LOAD"]

REPORT_KNEE_LOAD = "knee_load_report"
_PAR = re.compile(r"^(\d{4,})_.*\.par$")


@dataclass(frozen=True)
class Solution:
    folder: Path          # the run folder replayed (a seed folder of a batch, or the folder)
    scenario: Path        # its scenario.toml
    par: Path             # the parameters replayed


@dataclass
class Replay:
    condition: StudyCondition
    solution: Solution
    evaluation: object    # stsbio.scenario.Evaluation (trajectory and record kept)
    setup: object         # stsbio.scenario.Setup (model, initial pose, template)
    parameters: dict      # name -> value of every controller parameter

    @property
    def model(self):
        return self.setup.model

    @property
    def state_transition(self) -> Optional[float]:
        """The controller's P1 -> P2 switch time (s), when it has one."""
        v = self.parameters.get("P1.duration")
        return float(v) if v is not None and math.isfinite(v) else None


def _best_par(folder: Path) -> Optional[Path]:
    if (folder / "best.par").is_file():
        return folder / "best.par"
    numbered = [(int(m.group(1)), p) for p in folder.glob("*.par")
                if (m := _PAR.match(p.name))]
    return max(numbered)[1] if numbered else None


def _fitness(folder: Path) -> float:
    try:
        return float(json.loads((folder / "best_measures.json").read_text())["fitness"])
    except (OSError, ValueError, KeyError, TypeError):
        return math.inf


def find_solution(folder: Path) -> Optional[Solution]:
    """The solution in a results folder, or None when it has none (not optimized yet)."""
    folder = Path(folder)
    if not folder.is_dir():
        return None
    candidates = [folder] + sorted(p for p in folder.glob("seed_*") if p.is_dir())
    found = []
    for f in candidates:
        par = _best_par(f)
        if par is not None and (f / "scenario.toml").is_file():
            found.append((_fitness(f), len(found), Solution(f, f / "scenario.toml", par)))
    if not found:
        return None
    # a batch's top folder may hold a copy of the best seed's best.par: prefer real runs
    return min(found)[2]


def replay(condition: StudyCondition, solution: Optional[Solution] = None) -> Optional[Replay]:
    """Re-simulate a condition's solution (None when it has none)."""
    from ..control import ParameterSet
    from ..scenario import ScenarioError, SimulationObjective, load_scenario
    sol = solution or find_solution(condition.solution)
    if sol is None:
        return None
    scenario = load_scenario(sol.scenario)
    if not any(m.get("type") == "JointLoad" for m in scenario.measures):
        scenario = scenario.with_changes(measures=list(scenario.measures) + [
            {"type": "JointLoad", "name": REPORT_KNEE_LOAD, "joints": ["knee_r", "knee_l"],
             "max_bw": math.inf, "weight": 0.0}])
    objective = SimulationObjective(scenario)
    try:
        par = ParameterSet.read_par(sol.par)
    except (OSError, ValueError) as err:
        raise StudyError(f"{sol.par}: cannot read the solution's parameters: {err}") from None
    names = objective.template.names
    missing = [n for n in names if n not in par]
    if missing:
        raise StudyError(f"{sol.par}: {len(missing)} controller parameters of "
                         f"{sol.scenario} missing, first {missing[:3]}")
    values = {n: float(par[n]) for n in names}
    try:
        ev = objective.evaluate(values)
    except ScenarioError:
        raise
    full = dict(zip(names, objective.full_values(values)))
    return Replay(condition, sol, ev, objective.setup, full)
