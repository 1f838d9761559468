"""Optimization engine: CMA-ES over any picklable objective ``x -> float | (float, dict)``.

>>> from stsbio.optimize import optimize, SerialEvaluator
>>> res = optimize(sphere, x0=[1.0] * 10, std=0.5, evaluator=SerialEvaluator(),
...                out_dir="results/sphere", max_generations=200, seed=1)   # doctest: +SKIP

Modules: :mod:`.cmaes` (CMA-ES driver, bounds, stop criteria), :mod:`.run` (one run:
loop, results, checkpoints), :mod:`.batch` (several seeds), :mod:`.evaluators`
(serial, process pool, dask), :mod:`.faults` (failed candidates), :mod:`.checkpoint`,
:mod:`.results` (results folder), :mod:`.progress` (atomic writes: :mod:`stsbio.atomic`),
:mod:`.stop` (a stop asked for by a signal, taken before the next generation).
"""
from .batch import BatchResult, run_batch
from .checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from .cmaes import CMAES, CMAESSettings, reflect, relative_progress
from .evaluators import DaskEvaluator, Evaluator, ProcessPoolEvaluator, SerialEvaluator, make_evaluator
from .faults import DEFAULT_PENALTY, EvalResult, evaluate_safely, penalize
from .progress import ProgressReporter
from .results import ResultsFolder, format_par, par_name
from .run import OptimizationResult, Run, optimize

__all__ = [
    "optimize", "Run", "OptimizationResult", "run_batch", "BatchResult",
    "CMAES", "CMAESSettings", "reflect", "relative_progress",
    "Evaluator", "SerialEvaluator", "ProcessPoolEvaluator", "DaskEvaluator", "make_evaluator",
    "EvalResult", "evaluate_safely", "penalize", "DEFAULT_PENALTY",
    "save_checkpoint", "load_checkpoint", "CheckpointError",
    "ResultsFolder", "format_par", "par_name", "ProgressReporter",
]
