"""stsbio.timenorm: rise events, 0-100 % time normalization, across-trial stats."""
from __future__ import annotations


import numpy as np
import pandas as pd
import pytest

from stsbio.io import read_storage, read_trc
from stsbio.timenorm import (RiseEvents, detect_rises, detect_rises_in_table,
                             normalize_rises, percent_grid, summarize, time_normalize)


@pytest.fixture(scope="module")
def sts1(shared_data_dir):
    return read_storage(shared_data_dir / "opencap_sts1_armswing" / "STS1_coordinates_recovered.mot")


def check_plausible(rises):
    for a, b in zip(rises, rises[1:]):
        assert a.end < b.start
    for r in rises:
        assert r.start < r.seat_off < r.end
        assert 0.4 < r.duration < 1.2
        assert 5.0 < r.seat_off_percent < 60.0


@pytest.mark.parametrize("lean", ["hip_flexion_r", None])
def test_sts1_coordinates_has_five_rises(sts1, lean):
    rises = detect_rises_in_table(sts1, lean_angle=lean)
    assert len(rises) == 5
    check_plausible(rises)
    assert all(r.seat_off_source == "pelvis_lift" for r in rises)
    height = sts1["pelvis_ty"]
    for r in rises:  # seated at the start, standing at the end
        assert height.loc[r.start:r.end].iloc[0] < 0.75 and height.loc[:r.end].iloc[-1] > 1.1
    if lean:  # the trial begins mid-lean (SOURCE.txt): rise 1 starts at frame 0
        assert rises[0].start == 0.0
        assert rises[1].start < detect_rises_in_table(sts1, lean_angle=None)[1].start


def test_sts1_markers_pelvis_height_in_mm_agrees(shared_data_dir, sts1):
    markers = read_trc(shared_data_dir / "opencap_sts1_armswing" / "sample_markers.trc")
    pelvis = np.mean([markers.marker(n)[:, 1] for n in ("r.ASIS", "L.ASIS", "r.PSIS", "L.PSIS")], axis=0)
    from_markers = detect_rises(markers.time, pelvis)
    from_coords = detect_rises_in_table(sts1, lean_angle=None)
    assert len(from_markers) == 5
    for m, c in zip(from_markers, from_coords):
        assert abs(m.end - c.end) < 0.06 and abs(m.seat_off - c.seat_off) < 0.06


def test_sts1_normalized_mean_and_range(sts1):
    rises = detect_rises_in_table(sts1)
    reps = normalize_rises(sts1, rises, columns=["knee_angle_r", "hip_flexion_r", "pelvis_ty"])
    assert len(reps) == 5 and all(r.shape == (101, 3) for r in reps)
    assert reps[0].index.name == "percent" and reps[0].index[-1] == 100.0
    assert reps[2].attrs["seat_off_percent"] == pytest.approx(rises[2].seat_off_percent)
    s = summarize(reps)
    assert s.n_trials == 5
    assert (s.minimum <= s.mean + 1e-12).all().all() and (s.mean <= s.maximum + 1e-12).all().all()
    assert (s.std >= 0).all().all()
    assert 80 < s.mean["knee_angle_r"].iloc[0] < 100 and s.mean["knee_angle_r"].iloc[-1] < 20
    assert s.mean["pelvis_ty"].is_monotonic_increasing or s.mean["pelvis_ty"].diff().min() > -0.01


def synthetic_rise(t_lean=0.8, t_seat_off=1.3, t_mid=1.6):
    t = np.arange(0.0, 3.0, 0.002)
    height = 0.50 + 0.45 / (1.0 + np.exp(-(t - t_mid) / 0.08))
    lean = np.where(t < t_lean, 0.0, 40.0 * np.sin(np.clip((t - t_lean) / 0.9, 0, 1) * np.pi) ** 2)
    force = np.where(t < t_seat_off, 450.0, 0.0)
    return t, height, lean, force


def test_synthetic_rise_events_from_seat_force_and_lean():
    t, height, lean, force = synthetic_rise()
    (rise,) = detect_rises(t, height, lean_angle=lean, seat_force=force)
    assert rise.seat_off_source == "seat_force"
    assert rise.seat_off == pytest.approx(1.3, abs=0.003)
    assert rise.start == pytest.approx(0.8, abs=0.05)
    assert 1.8 < rise.end < 2.2
    (plain,) = detect_rises(t, height)
    assert plain.seat_off_source == "pelvis_lift" and 1.2 < plain.seat_off < 1.5
    assert plain.start > rise.start
    (never,) = detect_rises(t, height, seat_force=np.full_like(t, 300.0))
    assert never.seat_off_source == "pelvis_lift"    # the chair never unloads: fall back


def test_a_pause_on_the_way_up_is_not_the_end_of_the_rise():
    """A two-phase rise (as TP_low's and AP_normal's: up to 80 % of the height, a stop, then
    on to standing) ends when the pelvis stands, not at the stop; with ``stand_fraction``
    0 the rule is the velocity's alone and ends at the stop."""
    t = np.arange(0.0, 3.0, 0.002)
    step = lambda mid, w: 1.0 / (1.0 + np.exp(-(t - mid) / w))   # noqa: E731
    height = 0.50 + 0.36 * step(1.3, 0.04) + 0.09 * step(1.75, 0.05)   # 80 %, then 100 %
    (rise,) = detect_rises(t, height)
    assert 1.8 < rise.end < 2.1
    stands = height[np.searchsorted(t, rise.end)]
    assert stands > 0.50 + 0.9 * 0.45
    (velocity_only,) = detect_rises(t, height, stand_fraction=0.0)
    assert 1.4 < velocity_only.end < 1.6
    assert height[np.searchsorted(t, velocity_only.end)] < 0.50 + 0.85 * 0.45
    # a rise without a stop ends where the velocity's rule ends it
    smooth = synthetic_rise()[1]
    assert detect_rises(t, smooth)[0].end == detect_rises(t, smooth, stand_fraction=0.0)[0].end
    with pytest.raises(ValueError, match="stand_fraction 1.5"):
        detect_rises(t, height, stand_fraction=1.5)


def test_rises_need_a_preceding_seated_phase():
    t, height, _, _ = synthetic_rise()
    standing_first = np.r_[np.full(300, height[-1]), np.linspace(height[-1], height[0], 200), height]
    tt = np.arange(standing_first.size) * 0.002
    assert len(detect_rises(tt, standing_first)) == 1
    assert detect_rises(t, np.full_like(t, 0.9)) == []
    with pytest.raises(ValueError, match="expected 1500"):
        detect_rises(t, height[:-1])
    with pytest.raises(ValueError, match="NaN"):
        detect_rises(t, np.where(t > 1, np.nan, height))


def test_time_normalize_exact_for_linear_signals():
    t = np.linspace(0.0, 2.0, 201)
    y = np.column_stack([3.0 * t + 1.0, -t])
    out = time_normalize(t, y, 0.5, 1.5)
    assert out.shape == (101, 2)
    np.testing.assert_allclose(out[:, 0], 3.0 * np.linspace(0.5, 1.5, 101) + 1.0)
    np.testing.assert_allclose(time_normalize(t, y[:, 1], 0.5, 1.5, n_points=11), -np.linspace(0.5, 1.5, 11))
    np.testing.assert_allclose(percent_grid(), np.arange(101.0))
    with pytest.raises(ValueError, match="outside the data"):
        time_normalize(t, y, 0.5, 2.5)
    with pytest.raises(ValueError, match="must come after"):
        time_normalize(t, y, 1.0, 1.0)


def test_summarize_rejects_mismatched_trials():
    a = pd.DataFrame({"x": np.arange(101.0)}, index=pd.Index(percent_grid(), name="percent"))
    b = a.rename(columns={"x": "y"})
    with pytest.raises(ValueError, match="different percent grid or columns"):
        summarize([a, b])
    one = summarize([a])
    assert (one.std == 0).all().all() and one.mean.equals(a)
    assert RiseEvents(1.0, 1.5, 3.0, "seat_force").seat_off_percent == pytest.approx(25.0)
