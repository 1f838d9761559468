"""MCFB1's eight seated initial poses (AC, AS, AP, TP x normal, low seat; thesis 3.3):
contacts at t = 0, and 0.5 s of passive sitting (excitations 0.01) on the chair."""
from __future__ import annotations

import math

import numpy as np
import pytest

from mcfb1_geometry import body_pair_gaps, segment
from stsbio.chair import Chair, add_environment
from stsbio.compile import compile_model
from stsbio.models import resolve_model_path
from stsbio.osim import read_osim
from stsbio.poses import STRATEGIES, default_chair, seated_pose
from stsbio.simulation import simulate

SEATS = ("normal", "low")
CASES = [(s, seat) for seat in SEATS for s in STRATEGIES]
G = 9.80665


@pytest.fixture(scope="module")
def spec():
    return read_osim(str(resolve_model_path("MCFB1")))


@pytest.fixture(scope="module")
def model(spec):
    return compile_model(spec)


@pytest.fixture(scope="module")
def poses(spec):
    return {(s, seat): seated_pose(spec, s, seat) for s, seat in CASES}


def _state(model, pose):
    st = model.make_state()
    for k, v in pose.items():
        st.set_coordinate(k, v)
    return st


def _geo(spec):
    return {g.name: g for g in spec.contact_geometry}


def _seat_gap(model, st, spec, chair, names):
    """Lowest surface point above the seat top of spheres/capsules over the seat box."""
    out = math.inf
    x0, x1 = chair.seat_x - chair.seat_size[0] / 2, chair.seat_front_x
    for n in names:
        a, b, r = segment(model, st, _geo(spec)[n])
        for p in np.linspace(a, b, 41):
            if x0 <= p[0] <= x1:
                out = min(out, p[1] - r - chair.seat_top)
    return out


def _floor_gap(model, st, spec):
    g = _geo(spec)
    names = [f"{k}_{s}" for s in "rl" for k in ("heel", "toe_medial", "toe_lateral")]
    return min(segment(model, st, g[n])[0][1] - g[n].radius for n in names)


def _armrest_gap(model, st, spec, chair, side):
    g = _geo(spec)[f"wrist_{side}"]
    c, _, r = segment(model, st, g)
    return c[1] - r - (chair.armrest_center(side)[1] + chair.armrest_size[1] / 2)


# ---------------------------------------------------------------------- t = 0
@pytest.mark.parametrize("strategy,seat", CASES)
def test_initial_pose_contacts(spec, model, poses, strategy, seat):
    pose = poses[(strategy, seat)]
    chair = default_chair(spec, strategy, seat)
    st = _state(model, pose)
    assert _seat_gap(model, st, spec, chair, ("butt", "thigh_r", "thigh_l")) == pytest.approx(
        0.0, abs=1e-6)
    assert _floor_gap(model, st, spec) == pytest.approx(0.0, abs=1e-6)
    gaps = body_pair_gaps(spec, model, st)
    geo = _geo(spec)
    for side in "rl":
        if strategy == "AP":  # wrist on the armrest top, over its centre line
            assert chair.armrests
            assert _armrest_gap(model, st, spec, chair, side) == pytest.approx(0.0, abs=1e-6)
            c = segment(model, st, geo[f"wrist_{side}"])[0]
            ax, _, az = chair.armrest_center(side)
            assert c[2] == pytest.approx(az, abs=1e-6)
            assert abs(c[0] - ax) < chair.armrest_size[0] / 2
        elif strategy == "TP":  # wrist on top of its thigh
            assert gaps[(f"wrist_{side}", f"thigh_{side}")] == pytest.approx(0.0, abs=1e-6)
        else:
            assert min(v for (a, b), v in gaps.items() if a == f"wrist_{side}") > 0.005
    # nothing else starts inside anything (TP's forearm may just touch its thigh)
    worst = min(gaps.values())
    assert worst > -1e-3, {k: v for k, v in gaps.items() if v < 0}
    # thesis 3.3: AP and TP are AS with the humerus internally rotated by 30 deg and the
    # forearm extended by 30 deg
    if strategy in ("AP", "TP"):
        AS = poses[("AS", seat)]
        for side in "rl":
            assert pose[f"arm_rot_{side}"] - AS[f"arm_rot_{side}"] == pytest.approx(
                math.radians(30))
            assert pose[f"elbow_flex_{side}"] - AS[f"elbow_flex_{side}"] == pytest.approx(
                -math.radians(30))
    if strategy == "AC":  # forearms crossed in front of the chest
        w = {s: segment(model, st, geo[f"wrist_{s}"])[0] for s in "rl"}
        assert w["r"][2] < 0 < w["l"][2]
        assert gaps[("forearm_r", "forearm_l")] > 0.0


def test_ap_needs_armrests(spec):
    with pytest.raises(ValueError, match="armrests"):
        seated_pose(spec, "AP", chair=Chair())
    assert default_chair(spec, "AP", "low").armrests and not default_chair(spec, "AS").armrests


# ------------------------------------------------------------------ 0.5 s seated
def _hold_trunk(model, pose):
    """The thesis's PD-controlled lumbar and thoracic motors holding the initial angles
    (KP 300 N*m/rad, KD 20 N*m*s/rad = H1120's motor damping); muscles at 0.01."""
    ci = model.coordinate_index
    idx = [ci["lumbar_extension"], ci["thorax_extension"]]
    q0 = np.array([pose["lumbar_extension"], pose["thorax_extension"]])
    e = np.full(model.n_muscles, 0.01)

    def controls(t, view):
        tau = 300.0 * (q0 - view.q[idx]) - 20.0 * view.u[idx]
        view.actuator_control[:2] = np.clip(tau / 1000.0, -1.0, 1.0)
        return e

    return controls


@pytest.mark.parametrize("strategy,seat", CASES)
def test_stays_seated_for_half_a_second(spec, poses, strategy, seat):
    chair = default_chair(spec, strategy, seat)
    env = add_environment(spec, chair)
    m = compile_model(env)
    pose = poses[(strategy, seat)]
    assert tuple(m.actuator_names[:2]) == ("lumbar_motor", "thorax_motor")
    res = simulate(m, _state(m, pose), 0.5, dt=1e-3, controls=_hold_trunk(m, pose))
    assert res.ok, res.message
    tr = res.trajectory
    dy = tr["pelvis_ty"][-1] - tr["pelvis_ty"][0]
    dx = tr["pelvis_tx"][-1] - tr["pelvis_tx"][0]
    assert abs(dy) < 0.015, dy  # settles into the seat, does not fall or jump
    assert abs(dx) < 0.06, dx  # does not slide off (the seat is 0.40 m deep)
    seat_fy = sum(tr[c + ".force_y"][-1] for c in m.contact_names if c.startswith("seat"))
    assert seat_fy > 0.3 * m.total_mass * G  # still sitting on the seat at t = 0.5 s
    # penetration (geometry) every 10 ms: seat, floor, armrests, arms against the body
    worst = 0.0
    cols = [tr[c] for c in m.coordinate_names]
    for k in range(0, len(tr), 10):
        st = m.make_state()
        st.q[:] = [c[k] for c in cols]
        pen = [_seat_gap(m, st, env, chair, ("butt", "thigh_r", "thigh_l")),
               _floor_gap(m, st, env)]
        pen += [v for (a, b), v in body_pair_gaps(env, m, st).items()
                if (a, b) != ("forearm_r", "forearm_l")]
        if chair.armrests:
            pen += [_armrest_gap(m, st, env, chair, s) for s in "rl"]
        worst = min(worst, min(pen))
    assert worst > -0.006, worst  # a few mm at most


#: trunk and hip angles (deg: pelvis tilt, lumbar extension, hip flexion) of the deep forward
#: leans the optimized AC rises reach before and at seat-off (curriculum stages 19-22)
AC_LEANS = ((21.0, -74.0, 49.0), (12.0, -77.0, 59.0), (-3.0, -68.0, 72.0), (5.0, -85.0, 65.0))


@pytest.mark.parametrize("seat", SEATS)
def test_ac_forearms_clear_the_thighs_in_the_lean(spec, model, poses, seat):
    """The crossed arms must stay off the thighs when the trunk leans over them: the old
    pose (forearms across the lower chest) sank 3-6 cm into them, and the rises pushed off."""
    arm = [f"{g}_{s}" for s in "rl" for g in ("upper_arm", "forearm", "wrist")]
    for tilt, lumbar, hip in AC_LEANS:
        pose = dict(poses[("AC", seat)], pelvis_tilt=math.radians(tilt),
                    lumbar_extension=math.radians(lumbar),
                    hip_flexion_r=math.radians(hip), hip_flexion_l=math.radians(hip))
        gaps = body_pair_gaps(spec, model, _state(model, pose))
        legs = {k: v for k, v in gaps.items() if set(k) & set(arm) and
                set(k) & {"thigh_r", "thigh_l"}}
        assert legs and min(legs.values()) > 0.01, (tilt, lumbar, hip, min(legs.values()))


def _heel_x(model, st, spec):
    g = _geo(spec)
    return min(segment(model, st, g[f"heel_{s}"])[0][0] for s in "rl")


def _foot_pitch(model, st, spec):
    """Per side, the heel-to-toe direction's angle to the floor (rad): a flat foot keeps it."""
    g = _geo(spec)
    out = []
    for s in "rl":
        h = segment(model, st, g[f"heel_{s}"])[0]
        t = segment(model, st, g[f"toe_medial_{s}"])[0]
        out.append(math.atan2(t[1] - h[1], t[0] - h[0]))
    return out


def test_shanks_turned_back_draw_the_feet_back_flat(spec, model):
    """``shank_back_deg``: knee flexed and ankle dorsiflexed by the same angle; the model is
    still seated, its feet on the floor and flat, and 6 deg draws them ~4.5 cm back."""
    chair = Chair.named("normal", seat_height=0.4368)
    a = seated_pose(spec, "AC", "normal", chair=chair)
    b = seated_pose(spec, "AC", "normal", chair=chair, shank_back_deg=6.0)
    sa, sb = _state(model, a), _state(model, b)
    assert _seat_gap(model, sb, spec, chair, ("butt", "thigh_r", "thigh_l")) == pytest.approx(
        0.0, abs=1e-6)
    assert _floor_gap(model, sb, spec) == pytest.approx(0.0, abs=1e-6)
    assert _foot_pitch(model, sb, spec) == pytest.approx(_foot_pitch(model, sa, spec), abs=1e-6)
    back = _heel_x(model, sa, spec) - _heel_x(model, sb, spec)
    assert 0.035 < back < 0.055, back
    for s in "rl":
        assert b[f"ankle_angle_{s}"] - a[f"ankle_angle_{s}"] == pytest.approx(math.radians(6.0))
        assert b[f"knee_angle_{s}"] < a[f"knee_angle_{s}"]  # more flexed
    assert seated_pose(spec, "AC", "normal", chair=chair, shank_back_deg=0.0) == a
