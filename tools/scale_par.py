"""Scale some parameters of a .par by hand: the hand-tuned warm starts of the 3-D study.

    python tools/scale_par.py IN.par OUT.par 'REGEX=FACTOR' ['REGEX=FACTOR' ...]

Each matching parameter's best value and mean are multiplied by FACTOR (std kept); a name
matching several patterns is scaled by each.  The thesis tuned its initial VAS gains by
hand too (3.4); the study's starts made this way:

* ``init/TP_unloaded_vas_half.par``: ``TP_unloaded_run1_best.par``,
  ``'^P2\\.VAS\\.(C0|KL|KV|KF)$=0.5'``
* ``init/AP_unloaded_vas065.par``: ``AP_unloaded_run1_best.par``,
  ``'^P2\\.VAS\\.(C0|KL|KV|KF)$=0.65'``
* ``init/AP_unloaded_stand_best_rf05.par``: ``AP_unloaded_stand_best.par``,
  ``'^P2\\.RF[.-]=0.5'`` (every rise-state RF parameter, its pelvis-tilt target included)

(tests/test_scale_par.py writes each again and compares.)

A pattern that matches nothing is an error (a typo would silently write IN again).
"""
from __future__ import annotations

import argparse
import re

from stsbio.control import ParameterSet
from stsbio.control.search_space import SearchSpaceError
from stsbio.control.search_space import scale as scale_parameters


def scale(par: ParameterSet, specs: list[tuple[str, float]]) -> tuple[ParameterSet, int]:
    """(``par`` scaled as a scenario's ``[search] scale`` does, how many parameters changed)."""
    out = par
    for pattern, factor in specs:       # one at a time: a pattern may repeat
        try:
            out = scale_parameters(out, {pattern: factor})
        except SearchSpaceError as err:
            raise SystemExit(str(err)) from None
    return out, sum(1 for n in par.names if any(re.search(p, n) for p, _ in specs))


def spec(text: str) -> tuple[str, float]:
    pattern, sep, factor = text.rpartition("=")
    try:
        if not sep or not pattern:
            raise ValueError
        return pattern, float(factor)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected REGEX=FACTOR, got {text!r}") from None


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("inp", metavar="IN.par")
    ap.add_argument("out", metavar="OUT.par")
    ap.add_argument("specs", type=spec, nargs="+", metavar="REGEX=FACTOR")
    a = ap.parse_args(argv)
    par, n = scale(ParameterSet.read_par(a.inp), a.specs)
    par.write_par(a.out)
    print(f"{a.out}: {n} parameters scaled")


if __name__ == "__main__":
    main()
