"""Scenarios: model + chair + pose + controller + measures + optimizer, from TOML or a dict.

>>> from stsbio.scenario import load_scenario, SimulationObjective
>>> sc = load_scenario("studies/planar/H1120_normal.toml")        # doctest: +SKIP
>>> ev = SimulationObjective(sc).evaluate()                         # doctest: +SKIP
>>> ev.fitness, ev.values                                           # doctest: +SKIP
"""
from .objective import Evaluation, SimulationObjective
from .optimization import optimize_scenario, prepare_folder, write_best
from .setup import Setup, build
from .spec import DEFAULTS, Scenario, ScenarioError, from_dict, load_scenario

__all__ = ["Scenario", "ScenarioError", "load_scenario", "from_dict", "DEFAULTS", "Setup",
           "build", "SimulationObjective", "Evaluation", "optimize_scenario", "prepare_folder",
           "write_best"]
