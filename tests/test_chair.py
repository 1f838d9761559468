"""stsbio.chair (the chair and environment) and stsbio.poses (seated initial poses)."""
from __future__ import annotations

import copy
import math
import re

import numpy as np
import pytest

from stsbio.chair import (CHAIR_MATERIAL, FOOT_MATERIAL, NORMAL_SEAT_HEIGHT, Chair,
                          add_environment)
from stsbio.compile import compile_model
from stsbio.kinematics import station_positions
from stsbio.models import resolve_model_path
from stsbio.osim import read_osim
from stsbio.poses import RECIPES, STRATEGIES, seated_pose
from stsbio.spec import (BodySpec, ContactBoxSpec, ContactForceSpec, ContactHalfSpaceSpec,
                         ContactSphereSpec, ModelSpec)

HFD_DIR = "models/scone_h1120_sit_to_walk/data"


@pytest.fixture(scope="module")
def spec():
    return read_osim(str(resolve_model_path("H1120_planar")))


@pytest.fixture(scope="module")
def model(spec):
    return compile_model(spec)


def _hfd_chair(shared_dir, name):
    path = shared_dir / HFD_DIR / name
    if not path.exists():
        pytest.skip(f"{path} missing")
    text = path.read_text()
    block = text[text.index("name = platform_chair"):]
    num = r"(-?[\d.]+)"
    vec = r"\{\s*x\s*=\s*" + num + r"\s*y\s*=\s*" + num + r"\s*z\s*=\s*" + num
    pos = [float(v) for v in re.search(r"pos\s*" + vec, block).groups()]
    dim = [float(v) for v in re.search(r"dim\s*" + vec, block).groups()]
    return pos, dim


# ----------------------------------------------------------------------- chair
def test_normal_chair_is_h1120s(shared_dir):
    pos, dim = _hfd_chair(shared_dir, "H1120_STW_normalseat_10MPa.hfd")
    c = Chair()
    (seat,) = c.boxes()
    assert seat.body == "ground"
    np.testing.assert_allclose(seat.location, pos, atol=1e-12)
    np.testing.assert_allclose(np.multiply(seat.half_dimensions, 2), dim, atol=1e-12)
    assert c.seat_top == pytest.approx(NORMAL_SEAT_HEIGHT) == pytest.approx(0.514)


def test_low_chair(shared_dir):
    low = Chair.low()
    assert low.seat_top == pytest.approx(Chair().seat_top - 0.10)
    pos, dim = _hfd_chair(shared_dir, "H1120_STW_lowseat_10MPa.hfd")
    assert pos[1] + dim[1] / 2 == pytest.approx(low.seat_top, abs=0.005)  # H1120: 0.410
    assert Chair.low(seat_height=0.40).seat_top == 0.40
    assert Chair.named("low") == low and Chair.named("normal") == Chair()
    with pytest.raises(ValueError, match="seat"):
        Chair.named("high")


def test_chair_validation():
    with pytest.raises(ValueError, match="seat_size"):
        Chair(seat_size=(0.4, -0.1, 0.5))
    with pytest.raises(ValueError, match="floor"):
        Chair(seat_height=0.01)


def test_armrests_geometry():
    c = Chair(armrests=True)
    boxes = {b.name: b for b in c.boxes()}
    assert set(boxes) == {"chair_seat", "chair_armrest_r", "chair_armrest_l"}
    r, l_ = boxes["chair_armrest_r"], boxes["chair_armrest_l"]
    np.testing.assert_allclose(np.multiply(r.half_dimensions, 2), (0.60, 0.05, 0.10))
    assert r.location[1] + r.half_dimensions[1] == pytest.approx(c.seat_top + 0.20)
    assert r.location[2] == -l_.location[2] > 0.25  # outside the seat's sides
    c2 = Chair(armrests=True, armrest_height=0.70, armrest_x=0.0, armrest_z=0.35)
    b = {x.name: x for x in c2.boxes()}["chair_armrest_l"]
    assert b.location == pytest.approx((0.0, 0.675, -0.35))


# ----------------------------------------------------------------- environment
def test_add_environment_pairs_and_materials(spec):
    env = add_environment(spec, Chair())
    assert spec.forces == read_osim(str(resolve_model_path("H1120_planar"))).forces  # copy
    pairs = {f.name: f for f in env.forces if isinstance(f, ContactForceSpec)}
    assert set(pairs) == {"ground_r", "ground_l", "seat"}
    assert sorted(pairs["ground_r"].geometry_a) == ["heel_r", "toe_r"]
    assert sorted(pairs["ground_l"].geometry_a) == ["heel_l", "toe_l"]
    assert pairs["ground_r"].geometry_b == ["floor"]
    assert pairs["seat"].geometry_a == ["butt"] and pairs["seat"].geometry_b == ["chair_seat"]
    for n in ("ground_r", "ground_l"):  # Hyfydy foot_material: 17471.6 kPa, damping 1
        f = pairs[n]
        assert (f.stiffness, f.dissipation) == pytest.approx((1.74716e7, 1.0))
    f = pairs["seat"]  # chair_material: 10000 kPa ("10MPa"), damping 2
    assert (f.stiffness, f.dissipation) == pytest.approx((1.0e7, 2.0))
    for f in pairs.values():
        assert (f.static_friction, f.dynamic_friction) == (0.9, 0.6)
    halfspaces = [g for g in env.contact_geometry if isinstance(g, ContactHalfSpaceSpec)]
    assert len(halfspaces) == 1  # the model's floor is reused
    compile_model(env)  # validates
    again = add_environment(env, Chair())
    assert len(again.forces) == len(env.forces)
    assert len(again.contact_geometry) == len(env.contact_geometry)


def test_add_environment_adds_floor_and_armrest_contacts():
    bodies = [BodySpec(n, 1.0) for n in ("pelvis", "calcn_r", "calcn_l", "hand_r", "hand_l")]
    geo = [ContactSphereSpec("butt", "pelvis", 0.12), ContactSphereSpec("heel_r", "calcn_r", 0.03),
           ContactSphereSpec("heel_l", "calcn_l", 0.03),
           ContactSphereSpec("wrist_r", "hand_r", 0.02),
           ContactSphereSpec("wrist_l", "hand_l", 0.02)]
    s = ModelSpec(name="toy", bodies=bodies, contact_geometry=geo)
    env = add_environment(s, Chair.low(armrests=True))
    names = [g.name for g in env.contact_geometry]
    assert "floor" in names and "chair_armrest_r" in names
    pairs = {f.name: f for f in env.forces}
    assert pairs["armrest_r"].geometry_a == ["wrist_r"]
    assert pairs["armrest_l"].geometry_b == ["chair_armrest_l"]
    assert pairs["armrest_r"].stiffness == CHAIR_MATERIAL.stiffness
    assert pairs["ground_l"].stiffness == FOOT_MATERIAL.stiffness
    seat = [g for g in env.contact_geometry if g.name == "chair_seat"][0]
    assert isinstance(seat, ContactBoxSpec)
    assert seat.location[1] + seat.half_dimensions[1] == pytest.approx(0.414)


def test_planar_model_armrests_warn(spec):
    env = add_environment(spec, Chair(armrests=True))
    assert not any(f.name.startswith("armrest") for f in env.forces)
    assert any("armrest_r" in w for w in env.warnings)


# ---------------------------------------------------------------------- poses
def _lowest(model, st, spec, names):
    g = [x for x in spec.contact_geometry if x.name in names]
    p = station_positions(model, st, [x.body for x in g], [x.location for x in g])
    k = int(np.argmin(p[:, 1]))
    return p[k, 1] - g[k].radius, p[k, 0]


@pytest.mark.parametrize("seat", ["normal", "low"])
def test_seated_pose_rests_on_seat_and_floor(spec, model, seat):
    pose = seated_pose("H1120_planar", "AC", seat)
    assert list(pose) == list(model.coordinate_names)
    st = model.make_state()
    for k, v in pose.items():
        st.set_coordinate(k, v)
    chair = Chair.named(seat)
    y, x = _lowest(model, st, spec, ["butt"])
    assert y == pytest.approx(chair.seat_top, abs=1e-6)
    assert chair.seat_x - 0.2 < x < chair.seat_front_x
    for side in "rl":
        y, _ = _lowest(model, st, spec, [f"heel_{side}", f"toe_{side}"])
        assert y == pytest.approx(0.0, abs=1e-6)
    knee = -math.degrees(pose["knee_angle_r"])
    if seat == "normal":
        assert knee == pytest.approx(90.0, abs=10.0)
    else:
        assert knee > -math.degrees(seated_pose(spec, seat="normal")["knee_angle_r"])
    # the source's trunk and pelvis angles are kept
    assert pose["pelvis_tilt"] == pytest.approx(0.44)
    assert pose["lumbar_extension"] == pytest.approx(-0.78)


def test_seated_pose_strategies_and_errors(spec):
    base = seated_pose(spec)
    for s in STRATEGIES:
        assert seated_pose(spec, s) == pytest.approx(base)  # the planar model has no arms
    with pytest.raises(ValueError, match="strategy"):
        seated_pose(spec, "XX")
    with pytest.raises(ValueError, match="seat"):
        seated_pose(spec, seat="high")
    with pytest.raises(ValueError, match="seat_x"):
        seated_pose(spec, chair=Chair(seat_x=1.0))
    other = copy.deepcopy(spec)
    other.name = "unknown_model"
    other.source_file = "unknown_model.osim"
    with pytest.raises(KeyError, match="recipe"):
        seated_pose(other)
    assert "H1120_planar" in RECIPES


def test_seated_pose_custom_chair(spec):
    pose = seated_pose(spec, chair=Chair(seat_height=0.46))
    ref = seated_pose(spec)
    assert pose["pelvis_ty"] == pytest.approx(ref["pelvis_ty"] - 0.054, abs=1e-9)
    assert pose["knee_angle_r"] < ref["knee_angle_r"]  # lower seat, more knee flexion


def test_mcfb1_environment_pairs():
    spec3 = read_osim(str(resolve_model_path("MCFB1")))
    env = add_environment(spec3, Chair(armrests=True))
    pairs = {f.name: f for f in env.forces if isinstance(f, ContactForceSpec)}
    assert sorted(pairs["seat"].geometry_a) == ["butt", "thigh_l", "thigh_r"]
    assert sorted(pairs["armrest_r"].geometry_a) == ["forearm_r", "wrist_r"]
    assert pairs["armrest_l"].geometry_b == ["chair_armrest_l"]
    assert pairs["ground_r"] == [f for f in spec3.forces if f.name == "ground_r"][0]
    assert not env.warnings
    compile_model(env)


def test_chair_armrest_parameters():
    c = Chair.low(armrests=True, armrest_height=0.62, armrest_x=0.15, armrest_z=0.28)
    assert c.armrest_top == pytest.approx(0.62)
    assert c.armrest_center("r") == pytest.approx((0.15, 0.595, 0.28))
    assert c.armrest_center("l")[2] == pytest.approx(-0.28)
    with pytest.raises(ValueError, match="side"):
        c.armrest_center("x")
