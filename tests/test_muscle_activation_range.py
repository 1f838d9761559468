"""MuscleActivationRange on hand-made activations whose penalty is known."""
from __future__ import annotations

import numpy as np
import pytest

from stsbio.measures import MuscleActivationRange, make_measure

from test_measures import make_rec, model  # noqa: F401  (the planar model fixture)


def test_penalty_sums_the_named_muscles_and_reads_only_its_window(model):  # noqa: F811
    t = np.linspace(0, 2, 201)
    a = np.full((t.size, model.n_muscles), 0.05)
    names = list(model.muscle_names)
    a[:, names.index("HAM_r")] = 0.5
    a[:, names.index("HAM_l")] = 0.3
    a[t >= 1.0, names.index("VAS_r")] = 0.9              # not named: never counted
    rec = make_rec(model, t, activation=a)
    m = MuscleActivationRange(muscles=["HAM_r", "HAM_l"], max=0.1)
    assert m.name == "HAM_r+HAM_l_activation"
    assert m.value(rec) == pytest.approx(0.4 ** 2 + 0.2 ** 2)
    a[t > 1.0, names.index("HAM_r")] = 0.1                # quiet from 1 s: half the time
    rec = make_rec(model, t, activation=a)
    assert m.value(rec) == pytest.approx(0.5 * 0.4 ** 2 + 0.2 ** 2, rel=0.02)
    late = MuscleActivationRange(muscles=["HAM_r"], max=0.1, start_time=1.2)
    assert late.value(rec) == pytest.approx(0.0)
    peak = MuscleActivationRange(muscles=["HAM_r"], max=0.1, aggregate="max")
    assert peak.value(rec) == pytest.approx(0.4 ** 2)
    active = MuscleActivationRange(muscles=["VAS_r"], min=0.5, abs_penalty=1.0,
                                   squared_penalty=0.0, stop_time=0.99)
    assert active.value(rec) == pytest.approx(0.45)


def test_bad_settings_and_unknown_muscles_are_errors(model):  # noqa: F811
    rec = make_rec(model, np.linspace(0, 1, 11))
    with pytest.raises(ValueError, match="no muscle.*'HAMS_r'"):
        MuscleActivationRange(name="quiet", muscles=["HAMS_r"], max=0.1).value(rec)
    with pytest.raises(ValueError, match="needs a list of muscles"):
        MuscleActivationRange(max=0.1)
    with pytest.raises(ValueError, match="min 0.5 is above max 0.1"):
        MuscleActivationRange(muscles=["HAM_r"], min=0.5, max=0.1)
    with pytest.raises(ValueError, match="aggregate"):
        MuscleActivationRange(muscles=["HAM_r"], aggregate="median")
    m = make_measure({"type": "MuscleActivationRange", "muscles": ["HAM_r"], "max": 0.2,
                      "weight": 3.0})
    assert isinstance(m, MuscleActivationRange) and m.muscles == ("HAM_r",)
