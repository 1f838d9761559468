"""osim_models/MCFB1.osim, the thesis's 3-D 26-dof 52-muscle model (section 3.1): counts,
mass, height, muscle properties against the thesis's Tables A2/A3, moment-arm signs and
magnitudes, normalized fiber lengths, contacts, and that the generator reproduces the file."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from stsbio.compile import compile_model
from stsbio.kinematics import marker_positions
from stsbio.model_check import check_model
from stsbio.models import resolve_model_path
from stsbio.osim import read_osim
from stsbio.paths import moment_arms, path_lengths
from stsbio.poses import STRATEGIES, seated_pose, standing_pose
from stsbio.spec import (ContactCapsuleSpec, ContactForceSpec, ContactSphereSpec,
                         CoordinateActuatorSpec, CoordinateLimitForceSpec)

SEED = "seed/000_c9b30fc106a9c439.txt"
LEG = ("GMED", "AMAG", "ILIAC", "PSOAS", "GMAX", "HAM", "BFSH", "RF", "VAS", "GAS", "SOL", "TA")
ARM = ("CORB", "TRIL", "TRILH", "BICL", "BICB", "BRACH", "DEL1", "DEL2", "DEL3", "LATD",
       "PECM1", "PECM2", "TERM", "SUPR")
COORDS = ["pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty",
          "pelvis_tz"] + [f"{c}_{s}" for s in "rl" for c in (
              "hip_flexion", "hip_adduction", "hip_rotation", "knee_angle", "ankle_angle")] + [
          "lumbar_extension", "thorax_extension"] + [
          f"{c}_{s}" for s in "rl" for c in ("arm_flex", "arm_add", "arm_rot", "elbow_flex")]


@pytest.fixture(scope="module")
def spec():
    return read_osim(str(resolve_model_path("MCFB1")))


@pytest.fixture(scope="module")
def model(spec):
    return compile_model(spec)


@pytest.fixture(scope="module")
def report():
    return check_model("MCFB1", n_samples=13)


def _state(model, pose, **extra):
    st = model.make_state()
    for k, v in {**pose, **extra}.items():
        st.set_coordinate(k, v)
    return st


# ------------------------------------------------------------------ structure
def test_counts_names_mass_height(spec, model):
    assert spec.warnings == [] and model.warnings == []
    assert model.n_coordinates == 26
    assert sorted(model.coordinate_names) == sorted(COORDS)
    assert sorted(model.muscle_names) == sorted(f"{g}_{s}" for g in LEG + ARM for s in "rl")
    assert model.total_mass == pytest.approx(75.0, abs=0.1)
    st = _state(model, standing_pose(spec))
    head = marker_positions(model, st)[list(model.marker_names).index("head_top")]
    assert head[1] == pytest.approx(1.80, abs=0.02)
    # the arms are separate bodies of plausible mass (Rajagopal2016 scaled): 2.0 + 1.7 kg
    masses = {b.name: b.mass for b in spec.bodies}
    assert masses["humerus_r"] == pytest.approx(2.05, abs=0.05)
    assert masses["forearm_l"] == pytest.approx(1.68, abs=0.05)
    assert 18 < masses["thorax"] < 20


def test_joints_limits_motors(spec):
    limits = {f.coordinate: f for f in spec.forces if isinstance(f, CoordinateLimitForceSpec)}
    rot = [c.name for c in spec.coordinates() if not c.name.startswith("pelvis")]
    assert sorted(limits) == sorted(rot)  # every joint coordinate has its ligament limit
    for f in limits.values():  # thesis 3.1: limit stiffness 500 N*m/rad
        assert f.upper_stiffness == f.lower_stiffness == pytest.approx(500 * math.pi / 180)
    acts = {f.coordinate for f in spec.forces if isinstance(f, CoordinateActuatorSpec)}
    assert acts == {"lumbar_extension", "thorax_extension"}  # torque-driven trunk joints
    assert all(m.type == "DeGrooteFregly2016Muscle" for m in spec.muscles())


def test_contact_geometry_as_thesis(spec):
    geo = {g.name: g for g in spec.contact_geometry}
    for s in "rl":
        assert geo[f"heel_{s}"].radius == 0.03
        assert geo[f"toe_medial_{s}"].radius == geo[f"toe_lateral_{s}"].radius == 0.02
        assert geo[f"wrist_{s}"].radius == 0.02 and geo[f"wrist_{s}"].body == f"forearm_{s}"
        t = geo[f"thigh_{s}"]
        assert isinstance(t, ContactCapsuleSpec) and t.body == f"femur_{s}"
        assert (t.radius, 2 * t.half_length) == pytest.approx((0.06, 0.15))
        for n in (f"shank_{s}", f"upper_arm_{s}", f"forearm_{s}"):
            assert isinstance(geo[n], ContactCapsuleSpec)
    assert isinstance(geo["butt"], ContactSphereSpec) and geo["butt"].radius == 0.12
    pairs = {f.name: f for f in spec.forces if isinstance(f, ContactForceSpec)}
    assert {"ground_r", "ground_l", "arm_body_r", "arm_body_l"} <= set(pairs)
    for f in pairs.values():  # body material: 17471.6 kPa, 1 s/m; friction 0.9 / 0.6
        assert (f.stiffness, f.dissipation) == pytest.approx((1.74716e7, 1.0))
        assert (f.static_friction, f.dynamic_friction) == (0.9, 0.6)


def _thesis_table(text: str, title: str, names) -> dict:
    block = text[text.index(title):]
    out = {}
    for line in block.splitlines()[1:40]:
        cells = line.split("\t")
        if cells and cells[0].strip() in names and cells[0].strip() not in out:
            out[cells[0].strip()] = tuple(float(c) for c in cells[1:5])
    return out


def test_muscle_properties_equal_tables_a2_a3(spec, shared_dir):
    path = shared_dir / SEED
    if not path.exists():
        pytest.skip(f"{path} missing")
    text = path.read_text()
    table = _thesis_table(text, "Table A3: Muscle properties of lower limbs", LEG)
    table.update(_thesis_table(text, "Table A2: Upper limb muscle properties", ARM))
    assert sorted(table) == sorted(LEG + ARM)
    by = {m.name: m for m in spec.muscles()}
    for g, (f, lopt, lts, pen) in table.items():
        for s in "rl":
            m = by[f"{g}_{s}"]
            got = (m.max_isometric_force, m.optimal_fiber_length, m.tendon_slack_length,
                   m.pennation_angle_at_optimal)
            assert got == pytest.approx((f, lopt, lts, pen), rel=1e-9), (g, s)


# ------------------------------------------------------------------ moment arms
# (muscle, coordinate, expected sign) over the sit-to-stand range (stsbio.model_check's
# FUNCTIONAL_RANGE_DEG); OpenSim signs: + hip flexion / adduction, + knee extension,
# + dorsiflexion, + shoulder flexion / adduction, + elbow flexion
SIGNS = [("VAS", "knee_angle", 1), ("RF", "hip_flexion", 1), ("RF", "knee_angle", 1),
         ("HAM", "hip_flexion", -1), ("HAM", "knee_angle", -1), ("BFSH", "knee_angle", -1),
         ("GMAX", "hip_flexion", -1), ("ILIAC", "hip_flexion", 1), ("PSOAS", "hip_flexion", 1),
         ("GMED", "hip_adduction", -1), ("AMAG", "hip_adduction", 1),
         ("GAS", "ankle_angle", -1), ("GAS", "knee_angle", -1), ("SOL", "ankle_angle", -1),
         ("TA", "ankle_angle", 1), ("DEL1", "arm_flex", 1), ("DEL3", "arm_flex", -1),
         ("DEL2", "arm_add", -1), ("SUPR", "arm_add", -1), ("LATD", "arm_add", 1),
         ("TERM", "arm_add", 1), ("PECM1", "arm_add", 1), ("PECM2", "arm_add", 1),
         ("CORB", "arm_flex", 1), ("CORB", "arm_add", 1), ("LATD", "arm_flex", -1),
         ("TERM", "arm_flex", -1), ("TRIL", "elbow_flex", -1), ("TRILH", "elbow_flex", -1),
         ("TRIL", "arm_flex", -1), ("BICL", "elbow_flex", 1), ("BICB", "elbow_flex", 1),
         ("BRACH", "elbow_flex", 1), ("BICL", "arm_flex", 1)]


def test_moment_arm_signs_over_90_percent_of_range(report):
    rows = {(r.muscle, r.coordinate): r for r in report.moment_arms}
    worst = 1.0
    for g, c, sign in SIGNS:
        for s in "rl":
            r = rows[(f"{g}_{s}", f"{c}_{s}")]  # the check spans it and knows its function
            assert r.expected == sign, (g, c)
            assert r.coverage >= 0.9, (g, c, s, r.coverage, r.r_min, r.r_max)
            worst = min(worst, r.coverage)
    assert report.ok, report.anomalies
    assert worst >= 0.9


# (muscle, coordinate, angle deg, lo, hi cm) at the standing pose with that one coordinate
# moved; |r| within published ranges (approximate ranges over subjects and studies):
# knee: Buford et al. 1997, Herzog & Read 1993; hip: Nemeth & Ohlsen 1985, Dostal et al.
# 1986, Delp et al. 1999; ankle: Maganaris et al. 1998/1999, Rugg et al. 1990; elbow: Murray
# et al. 1995, Amis et al. 1979; shoulder: Kuechle et al. 1997, Ackland et al. 2008
MAGNITUDES = [("VAS", "knee_angle", -60, 3.0, 6.0), ("RF", "knee_angle", -60, 3.0, 6.0),
              ("HAM", "knee_angle", -60, 2.0, 4.5), ("BFSH", "knee_angle", -60, 1.5, 4.5),
              ("GAS", "knee_angle", -30, 1.0, 3.0), ("HAM", "hip_flexion", 0, 4.0, 8.0),
              ("GMAX", "hip_flexion", 0, 3.0, 7.0), ("RF", "hip_flexion", 0, 3.0, 5.5),
              ("ILIAC", "hip_flexion", 0, 1.5, 5.0), ("PSOAS", "hip_flexion", 0, 1.5, 5.0),
              ("GMED", "hip_adduction", 0, 3.0, 7.0), ("AMAG", "hip_adduction", 0, 3.0, 8.0),
              ("GAS", "ankle_angle", 0, 4.0, 6.5), ("SOL", "ankle_angle", 0, 4.0, 6.5),
              ("TA", "ankle_angle", 0, 3.0, 5.0), ("BICL", "elbow_flex", 90, 2.5, 5.5),
              ("BRACH", "elbow_flex", 90, 1.5, 3.0), ("TRIL", "elbow_flex", 90, 1.5, 2.8),
              ("BICL", "elbow_flex", 0, 0.5, 2.5), ("DEL1", "arm_flex", 0, 1.0, 4.0),
              ("DEL3", "arm_flex", 0, 1.0, 4.0), ("DEL2", "arm_add", -30, 1.5, 3.5),
              ("SUPR", "arm_add", 0, 1.0, 3.0), ("LATD", "arm_add", -30, 1.5, 4.5),
              ("TERM", "arm_add", -30, 1.5, 4.5), ("PECM2", "arm_add", -30, 1.0, 5.0)]


def test_moment_arm_magnitudes_at_reference_poses(spec, model):
    base = standing_pose(spec)
    for g, c, deg, lo, hi in MAGNITUDES:
        for s in "rl":
            R = moment_arms(model, _state(model, base, **{f"{c}_{s}": math.radians(deg)}))
            r = abs(R[model.muscle_names.index(f"{g}_{s}"), model.coordinate(f"{c}_{s}")])
            assert lo <= 100 * r <= hi, (g, c, deg, s, 100 * r)


# --------------------------------------------------------------- fiber lengths
def test_normalized_fiber_lengths_standing_and_seated(spec, model):
    mus = spec.muscles()
    lopt = np.array([m.optimal_fiber_length for m in mus])
    lts = np.array([m.tendon_slack_length for m in mus])
    pen = np.array([m.pennation_angle_at_optimal for m in mus])
    poses = {"standing": standing_pose(spec)}
    poses.update({f"{s}/{seat}": seated_pose(spec, s, seat) for s in STRATEGIES
                  for seat in ("normal", "low")})
    lo_all, hi_all = np.inf, -np.inf
    for name, pose in poses.items():
        L = path_lengths(model, _state(model, pose))
        lm = np.sqrt((L - lts) ** 2 + (lopt * np.sin(pen)) ** 2) / lopt
        bad = {n: round(v, 2) for n, v in zip(model.muscle_names, lm) if not 0.5 <= v <= 1.5}
        assert not bad, (name, bad)
        lo_all, hi_all = min(lo_all, lm.min()), max(hi_all, lm.max())
    assert 0.5 <= lo_all < hi_all <= 1.5


def test_model_check_passes(report):
    assert report.ok, report.anomalies
    assert report.n_coordinates == 26 and report.n_muscles == 52
    assert {f.pose for f in report.fibers} == {"standing", "seated"}
    assert {"ground_r", "ground_l", "arm_body_r", "arm_body_l", "seat"} <= {
        c.name for c in report.contacts}
    assert report.unpaired_geometry == []


def test_generator_reproduces_the_shipped_file(tmp_path):
    root = resolve_model_path("MCFB1").resolve().parents[1]
    tool = root / "tools" / "mcfb1" / "build_mcfb1.py"
    if not tool.exists():
        pytest.skip("tools/mcfb1 not in this install")
    out = tmp_path / "MCFB1.osim"
    subprocess.run([sys.executable, str(tool), "--out", str(out)], check=True,
                   capture_output=True)
    assert out.read_text() == resolve_model_path("MCFB1").read_text()


def test_knee_moment_arms_in_the_rise_match_gait10dof18musc(spec, model, oracle):
    """Where every rise's knee load peaks (the knee flexed 84-102 deg), the vasti's and the
    hamstrings' knee moment arms are gait10dof18musc's (OpenSim 4.6), whose legs H1120 and
    MCFB1 inherit: the knee load's level is not a path of ours.  (Near full extension ours
    are shorter by up to 1.1 cm: H1120 fixes the conditional and moving (patellar) points
    of gait10dof18musc's vasti path.)"""
    ref = oracle("gait10dof18musc.osim")
    base = standing_pose(spec)
    for deg in (60, 90, 100, 110):
        q = math.radians(deg)
        R = moment_arms(model, _state(model, base, knee_angle_r=-q))
        k = model.coordinate("knee_angle_r")
        want = ref.moment_arms({"knee_angle_r": -q}, muscles=["vasti_r", "hamstrings_r"])
        for ours, theirs in (("VAS_r", "vasti_r"), ("HAM_r", "hamstrings_r")):
            got = R[model.muscle_names.index(ours), k]
            assert got == pytest.approx(want[(theirs, "knee_angle_r")], abs=0.003), (ours, deg)
