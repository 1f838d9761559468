"""A run's search mean as a start file: the restart point of a search whose best is stale.

    python tools/mean_par.py RUN_FOLDER START.par OUT.par

Writes START.par (every parameter the run read, searched or not) with the searched
parameters' value and mean replaced by the CMA-ES distribution's mean in RUN_FOLDER's
latest checkpoint (``checkpoint.pkl``); the std column is START's.  A run that lowers the
seat until a candidate finishes on its target (``[seat_lowering]``) keeps as its best the
lowest fitness it saw, on whichever seat (usually a higher one), so once it sits on its
target with its sigma collapsed, the mean is what its population stands around.  The optimizer that reads
OUT.par reflects it into the parameters' bounds, as it does any start.

The 3-D study's starts made this way:

* ``init/AC_low_feet4_run1_mean.par`` (AC_low_feet5's start): results/AC_low_feet4 at
  generation 212, START ``init/AC_low_feet3_run1_best.par``;
* ``init/AC_low_feet5_run1_mean.par`` (AC_low_feet6's start): results/AC_low_feet5 at
  generation 187, START ``init/AC_low_feet4_run1_mean.par``.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from stsbio.control import ParameterSet
from stsbio.optimize.checkpoint import load_checkpoint


def run_mean(folder: Path) -> tuple[list[str], np.ndarray, int]:
    """The searched names, the distribution mean and the generations done."""
    ck = load_checkpoint(folder)
    if ck is None:
        raise SystemExit(f"{folder}: no checkpoint.pkl (not a run folder, or no generation done)")
    es = ck["cmaes"]["es"]
    mean = np.asarray(es.result.xfavorite, dtype=float)
    return list(ck["meta"]["names"]), mean, int(es.countiter)


def with_mean(start: ParameterSet, names: list[str], mean: np.ndarray,
              where: Path) -> ParameterSet:
    """``start`` with the searched ``names``' value and mean set to ``mean``."""
    missing = [n for n in names if n not in start]
    if missing:
        raise SystemExit(f"{where}: {len(missing)} searched parameters not in the start file, "
                         f"e.g. {missing[:3]}")
    out = start.copy()
    idx = [out.index(n) for n in names]
    out.value[idx] = mean
    out.mean[idx] = mean
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("start", type=Path)
    ap.add_argument("out", type=Path)
    a = ap.parse_args(argv)
    names, mean, generations = run_mean(a.run)
    with_mean(ParameterSet.read_par(a.start), names, mean, a.run).write_par(a.out)
    print(f"{a.out}: the search mean after {generations} generations")


if __name__ == "__main__":
    main()
