"""ActivationChatter on hand-made activations whose ringing is known."""
from __future__ import annotations

import numpy as np
import pytest

from stsbio.measures import ActivationChatter, make_measure

from test_measures import make_rec, model  # noqa: F401  (the planar model fixture)


def _rings(model, t):  # noqa: F811
    a = np.full((t.size, model.n_muscles), 0.05)
    names = list(model.muscle_names)
    a[:, names.index("TA_r")] = 0.3 + 0.2 * np.sin(2 * np.pi * 13 * t)   # mean square 0.02
    a[:, names.index("VAS_r")] = 0.2 + 0.3 * t                            # a slow rise: none
    return a, names


def test_charges_the_ringing_not_the_motion(model):  # noqa: F811
    t = np.arange(0, 2, 0.0005)
    a, names = _rings(model, t)
    rec = make_rec(model, t, activation=a)
    ta = ActivationChatter(muscles=["TA_r"], start_time=0.5, stop_time=1.5)
    assert ta.name == "TA_r_chatter"
    assert ta.value(rec) == pytest.approx(0.02, rel=0.03)
    assert ActivationChatter(muscles=["VAS_r"], start_time=0.5, stop_time=1.5).value(rec) < 1e-6
    both = ActivationChatter(muscles=["TA_r", "VAS_r"], start_time=0.5, stop_time=1.5)
    assert both.value(rec) == pytest.approx(0.01, rel=0.03)          # the mean over the two
    every = ActivationChatter(start_time=0.5, stop_time=1.5)
    assert every.name == "chatter"
    assert every.value(rec) == pytest.approx(0.02 / model.n_muscles, rel=0.03)
    a[t >= 1.0, names.index("TA_r")] = 0.3                            # quiet from 1 s
    assert ta.value(make_rec(model, t, activation=a)) == pytest.approx(0.01, rel=0.05)


def test_bad_settings_and_unknown_muscles_are_errors(model):  # noqa: F811
    rec = make_rec(model, np.linspace(0, 1, 101))
    with pytest.raises(ValueError, match="no muscle.*'TAS_r'"):
        ActivationChatter(muscles=["TAS_r"]).value(rec)
    with pytest.raises(ValueError, match="cutoff_hz must be positive"):
        ActivationChatter(cutoff_hz=0)
    with pytest.raises(ValueError, match="within 0-50 Hz"):
        ActivationChatter(cutoff_hz=60).value(rec)                    # 100 Hz sampling
    m = make_measure({"type": "ActivationChatter", "muscles": ["TA_r"], "weight": 1000})
    assert isinstance(m, ActivationChatter) and m.muscles == ("TA_r",) and m.weight == 1000
