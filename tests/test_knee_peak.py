"""The knee load at its peak (stsbio.study.knee_peak), on the shipped TP_unloaded solution:
the peak is the report's, it comes at seat-off, and the muscles' knee moment agrees with
one computed from path lengths alone (moment arm = -dL/dq by central differences)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from stsbio.paths import path_lengths
from stsbio.study import load_study
from stsbio.study.analysis import analyze
from stsbio.study.knee_peak import (knee_peak, knee_peak_frame, knee_peak_html,
                                    measure_knee_peaks)
from stsbio.study.replay import find_solution, replay


@pytest.fixture(scope="module")
def tp_unloaded():
    study = load_study("sts3d")
    c = next(c for c in study.conditions if c.key == "TP_unloaded")
    return analyze(replay(c, find_solution(c.solution)))


def test_peak_is_the_reports_and_comes_at_seat_off(tp_unloaded):
    a = tp_unloaded
    kp = knee_peak(a.replay, a.events.start)
    assert kp.load_bw == pytest.approx(a.metrics["peak_knee_load_bw"], rel=1e-12)
    assert 0.0 <= kp.time_s - a.metrics["seat_off_s"] <= 0.1
    assert 70 <= kp.knee_flexion_deg <= 100          # still deeply flexed: just off the seat
    assert kp.extensor_moment_Nm > 0 > kp.flexor_moment_Nm
    assert kp.net_moment_Nm == pytest.approx(kp.extensor_moment_Nm + kp.flexor_moment_Nm)
    assert kp.net_moment_Nm_per_kg == pytest.approx(
        kp.net_moment_Nm / a.replay.evaluation.record.body_mass)
    # the flexors pull against the vasti: they carry more than the net moment needs
    assert 0 < kp.vasti_alone_bw < kp.vasti_force_bw
    # their pull: no muscle's moment arm exceeds 10 cm, so it is at least the moment's / 0.1 m
    bw = a.replay.evaluation.record.body_weight
    assert kp.flexor_force_bw * bw * 0.1 >= -kp.flexor_moment_Nm > 0
    # a window after the peak finds a later, lower one
    later = knee_peak(a.replay, kp.time_s + 0.3)
    assert later.time_s >= kp.time_s + 0.3 and later.load_bw < kp.load_bw


def test_muscle_knee_moment_matches_path_length_differences(tp_unloaded):
    """Σ F·(−∂L/∂q) at the peak's pose, with ∂L/∂q by central differences of the path
    lengths: an independent check of the moment arms, their sign (extension positive, as
    the MCFB1 knee is negative in flexion) and of the coordinate and sample used."""
    a = tp_unloaded
    rp, rec = a.replay, a.replay.evaluation.record
    kp = knee_peak(rp, a.events.start)
    model = rp.model
    i = int(np.searchsorted(rec.t, kp.time_s - 1e-12))
    knee = model.coordinate(f"knee_angle_{kp.side}")
    h = 1e-5
    lengths = []
    for d in (h, -h):
        st = model.make_state()
        q = rec.q[i].copy()
        q[knee] += d
        st.q = q
        lengths.append(path_lengths(model, st))
    arms = -(lengths[0] - lengths[1]) / (2 * h)
    assert float(arms @ rec.force[i]) == pytest.approx(kp.net_moment_Nm, rel=1e-4)
    assert -math.degrees(rec.q[i, knee]) == pytest.approx(kp.knee_flexion_deg)


def test_table_and_csv_name_every_solution(tp_unloaded):
    kp = knee_peak(tp_unloaded.replay, tp_unloaded.events.start)
    frame = knee_peak_frame({"TP_unloaded": kp, "twin": kp})
    assert list(frame["solution"]) == ["TP_unloaded", "twin"]
    assert frame.loc[0, "load_bw"] == kp.load_bw
    page = knee_peak_html({"TP_unloaded": kp}, {"TP_unloaded": 1.131})
    assert f"{kp.load_bw:.2f}" in page and "seat-off 1.131" in page


def test_a_solution_that_cannot_be_measured_is_listed_with_the_reason(tp_unloaded, monkeypatch):
    """A solution whose peak cannot be measured (here a model without the knee joint asked
    for) is named in the table with the reason and left out of the CSV; the report goes on."""
    import stsbio.study.knee_peak as kp_module
    rp = tp_unloaded.replay
    with pytest.raises(ValueError, match="no joint knee_x"):
        kp_module.knee_centre(rp.model, rp.model.make_state(), "x")

    def no_knee(rp, start_time=0.0):
        return kp_module.knee_centre(rp.model, rp.model.make_state(), "x")
    monkeypatch.setattr(kp_module, "knee_peak", no_knee)
    peaks = measure_knee_peaks({"TP_unloaded": tp_unloaded})
    assert peaks == {"TP_unloaded": "ValueError: the model has no joint knee_x"}
    assert "not measured: ValueError: the model has no joint knee_x" in knee_peak_html(peaks, {})
    assert knee_peak_frame(peaks).empty


def test_ground_reaction_moment_about_the_knee_balances_the_muscles(tp_unloaded):
    """The foot and shank are light: the moment of that foot's ground reaction force about
    the knee (at its centre of pressure, on the floor) is about the muscles' knee moment
    (within 15 %: the segments' weight and inertia, the ligament-like coordinate limit
    forces).  Checks the knee centre, the centre of pressure and the moment's sign together."""
    from stsbio.study.knee_peak import knee_centre
    a = tp_unloaded
    rp, rec = a.replay, a.replay.evaluation.record
    kp = knee_peak(rp, a.events.start)
    i = int(np.searchsorted(rec.t, kp.time_s - 1e-12))
    st = rp.model.make_state()
    st.q = rec.q[i]
    knee = knee_centre(rp.model, st, kp.side)
    f = sum(v[i] for n, v in rec.contact_detail.items() if n.startswith(f"ground_{kp.side}."))
    floor = 0.0
    grf_moment = kp.knee_ahead_of_cop_m * f[1] - (knee[1] - floor) * f[0]
    assert 0.05 < kp.knee_ahead_of_cop_m < 0.3
    assert grf_moment == pytest.approx(kp.net_moment_Nm, rel=0.15)


def test_figure_plots_every_measured_solution(tp_unloaded, tmp_path):
    from stsbio.study.figures import knee_peak_figure
    kp = knee_peak(tp_unloaded.replay, tp_unloaded.events.start)
    later = knee_peak(tp_unloaded.replay, kp.time_s + 0.3)
    fig = knee_peak_figure({"TP_unloaded": kp, "TP_normal": later, "AC_low": later,
                            "AS_normal": "ValueError: not measured"}, tmp_path / "k.png")
    assert (tmp_path / "k.png").read_bytes()[:4] == b"\x89PNG"
    left = fig.axes[0]
    points = [ln for ln in left.lines if ln.get_linestyle() == "None" and len(ln.get_xdata())]
    assert sorted(float(ln.get_ydata()[0]) for ln in points) == sorted(
        [kp.load_bw, later.load_bw, later.load_bw])
    assert any("r = " in t.get_text() for t in left.get_legend().get_texts())
