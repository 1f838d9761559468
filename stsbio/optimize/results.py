"""The results folder of one optimization run.

Contents (all written by :class:`ResultsFolder`):

``<scenario file name>``
    A copy of the scenario file, if one was given.
``history.csv``
    One row per generation: ``generation, evaluations, best, best_so_far, median,
    mean, sigma, progress, errors, wall_time`` then ``m.<measure>`` columns, the
    per-measure breakdown of the generation's best candidate.  ``best`` is the lowest
    fitness CMA-ES was told (a penalty when every candidate failed); ``median`` and
    ``mean`` are over the candidates that did not fail; ``progress`` is the min-progress
    trend (:func:`~stsbio.optimize.cmaes.relative_progress`, empty until the window is
    full); ``errors`` counts faulty candidates of the generation; ``wall_time`` is
    seconds since the run started (summed over resumed sessions).
``evaluations.csv``
    One row per evaluation: ``generation, index, fitness, <measures...>, error``
    (``fitness`` is the objective's value, empty if it failed; ``error`` one line).
``errors.log``
    The full traceback of every faulty evaluation, with generation and index.
``GGGG_F.par``
    At each new best (``0042_12.345.par`` = generation 42, fitness 12.345): one line
    per parameter, ``name<TAB>best<TAB>mean<TAB>std`` (best candidate, search mean and
    per-parameter std of that generation), no header, written atomically.
``status.json``
    The run's state: ``running``/``finished``/``interrupted``, stop reason, generation,
    evaluations, errors, best fitness and .par, seed, timestamps; written atomically.
``checkpoint.pkl``
    See :mod:`stsbio.optimize.checkpoint`.

The two CSV files grow by appending (an atomic rewrite per generation would cost
O(generations^2)); each generation's rows are flushed before its checkpoint is
written, and on resume the files are cut back to the row counts the checkpoint
recorded, so they always match the checkpointed state.  Should new measure names
appear, the file is rewritten atomically with the extra columns.
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import shutil
import time
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from ..atomic import atomic_write_text

__all__ = ["CsvLog", "ResultsFolder", "format_par", "par_name"]


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, (float, np.floating)):
        return "" if math.isnan(v) else repr(float(v))
    return str(v)


class CsvLog:
    """An append-only CSV file whose columns can grow (see the module docstring)."""

    def __init__(self, path: Path, columns: Sequence[str], extra_prefix: str = "", fsync: bool = True):
        self.fsync = fsync
        self.path = Path(path)
        self.base = list(columns)
        self.extra: list[str] = []
        self.prefix = extra_prefix
        self.rows = 0

    @property
    def columns(self) -> list[str]:
        return self.base + [self.prefix + m for m in self.extra]

    def _render(self, rows: Iterable[dict], header: bool) -> str:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        if header:
            w.writerow(self.columns)
        for r in rows:
            w.writerow([_cell(r.get(c)) for c in self.columns])
        return buf.getvalue()

    def append(self, rows: Sequence[dict], measures: Iterable[str] = ()) -> None:
        new = [m for m in dict.fromkeys(measures) if m not in self.extra]
        if new or not self.path.exists():
            old = self.read_rows()
            self.extra += new
            atomic_write_text(self.path, self._render(old, header=True), self.fsync)
        with open(self.path, "a", encoding="utf-8", newline="") as f:
            f.write(self._render(rows, header=False))
            if self.fsync:
                f.flush()
                os.fsync(f.fileno())
        self.rows += len(rows)

    def read_rows(self) -> list[dict]:
        """The data rows on disk as dicts of strings (keys: the file's header)."""
        if not self.path.exists():
            return []
        with open(self.path, encoding="utf-8", newline="") as f:
            return list(csv.DictReader(f))

    def truncate(self, rows: int, extra: Sequence[str]) -> None:
        """Cut the file back to its first ``rows`` data rows and the columns ``extra``."""
        self.extra = list(extra)
        kept = self.read_rows()[:rows]
        atomic_write_text(self.path, self._render(kept, header=True), self.fsync)
        self.rows = len(kept)

    def state(self) -> dict:
        return {"rows": self.rows, "extra": list(self.extra)}


def par_name(generation: int, fitness: float) -> str:
    """``0042_12.345.par``: generation and fitness of a new best; ``start_12.345.par``
    for generation -1, the scored start point (``CMAESSettings.score_start``)."""
    text = f"{fitness:.3f}" if abs(fitness) >= 1 else f"{fitness:.4g}"
    return f"start_{text}.par" if generation < 0 else f"{generation:04d}_{text}.par"


def format_par(names: Sequence[str], best: np.ndarray, mean: np.ndarray, std: np.ndarray) -> str:
    """The .par text: ``name<TAB>best<TAB>mean<TAB>std`` per line (round-trip floats)."""
    return "".join(f"{n}\t{float(b)!r}\t{float(m)!r}\t{float(s)!r}\n" for n, b, m, s in zip(names, best, mean, std))


class ResultsFolder:
    """Writes one run's results folder (see the module docstring)."""

    HISTORY = ["generation", "evaluations", "best", "best_so_far", "median", "mean",
               "sigma", "progress", "errors", "wall_time"]
    EVALUATIONS = ["generation", "index", "fitness"]

    def __init__(self, path: str | os.PathLike, durable: bool = True):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)
        self.durable = durable  # fsync every write (see atomic_write_bytes)
        self.history = CsvLog(self.path / "history.csv", self.HISTORY, "m.", durable)
        self.evaluations = _EvaluationsLog(self.path / "evaluations.csv", self.EVALUATIONS, "", durable)

    def copy_scenario(self, scenario_file: str | os.PathLike | None) -> Path | None:
        if scenario_file is None:
            return None
        src = Path(scenario_file)
        dst = self.path / src.name
        if src.resolve() != dst.resolve():
            atomic_write_text(dst, src.read_text(encoding="utf-8"), self.durable)
        return dst

    def write_generation(self, history_row: dict, best_measures: dict, evaluation_rows: list[dict],
                         measure_names: Iterable[str]) -> None:
        self.evaluations.append(evaluation_rows, measure_names)
        row = dict(history_row, **{"m." + k: v for k, v in best_measures.items()})
        self.history.append([row], best_measures.keys())

    def log_errors(self, generation: int, faults: list[tuple[int, str, str | None]]) -> None:
        if not faults:
            return
        with open(self.path / "errors.log", "a", encoding="utf-8") as f:
            for index, error, tb in faults:
                f.write(f"generation {generation} index {index}: {error}\n")
                if tb:
                    f.write("".join("    " + line + "\n" for line in tb.rstrip().splitlines()))

    def write_par(self, generation: int, fitness: float, names, best, mean, std) -> Path:
        path = self.path / par_name(generation, fitness)
        atomic_write_text(path, format_par(names, best, mean, std), self.durable)
        return path

    def write_status(self, status: dict) -> None:
        status = dict(status, updated=time.strftime("%Y-%m-%dT%H:%M:%S"))
        atomic_write_text(self.path / "status.json", json.dumps(status, indent=2, default=_json_default) + "\n", self.durable)

    def read_status(self) -> dict | None:
        p = self.path / "status.json"
        return json.loads(p.read_text(encoding="utf-8")) if p.exists() else None

    def files_state(self) -> dict:
        return {"history": self.history.state(), "evaluations": self.evaluations.state()}

    def restore_files(self, state: dict) -> None:
        self.history.truncate(state["history"]["rows"], state["history"]["extra"])
        self.evaluations.truncate(state["evaluations"]["rows"], state["evaluations"]["extra"])

    def has_results(self) -> bool:
        return any((self.path / n).exists() for n in ("history.csv", "checkpoint.pkl", "status.json"))

    def clear(self) -> None:
        """Remove what a previous run wrote here (used when starting over)."""
        for p in self.path.iterdir():
            if p.suffix in (".par", ".csv", ".log", ".pkl") or p.name == "status.json":
                p.unlink() if p.is_file() else shutil.rmtree(p)


class _EvaluationsLog(CsvLog):
    """evaluations.csv: measure columns sit between ``fitness`` and ``error``."""

    @property
    def columns(self) -> list[str]:
        return self.base + self.extra + ["error"]


def _json_default(v: Any) -> Any:
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, Path):
        return str(v)
    raise TypeError(f"not JSON serializable: {type(v).__name__}")
