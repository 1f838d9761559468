"""Objective measures on hand-made inputs whose values are known."""
from __future__ import annotations

import math

import numpy as np
import pytest

from stsbio.measures import (CubedMuscleActivation, DofRange, GroundReactionForce, JointLoad,
                             MeasureInput, MotorTorque, PelvisHeight, RangePenalty, Survival,
                             make_measure)


@pytest.fixture(scope="module")
def model():
    from stsbio.compile import compile_model
    from stsbio.models import resolve_model_path
    from stsbio.osim import read_osim
    return compile_model(read_osim(str(resolve_model_path("H1120_planar"))))


def make_rec(model, t, q=None, status="completed", duration=None, **arrays):
    k, m = t.size, model.n_muscles
    n = model.n_coordinates
    z = np.zeros((k, m))
    base = dict(excitation=z, activation=z, fiber_length=z + 0.1, force=z,
                motor_torque=np.zeros((k, 2)), contact={})
    base.update(arrays)
    return MeasureInput(model=model, t=t, q=np.zeros((k, n)) if q is None else q,
                        u=np.zeros((k, n)), duration=t[-1] if duration is None else duration,
                        status=status, **base)


def pelvis_com_height(model, ty):
    """Pelvis mass-centre height when every coordinate but pelvis_ty is 0."""
    mc = model.spec.body("pelvis").mass_center
    return ty + mc[1]


def test_range_penalty_abs_and_squared():
    p = RangePenalty(-1.0, 2.0, abs_penalty=3.0, squared_penalty=0.5)
    assert np.allclose(p(np.array([-3.0, 0.0, 2.0, 4.0])), [3 * 2 + 0.5 * 4, 0, 0, 6 + 2])


def test_pelvis_height_zero_when_standing_and_shortfall_when_not(model):
    t = np.linspace(0, 3, 301)
    q = np.zeros((t.size, model.n_coordinates))
    ity = model.coordinate("pelvis_ty")
    offset = pelvis_com_height(model, 0.0)
    q[:, ity] = 0.95 - offset                      # pelvis COM at 0.95 m
    assert PelvisHeight().value(make_rec(model, t, q)) == pytest.approx(0.0)
    q[:, ity] = 0.80 - offset                      # 8 cm short the whole time
    rec = make_rec(model, t, q)
    assert np.allclose(rec.pelvis_height, 0.80)
    assert PelvisHeight(min_height=0.88).value(rec) == pytest.approx(0.08, rel=1e-9)
    # standing only from 2.25 s on: short 8 cm for half of [1.5, 3]
    q[t >= 2.25, ity] = 0.95 - offset
    assert PelvisHeight().value(make_rec(model, t, q)) == pytest.approx(0.04, abs=1e-3)


def test_pelvis_height_max_counts_a_brief_dip_in_full(model):
    t = np.linspace(0, 3, 301)
    q = np.zeros((t.size, model.n_coordinates))
    ity = model.coordinate("pelvis_ty")
    q[:, ity] = 0.92 - pelvis_com_height(model, 0.0)
    q[(t >= 2.0) & (t <= 2.05), ity] = 0.85 - pelvis_com_height(model, 0.0)   # a 5 cm dip
    rec = make_rec(model, t, q)
    mean = PelvisHeight(min_height=0.90).value(rec)
    assert 0 < mean < 0.005                       # the average hides it
    assert PelvisHeight(min_height=0.90, aggregate="max").value(rec) == pytest.approx(0.05)
    # a fall costs the whole height, even one that ended with the pelvis high (a forward
    # fall at 1.5 s) or before 1.5 s
    for end in (2.0, 1.5, 1.0):
        up = q.copy()
        up[:, ity] = 0.95 - pelvis_com_height(model, 0.0)
        fell = make_rec(model, t[t <= end], up[t <= end], status="terminated", duration=3.0)
        assert PelvisHeight(min_height=0.90, aggregate="max").value(fell) == pytest.approx(0.90)
    with pytest.raises(ValueError, match="aggregate"):
        PelvisHeight(aggregate="sum")


def test_pelvis_height_counts_time_not_reached_with_the_last_height(model):
    t = np.linspace(0, 2.0, 201)                   # stopped at 2 s of a 3 s run
    q = np.zeros((t.size, model.n_coordinates))
    q[:, model.coordinate("pelvis_ty")] = 0.78 - pelvis_com_height(model, 0.0)
    rec = make_rec(model, t, q, status="terminated", duration=3.0)
    assert PelvisHeight().value(rec) == pytest.approx(0.10, rel=1e-6)
    assert Survival().value(rec) == pytest.approx(1.0 / 3.0)
    assert Survival().value(make_rec(model, np.linspace(0, 3, 31))) == 0.0


def test_pelvis_height_after_a_blowup_counts_the_missing_time_as_down(model):
    """A run-away state's last heights mean nothing: a blow-up that threw the pelvis up at
    1.2 s must not cost less than staying seated."""
    t = np.linspace(0, 1.2, 121)
    q = np.zeros((t.size, model.n_coordinates))
    q[:, model.coordinate("pelvis_ty")] = 3.0 - pelvis_com_height(model, 0.0)   # thrown up
    for status in ("blowup", "nan"):
        rec = make_rec(model, t, q, status=status, duration=3.0)
        assert PelvisHeight(min_height=0.9).value(rec) == pytest.approx(0.9)
    # the same heights of a run the fall rule stopped keep the last shortfall (none here)
    assert PelvisHeight(min_height=0.9).value(
        make_rec(model, t, q, status="terminated", duration=3.0)) == 0.0


def test_dof_range_in_degrees_and_time_window(model):
    t = np.linspace(0, 2, 201)
    q = np.zeros((t.size, model.n_coordinates))
    q[:, model.coordinate("lumbar_extension")] = np.radians(40.0)   # 10 deg above 30
    m = DofRange(dof="lumbar_extension", min_deg=-50, max_deg=30, weight=0.1)
    assert m.value(make_rec(model, t, q)) == pytest.approx(100.0)
    assert m.score(100.0) == pytest.approx(10.0)
    q[t < 1.0, model.coordinate("lumbar_extension")] = 0.0
    late = DofRange(dof="lumbar_extension", max_deg=30, start_time=1.0)
    assert late.value(make_rec(model, t, q)) == pytest.approx(100.0)
    with pytest.raises(ValueError, match="no coordinate"):
        DofRange(dof="elbow").value(make_rec(model, t, q))


def test_dof_range_max_counts_a_brief_excursion_in_full(model):
    """aggregate max: a 0.1 s excursion 6 deg out costs 36 (as an AC elbow leaving its range), which the time-average hides."""
    t = np.linspace(0, 2, 201)
    q = np.zeros((t.size, model.n_coordinates))
    q[(t > 1.0) & (t <= 1.1), model.coordinate("knee_angle_r")] = np.radians(16.0)
    peak = DofRange(dof="knee_angle_r", min_deg=-10, max_deg=10, aggregate="max")
    mean = DofRange(dof="knee_angle_r", min_deg=-10, max_deg=10)
    assert peak.value(make_rec(model, t, q)) == pytest.approx(36.0)
    assert 0 < mean.value(make_rec(model, t, q)) < 3.0
    with pytest.raises(ValueError, match="aggregate 'peak'"):
        DofRange(dof="knee_angle_r", aggregate="peak")


def test_dof_range_of_a_sum_of_dofs(model):
    """The trunk's global lean: pelvis tilt plus lumbar extension."""
    t = np.linspace(0, 2, 201)
    q = np.zeros((t.size, model.n_coordinates))
    q[:, model.coordinate("pelvis_tilt")] = np.radians(-25.0)
    q[:, model.coordinate("lumbar_extension")] = np.radians(-15.0)   # sum -40: 20 below -20
    m = DofRange(dofs=["pelvis_tilt", "lumbar_extension"], min_deg=-20, max_deg=10)
    assert m.name == "pelvis_tilt+lumbar_extension_range"
    assert m.value(make_rec(model, t, q)) == pytest.approx(400.0)
    alone = DofRange(dof="lumbar_extension", min_deg=-20, max_deg=10)
    assert alone.value(make_rec(model, t, q)) == 0.0
    with pytest.raises(ValueError, match="not both"):
        DofRange(dof="pelvis_tilt", dofs=["lumbar_extension"])
    with pytest.raises(ValueError, match="translations"):
        DofRange(dofs=["pelvis_tilt", "pelvis_ty"]).value(make_rec(model, t, q))


def test_contact_force_leaves_out_excluded_geometries(model):
    from stsbio.measures import ContactForce
    t = np.linspace(0, 1, 101)
    bw = make_rec(model, t).body_weight
    leg = np.zeros((t.size, 3))
    leg[t >= 0.5, 1] = 0.2 * bw                    # forearm on the thigh half of the time
    chest = np.full((t.size, 3), 0.3 * bw)         # resting on the chest all the time
    detail = {"arm_body_r.forearm_r.thigh_r": leg, "arm_body_r.forearm_r.torso": chest}
    rec = make_rec(model, t, contact_detail=detail)
    m = ContactForce(pairs=["arm_body_r"], exclude=["torso"], aggregate="max")
    assert m.value(rec) == pytest.approx(0.2)
    mean = ContactForce(pairs=["arm_body_r"], exclude=["torso"], max_bw=0.1)
    assert mean.value(rec) == pytest.approx(0.05, rel=0.03)
    every = ContactForce(pairs=["arm_body_r"], aggregate="max")
    assert every.value(rec) > 0.5
    with pytest.raises(ValueError, match="no contact"):
        ContactForce(pairs=["armrest_r"]).value(rec)


def test_contact_force_min_bw_penalizes_a_hand_off_its_rest(model):
    from stsbio.measures import ContactForce
    t = np.linspace(0, 1, 101)
    bw = make_rec(model, t).body_weight
    hand = np.zeros((t.size, 3))
    hand[t <= 0.5, 1] = 0.1 * bw                   # on the armrest the first half only
    rec = make_rec(model, t, contact_detail={"armrest_r.wrist_r.chair_armrest_r": hand})
    m = ContactForce(pairs=["armrest_r"], min_bw=0.05, max_bw=math.inf)
    assert m.value(rec) == pytest.approx(0.5 * 0.05, rel=0.03)   # 0.05 short half the time
    early = ContactForce(pairs=["armrest_r"], min_bw=0.05, max_bw=math.inf, stop_time=0.5)
    assert early.value(rec) == pytest.approx(0.0, abs=1e-3)
    assert ContactForce(pairs=["armrest_r"], min_bw=0.05, max_bw=0.08).value(rec) > m.value(rec)


def test_contact_force_peak_asks_for_one_filtered_push_not_a_spike(model):
    """peak = true: the shortfall of the window's largest 20 Hz-filtered force below min_bw.
    A steady 0.03 BW lean falls 0.02 short whatever its length; a 0.2 s push of 0.08 BW
    reaches it; a one-sample contact spike of 0.5 BW (chatter, 0.5 ms) does not count as a
    push, though its unfiltered peak would."""
    from stsbio.measures import ContactForce
    t = np.linspace(0, 2, 4001)
    bw = make_rec(model, t).body_weight
    peak = ContactForce(pairs=["armrest_r"], min_bw=0.05, max_bw=math.inf, peak=True)

    def rec_of(force_bw):
        f = np.zeros((t.size, 3))
        f[:, 1] = force_bw * bw
        return make_rec(model, t, contact_detail={"armrest_r.wrist_r.chair_armrest_r": f})
    lean = np.where(t <= 1.2, 0.03, 0.0)
    assert peak.value(rec_of(lean)) == pytest.approx(0.02, abs=2e-3)   # the filter rings
    push = lean + np.where((t > 0.9) & (t < 1.1), 0.05, 0.0)
    assert peak.value(rec_of(push)) == 0.0
    spike = lean + np.where(np.arange(t.size) == 2000, 0.47, 0.0)   # 0.5 BW at t = 1 s
    assert 0.005 < peak.value(rec_of(spike)) < 0.015
    assert peak.force_bw(rec_of(spike)).max() == pytest.approx(0.5)   # unfiltered: a push
    late = ContactForce(pairs=["armrest_r"], min_bw=0.05, max_bw=math.inf, peak=True,
                        start_time=1.3)
    assert late.value(rec_of(push)) == pytest.approx(0.05, abs=1e-3)  # window: no push


def test_threshold_zeroes_small_values():
    m = DofRange(dof="x", weight=2.0, threshold=0.5)
    assert m.score(0.4) == 0.0 and m.score(0.6) == pytest.approx(1.2)
    assert m.score(math.nan) == math.inf


def test_effort_measures(model):
    t = np.linspace(0, 1, 101)
    a = np.full((t.size, model.n_muscles), 0.5)
    a[:, 0] = 1.0
    tau = np.tile([10.0, -20.0], (t.size, 1))
    rec = make_rec(model, t, activation=a, motor_torque=tau)
    m = model.n_muscles
    assert CubedMuscleActivation().value(rec) == pytest.approx((1 + (m - 1) * 0.125) / m)
    assert MotorTorque(order=2).value(rec) == pytest.approx(500.0)
    assert MotorTorque(order=1).value(rec) == pytest.approx(30.0)


def test_ground_reaction_force_limit_in_body_weights(model):
    t = np.linspace(0, 2, 201)
    rec = make_rec(model, t)
    bw = rec.body_weight
    f = np.zeros((t.size, 3))
    f[:, 1] = 0.8 * bw                                 # two feet: 1.6 BW in all
    rec.contact = {"ground_r": f, "ground_l": f.copy(), "seat": f * 10}
    m = GroundReactionForce(max_bw=1.4)
    assert m.peak(rec) == pytest.approx(1.6)
    assert m.value(rec) == pytest.approx(0.2)
    # a lower bound: hopping (the feet unloaded half the time) costs, standing does not
    assert GroundReactionForce(min_bw=1.0, max_bw=2.0).value(rec) == 0.0
    hop = f.copy()
    hop[t >= 1.0, 1] = 0.0                             # in the air for the second half
    rec = make_rec(model, t, contact={"ground_r": hop, "ground_l": hop.copy()})
    low = GroundReactionForce(min_bw=1.0, max_bw=2.0, abs_penalty=0.0, squared_penalty=1.0,
                              start_time=1.0)
    assert low.value(rec) == pytest.approx(1.0)       # (1.0 - 0)^2 throughout the window


def test_joint_load_from_sampled_reactions(model):
    t = np.linspace(0, 3, 301)
    rec = make_rec(model, t)
    bw = rec.body_weight
    load = np.zeros((t.size, 6))
    load[:, 4] = -3.0 * bw * np.sin(np.pi * t / 3) ** 2   # up to 3 BW compression
    rec.joint_load = {"knee_r": load, "knee_l": load * 0.5}
    rec.joint_load_t = t
    m = JointLoad(joints=("knee_r", "knee_l"), max_bw=2.0, squared_penalty=1.0)
    assert m.peak(rec) == pytest.approx(3.0, rel=1e-4)
    v = m.value(rec)
    over = np.maximum(3 * np.sin(np.pi * t / 3) ** 2 - 2, 0) ** 2
    assert v == pytest.approx(np.trapezoid(over, t) / 3.0, rel=1e-6) and v > 0
    with pytest.raises(ValueError, match="no reaction loads"):
        JointLoad(joints=("hip_r",)).value(rec)


def test_make_measure_checks_types_and_settings():
    m = make_measure({"type": "DofRange", "dof": "knee_angle_r", "max_deg": 5})
    assert isinstance(m, DofRange) and m.name == "knee_angle_r_range"
    assert m.settings()["type"] == "DofRange"
    with pytest.raises(ValueError, match="unknown measure type"):
        make_measure({"type": "Nope"})
    with pytest.raises(ValueError, match="unknown setting"):
        make_measure({"type": "PelvisHeight", "height": 0.9})
    with pytest.raises(ValueError, match="stop_time"):
        make_measure({"type": "Survival", "start_time": 2, "stop_time": 1})


def test_peak_aggregation_of_load_measures(model):
    t = np.linspace(0, 2, 201)
    rec = make_rec(model, t)
    f = np.zeros((t.size, 3))
    f[:, 1] = 0.5 * rec.body_weight
    f[100, 1] = 2.0 * rec.body_weight                 # one 4 BW spike (both feet)
    rec.contact = {"ground_r": f, "ground_l": f.copy()}
    mean = GroundReactionForce(max_bw=1.4)
    peak = GroundReactionForce(max_bw=1.4, aggregate="max")
    assert peak.value(rec) == pytest.approx(4.0 - 1.4)
    assert 0 < mean.value(rec) < 0.05 * peak.value(rec)
    with pytest.raises(ValueError, match="aggregate"):
        GroundReactionForce(aggregate="median")
