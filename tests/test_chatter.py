"""Reflex chatter (stsbio.study.chatter) on activations whose oscillation is known."""
from __future__ import annotations

import numpy as np
import pytest

from stsbio.study.chatter import activation_chatter


def test_chatter_is_the_fast_part_its_rms_and_frequency():
    t = np.arange(0.0, 3.0, 0.0005)
    rise = 0.2 + 0.5 * np.clip(t - 1.0, 0, 1)                  # the rise's own ramp
    acts = np.column_stack([rise,
                            rise + 0.1 * np.sin(2 * np.pi * 25 * t),
                            0.4 + 0.3 * np.sin(2 * np.pi * 13 * t) * (t < 1.2)])
    out = activation_chatter(t, acts, ["VAS_r", "HAM_r", "TA_r"], 0.5, 2.5)
    by = {c.muscle: c for c in out}
    assert [c.muscle for c in out] == ["TA_r", "HAM_r", "VAS_r"]   # most chatter first
    assert by["HAM_r"].rms == pytest.approx(0.1 / np.sqrt(2), rel=0.02)
    assert by["HAM_r"].frequency_hz == pytest.approx(25, abs=0.5)
    # TA rings for 0.7 of the 2 s window: RMS sqrt(0.35) of a whole window's
    assert by["TA_r"].rms == pytest.approx(0.3 / np.sqrt(2) * np.sqrt(0.35), rel=0.05)
    assert by["TA_r"].frequency_hz == pytest.approx(13, abs=0.6)
    assert by["VAS_r"].rms < 0.01                    # a ramp at 1 s is not chatter
    assert by["VAS_r"].mean == pytest.approx(np.mean(rise[(t >= 0.5) & (t <= 2.5)]), rel=1e-3)
    with pytest.raises(ValueError, match="samples in"):
        activation_chatter(t, acts, ["a", "b", "c"], 1.0, 1.002)


def test_the_report_says_when_chatter_cannot_be_measured():
    from types import SimpleNamespace as NS

    from stsbio.study.report import _chatter
    t = np.arange(0.0, 1.0, 0.001)
    rec = NS(t=t, activation=np.full((t.size, 2), 0.2))
    a = NS(replay=NS(evaluation=NS(record=rec), model=NS(muscle_names=("A", "B"))),
           events=NS(start=0.5, end=0.503))
    assert _chatter(a).startswith("not measured: chatter: 4 samples in 0.500-0.503 s")
    a.events.end = 0.9
    assert [c.muscle for c in _chatter(a)] == ["A", "B"]
