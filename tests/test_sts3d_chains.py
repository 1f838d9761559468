"""The declared run chains of the 3-D study's solutions (tools/make_sts3d_chains.py).

Every step, started from the best the historical run before it found (committed), must
start exactly where that run started: the same values and search stds as the run's own
scenario with the start file it read.  So ``stsbio study --optimize`` reruns the chains
that made the solutions, hand changes included, and no step's start is a guess.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from stsbio.scenario import load_scenario
from stsbio.scenario.setup import build
from stsbio.study import load_study

from repo_modules import load

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "studies" / "sts3d"
chains = load("tools/make_sts3d_chains.py")


def _steps():
    for solution, (root, steps) in chains.CHAINS.items():
        before = root
        for k, st in enumerate(steps, start=1):
            yield solution, k, st, before
            before = st.committed


@pytest.mark.parametrize("solution,k,step,before", list(_steps()),
                         ids=lambda v: v if isinstance(v, str) else None)
def test_each_step_starts_where_its_run_started(solution, k, step, before):
    name = chains.step_name(solution, k, chains.CHAINS[solution][1])
    declared = load_scenario(STUDY / "stages" / "chains" / f"{name}.toml")
    ran = load_scenario(STUDY / step.run / "scenario.toml")
    # the declared step names the step before's results folder; here, its committed best
    want = build(ran).template
    got = build(declared.with_changes(controller={"init": str(STUDY / before)})).template
    assert got.names == want.names
    np.testing.assert_allclose(got.value, want.value, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got.std, want.std, rtol=1e-12, atol=1e-15)
    assert declared["optimizer"]["max_generations"] == step.generations
    for sec in ("chair", "pose", "simulation"):
        assert declared[sec] == ran[sec]
    assert declared.measures == ran.measures


def test_the_written_files_are_the_tools():
    for solution in chains.CHAINS:
        for sc in chains.chain_scenarios(solution):
            path = STUDY / "stages" / "chains" / f"{sc.name}.toml"
            assert path.read_text().split("\n", 1)[1] == sc.to_toml(), path


def test_study_runs_each_chain_into_its_solution_folder():
    study = load_study(STUDY / "study.toml")
    for solution, (_, steps) in chains.CHAINS.items():
        c = study.condition(*solution.split("_"))
        names = [chains.step_name(solution, k, steps) for k in range(1, len(steps) + 1)]
        assert [p.stem for p in c.stages] == names[:-1]
        assert c.final is not None and c.final.stem == names[-1]
        assert c.solution == STUDY / "results" / solution

