"""Table 3's energy split by muscle group (stsbio.study.energy_split)."""
from __future__ import annotations

import numpy as np
import pytest

from stsbio.measures import Wang2012
from stsbio.study.energy_split import energy_split

from test_measures import make_rec, model  # noqa: F401  (the planar model fixture)


def test_groups_sum_to_the_wang2012_energy_and_follow_the_names(model):  # noqa: F811
    t = np.linspace(0, 2, 401)
    names = list(model.muscle_names)
    a = np.full((t.size, model.n_muscles), 0.02)
    for m in ("VAS_r", "VAS_l"):
        a[:, names.index(m)] = 0.6
    a[:, names.index("HAM_r")] = 0.3
    rec = make_rec(model, t, activation=a, excitation=a)
    sp = energy_split(rec, 0.5, 1.5)
    assert sp.duration_s == pytest.approx(1.0)
    table3 = Wang2012(start_time=0.5, stop_time=1.5, work_force="active")
    assert sp.total_J == pytest.approx(table3.breakdown(rec)["total"], rel=1e-12)
    per, basal = table3.per_muscle(rec)
    assert sp.energy_J["basal"] == pytest.approx(basal) and basal > 0
    ext = sum(per[names.index(m)] for m in ("VAS_r", "VAS_l", "GMAX_r", "GMAX_l"))
    co = sum(per[names.index(m)] for m in names if m.split("_")[0] in ("HAM", "RF", "TA"))
    assert sp.energy_J["extensors"] == pytest.approx(ext)
    assert sp.energy_J["co-contracting"] == pytest.approx(co)
    assert sp.energy_J["arms"] == 0.0                      # the planar model has none
    assert sp.energy_J["other"] == pytest.approx(per.sum() - ext - co)   # BFSH, SOL, ...
    assert sp.rate_W("co-contracting") == pytest.approx(co / 1.0)
