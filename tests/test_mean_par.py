"""tools/mean_par.py: a run's search mean, merged into its start file, as a new start."""
from __future__ import annotations

import numpy as np
import pytest

from stsbio.control import ParameterSet
from stsbio.optimize import optimize
from stsbio.optimize.checkpoint import load_checkpoint

from repo_modules import load


def _sphere(x):
    return float(np.sum((np.asarray(x) - 0.3) ** 2))


def test_the_searched_parameters_take_the_checkpoints_mean_the_rest_stay(tmp_path):
    tool = load("tools/mean_par.py")
    run = tmp_path / "run"
    optimize(_sphere, [1.0, -1.0], [0.5, 0.5], names=["a", "c"], out_dir=run, popsize=6,
             max_generations=8, evaluator="serial", progress=False)
    start = ParameterSet(["a", "b", "c"], [1.0, 7.0, -1.0], [0.5, 0.0, 0.5],
                         [-9] * 3, [9] * 3)
    src, out = tmp_path / "start.par", tmp_path / "mean.par"
    start.write_par(src)
    tool.main([str(run), str(src), str(out)])
    got = ParameterSet.read_par(out)
    want = load_checkpoint(run)["cmaes"]["es"].result.xfavorite
    assert got.names == ["a", "b", "c"] and got["b"] == 7.0
    np.testing.assert_array_equal([got["a"], got["c"]], want)
    np.testing.assert_array_equal(got.mean[[0, 2]], want)
    np.testing.assert_array_equal(got.std, start.std)
    assert abs(got["a"] - 0.3) < abs(1.0 - 0.3)      # the search moved towards its optimum


def test_a_folder_without_a_checkpoint_or_a_start_missing_a_name_is_refused(tmp_path):
    tool = load("tools/mean_par.py")
    src = tmp_path / "start.par"
    ParameterSet(["a"], [1.0], [0.5], [-9], [9]).write_par(src)
    with pytest.raises(SystemExit, match="no checkpoint"):
        tool.main([str(tmp_path), str(src), str(tmp_path / "o.par")])
    run = tmp_path / "run"
    optimize(_sphere, [1.0, -1.0], [0.5, 0.5], names=["a", "c"], out_dir=run, popsize=6,
             max_generations=2, evaluator="serial", progress=False)
    with pytest.raises(SystemExit, match="not in the start file"):
        tool.main([str(run), str(src), str(tmp_path / "o.par")])
