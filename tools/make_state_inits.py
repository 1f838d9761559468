"""Initial guesses for the 3-D AC rise's standing-balance curriculum (studies/sts3d/curriculum).

    python tools/make_state_inits.py stand RISE.par OUT.par
        OUT: RISE's P2 (rise and stand) values renamed P3, the start of AC_stand.toml.
    python tools/make_state_inits.py three RISE.par STAND.par OUT.par [--p2-duration 0.7]
        OUT: RISE's P1, P2 and P1.duration, STAND's P3, and P2.duration: a three-state
        controller (lean, rise, stand) for AC_normal with states P1, P2, P3.
"""
from __future__ import annotations

import argparse

from stsbio.control import ParameterSet


def _subset(par: ParameterSet, keep) -> tuple[list, list, list, list]:
    rows = [(n, par.value[i], par.mean[i], par.std[i]) for i, n in enumerate(par.names)
            if keep(n)]
    return [list(c) for c in zip(*rows)] if rows else ([], [], [], [])


def _write(path, names, best, mean, std) -> None:
    import numpy as np
    n = len(names)
    ParameterSet(names, mean, std, np.full(n, -np.inf), np.full(n, np.inf), best).write_par(path)
    print(f"{path}: {n} parameters")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("stand")
    s.add_argument("rise")
    s.add_argument("out")
    t = sub.add_parser("three")
    t.add_argument("rise")
    t.add_argument("stand")
    t.add_argument("out")
    t.add_argument("--p2-duration", type=float, default=0.7)
    a = ap.parse_args()
    rise = ParameterSet.read_par(a.rise)
    if a.cmd == "stand":
        n, b, m, sd = _subset(rise, lambda x: x.startswith("P2.") and x != "P2.duration")
        _write(a.out, ["P3." + x[3:] for x in n], b, m, sd)
        return
    stand = ParameterSet.read_par(a.stand)
    n, b, m, sd = _subset(rise, lambda x: x.startswith(("P1.", "P2.")) and x != "P2.duration")
    n2, b2, m2, sd2 = _subset(stand, lambda x: x.startswith("P3."))
    d = a.p2_duration
    _write(a.out, n + n2 + ["P2.duration"], b + b2 + [d], m + m2 + [d], sd + sd2 + [0.05])


if __name__ == "__main__":
    main()
