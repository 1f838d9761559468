"""Write the planar study's initial guess from the H1120 sit-to-walk study's SCONE .par.

    python tools/make_h1120_init.py ../shared/models/scone_h1120_sit_to_walk/data/init_files/NormalSeat.par \
        studies/planar/init/H1120_sts_init.par

Takes the optimized controller values of van der Kruk & Geijtenbeek (2024) (states RF1, RF2
and ``transition1``), renames them to stsbio's names (:mod:`stsbio.control.scone_par`) and,
for the symmetric controller of the planar study, averages each left/right pair.  The std
column is the study's (tiny, converged) std; the scenario does not use it
(``use_init_std = false``).
"""
from __future__ import annotations

import sys
import re
from collections import defaultdict

import numpy as np

from stsbio.control import ParameterSet
from stsbio.control.scone_par import rename_scone_parameters


def symmetric(par: ParameterSet) -> ParameterSet:
    groups: dict[str, list[int]] = defaultdict(list)
    for i, n in enumerate(par.names):
        groups[re.sub(r"_[rl](?=[.-])", "", n)].append(i)
    names = list(groups)
    pick = lambda a: [float(np.mean(a[groups[n]])) for n in names]  # noqa: E731
    return ParameterSet(names, pick(par.mean), pick(par.std), np.full(len(names), -np.inf),
                        np.full(len(names), np.inf), pick(par.value))


def main(src: str, dst: str) -> None:
    par = symmetric(rename_scone_parameters(ParameterSet.read_par(src)))
    par.write_par(dst)
    print(f"{dst}: {len(par)} parameters")


if __name__ == "__main__":
    main(*sys.argv[1:3])
