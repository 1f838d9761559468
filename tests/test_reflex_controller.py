"""ReflexController: delays, signs, clamping, states, parameter names and counts."""
import glob
import os

import numpy as np
import pytest

from stsbio.control import (H1120_GAINS, THESIS_GAINS, THESIS_TABLE1, ControllerLayout,
                            ParameterSet, ReflexController, ReflexGains)

DT = 0.001
GROUPS_3D = [r.group for r in THESIS_TABLE1]
MUSCLES_3D = [f"{g}_{s}" for s in "rl" for g in GROUPS_3D]
DOFS_3D = ["pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty",
           "pelvis_tz"] + [f"{d}_{s}" for s in "rl" for d in (
               "hip_flexion", "hip_adduction", "hip_rotation", "knee_angle", "ankle_angle")] \
    + ["lumbar_extension", "thorax_extension"] + [f"{d}_{s}" for s in "rl" for d in (
        "shoulder_flexion", "shoulder_adduction", "shoulder_rotation", "elbow_flexion")]
MOTORS = ["lumbar_extension", "thorax_extension"]
GROUPS_H1120 = "ILIAC PSOAS GMAX HAM BFSH RF VAS GAS SOL TA".split()
MUSCLES_H1120 = [f"{g}_{s}" for s in "rl" for g in GROUPS_H1120]
DOFS_H1120 = ["pelvis_tilt", "pelvis_tx", "pelvis_ty"] + [f"{d}_{s}" for s in "rl" for d in (
    "hip_flexion", "knee_angle", "ankle_angle")] + MOTORS


def zero_params(layout, **values):
    """All parameters 0 (P1.duration large), then ``values`` (dots as '__')."""
    t = ReflexController.parameter_template(layout)
    p = {n: 0.0 for n in t}
    p["P1.duration"] = 100.0
    p.update({k.replace("__", "."): v for k, v in values.items()})
    return p


class Sensors:
    def __init__(self, layout):
        n, nd = len(layout.muscles), len(layout.dof_names)
        self.L, self.V, self.F = np.ones(n), np.zeros(n), np.zeros(n)
        self.q, self.qd = np.zeros(nd), np.zeros(nd)

    def args(self):
        return self.L, self.V, self.F, self.q, self.qd


def run_step(ctrl, layout, array, index, t_step, n_steps=120, amount=1.0):
    """Apply a step of ``amount`` to sensor ``array[index]`` at ``t_step``; return the
    excitations and torques at every tick."""
    s = Sensors(layout)
    ctrl.reset()
    exc, tau = [], []
    for k in range(n_steps):
        t = k * DT
        rest = 1.0 if array == "L" else 0.0
        getattr(s, array)[index] = rest + (amount if t >= t_step - 1e-12 else 0.0)
        e, m = ctrl.update(t, *s.args())
        exc.append(e.copy())
        tau.append(m.copy())
    return np.array(exc), np.array(tau)


def first_change(series, tol=1e-12):
    moved = np.flatnonzero(np.abs(series - series[0]) > tol)
    return int(moved[0]) if moved.size else None


LAYOUT_3D = ControllerLayout(MUSCLES_3D, DOFS_3D, MOTORS, symmetric=False,
                             gains=H1120_GAINS, nonnegative=())


@pytest.mark.parametrize("target, param, sensor, source, delay_ms", [
    ("GMAX_r", "P1.GMAX_r.KF", "F", "GMAX_r", 10),
    ("HAM_r", "P1.HAM_r.KL", "L", "HAM_r", 15),
    ("VAS_r", "P1.VAS_r.KV", "V", "VAS_r", 20),
    ("SOL_l", "P1.SOL_l.KF", "F", "SOL_l", 35),
    ("TRILH_r", "P1.TRILH_r.KL", "L", "TRILH_r", 15),
    ("DEL1_l", "P1.DEL1_l.KV", "V", "DEL1_l", 10),
    ("HAM_r", "P1.HAM_r-RF_r.KL", "L", "RF_r", 20),       # antagonist slower than mono
    ("TA_r", "P1.TA_r-GAS_r.KF", "F", "GAS_r", 35),
    ("TRIL_r", "P1.TRIL_r-BICL_r.KL", "L", "BICL_r", 10),
    ("TRILH_l", "P1.TRILH_l-BRACH_l.KF", "F", "BRACH_l", 15),
    ("GMAX_r", "P1.GMAX_r-pelvis_tilt.KP", "q", "pelvis_tilt", 40),
    ("VAS_r", "P1.VAS_r-pelvis_tilt.KV", "qd", "pelvis_tilt", 45),
    ("GAS_l", "P1.GAS_l-pelvis_tilt.KP", "q", "pelvis_tilt", 55),
    ("BRACH_r", "P1.BRACH_r-pelvis_tilt.KP", "q", "pelvis_tilt", 45),
])
def test_a_sensor_step_reaches_the_excitation_exactly_one_delay_later(
        target, param, sensor, source, delay_ms):
    lay = LAYOUT_3D
    ctrl = ReflexController(lay, zero_params(lay, **{
        f"P1__{target}__C0": 0.5, param.replace(".", "__"): 0.1}))
    names = lay.dof_names if sensor in ("q", "qd") else lay.muscles
    exc, _ = run_step(ctrl, lay, sensor, names.index(source), t_step=0.030)
    col = exc[:, lay.muscles.index(target)]
    k = first_change(col)
    assert k == 30 + delay_ms, f"{param}: first response at tick {k}"
    assert np.all(col[:k] == 0.5)
    # the other muscles do not react (no cross-talk)
    others = np.delete(exc, lay.muscles.index(target), axis=1)
    assert np.all(others == 0.01)


@pytest.mark.parametrize("dof, delay_ms", [("lumbar_extension", 35), ("thorax_extension", 30)])
def test_torso_motor_pd_delay_and_sign(dof, delay_ms):
    lay = LAYOUT_3D
    ctrl = ReflexController(lay, zero_params(lay, **{f"P1__{dof}__KP": 100.0,
                                                     f"P1__{dof}__P0": 0.0}))
    _, tau = run_step(ctrl, lay, "q", lay.dof_names.index(dof), t_step=0.02, amount=0.1)
    col = tau[:, MOTORS.index(dof)]
    assert first_change(col) == 20 + delay_ms
    assert col[-1] == pytest.approx(-10.0)          # KP·(P0 − q) = 100·(0 − 0.1)
    other = tau[:, 1 - MOTORS.index(dof)]
    assert np.all(other == 0)


def test_motor_torque_target_damping_and_limit():
    lay = ControllerLayout(["VAS_r"], ["pelvis_tilt", "lumbar_extension"],
                           ["lumbar_extension"], max_motor_torque=50.0)
    p = zero_params(lay, P1__lumbar_extension__KP=100.0, P1__lumbar_extension__KV=10.0,
                    P1__lumbar_extension__P0=-0.2)
    ctrl = ReflexController(lay, p)
    s = Sensors(lay)
    s.q[1], s.qd[1] = -0.1, 0.5
    _, tau = ctrl.update(0.0, *s.args())
    assert tau[0] == pytest.approx(100 * (-0.2 + 0.1) - 10 * 0.5)      # −15 N·m
    s.q[1] = 3.0
    ctrl.reset()
    assert ctrl.update(0.0, *s.args())[1][0] == -50.0


def test_antagonist_sign_positive_kl_from_ham_raises_vas_when_ham_lengthens():
    lay = ControllerLayout(["VAS_r", "HAM_r"], ["pelvis_tilt"], symmetric=False)
    ctrl = ReflexController(lay, zero_params(lay, **{"P1__VAS_r__C0": 0.3,
                                                     "P1__VAS_r-HAM_r__KL": 2.0}))
    exc, _ = run_step(ctrl, lay, "L", 1, t_step=0.01, n_steps=60, amount=0.1)
    vas = exc[:, 0]
    assert vas[0] == pytest.approx(0.3)                 # L = L0 = 1: no contribution
    assert vas[-1] == pytest.approx(0.3 + 2.0 * 0.1)    # HAM at 1.1 l_opt
    assert first_change(vas) == 10 + 20                 # VAS antagonist delay 20 ms
    # and a negative gain lowers it
    ctrl = ReflexController(lay, zero_params(lay, **{"P1__VAS_r__C0": 0.3,
                                                     "P1__VAS_r-HAM_r__KL": -2.0}))
    exc, _ = run_step(ctrl, lay, "L", 1, t_step=0.01, n_steps=60, amount=0.1)
    assert exc[-1, 0] == pytest.approx(0.1)


def test_vestibular_pd_signs_and_target():
    lay = ControllerLayout(["GMAX_r"], ["pelvis_tilt"], symmetric=False)
    p = zero_params(lay, P1__GMAX_r__C0=0.5, **{"P1__GMAX_r-pelvis_tilt__KP": 1.0,
                                                "P1__GMAX_r-pelvis_tilt__KV": 0.5,
                                                "P1__pelvis_tilt_r__P0": 0.1})
    ctrl = ReflexController(lay, p)
    s = Sensors(lay)
    s.q[0], s.qd[0] = 0.3, 0.2
    exc, _ = ctrl.update(0.0, *s.args())        # no history yet: the oldest sample
    assert exc[0] == pytest.approx(0.5 + 1.0 * (0.1 - 0.3) + 0.5 * (-0.2))


def test_excitation_is_clamped_to_0_01_and_1():
    lay = ControllerLayout(["VAS_r", "HAM_r"], ["pelvis_tilt"], symmetric=False)
    ctrl = ReflexController(lay, zero_params(lay, P1__VAS_r__C0=5.0, P1__HAM_r__C0=-3.0))
    exc, tau = ctrl.update(0.0, *Sensors(lay).args())
    assert exc.tolist() == [1.0, 0.01] and tau.shape == (0,)


def test_velocity_clipping_option():
    muscles = ["VAS_r"]
    for nonneg, expect in ((("V",), 0.5), ((), 0.5 - 0.2)):
        lay = ControllerLayout(muscles, ["pelvis_tilt"], symmetric=False,
                               gains=H1120_GAINS, nonnegative=nonneg)
        ctrl = ReflexController(lay, zero_params(lay, P1__VAS_r__C0=0.5, P1__VAS_r__KV=0.2))
        s = Sensors(lay)
        s.V[0] = -1.0                                # shortening
        assert ctrl.update(0.0, *s.args())[0][0] == pytest.approx(expect)
    lay = ControllerLayout(muscles, ["pelvis_tilt"], symmetric=False, nonnegative=("L",))
    ctrl = ReflexController(lay, zero_params(lay, P1__VAS_r__C0=0.5, P1__VAS_r__KL=1.0))
    s = Sensors(lay)
    s.L[0] = 0.8                                     # [L − L0] clipped to 0
    assert ctrl.update(0.0, *s.args())[0][0] == pytest.approx(0.5)


def test_state_transition_switches_parameter_sets_at_the_transition_time():
    lay = ControllerLayout(["VAS_r", "VAS_l"], ["pelvis_tilt", "lumbar_extension"],
                           ["lumbar_extension"], symmetric=True)
    p = zero_params(lay, P1__VAS__C0=0.2, P2__VAS__C0=0.7, P1__duration=0.1,
                    P1__lumbar_extension__P0=1.0, P1__lumbar_extension__KP=1.0,
                    P2__lumbar_extension__P0=-1.0, P2__lumbar_extension__KP=1.0)
    ctrl = ReflexController(lay, p)
    s = Sensors(lay)
    states, exc, tau = [], [], []
    for k in range(200):
        e, m = ctrl.update(k * DT, *s.args())
        states.append(ctrl.state)
        exc.append(e[0])
        tau.append(m[0])
    assert states.index("P2") == 100
    assert set(states[:100]) == {"P1"} and set(states[100:]) == {"P2"}
    assert exc[99] == pytest.approx(0.2) and exc[100] == pytest.approx(0.7)
    assert tau[99] == pytest.approx(1.0) and tau[100] == pytest.approx(-1.0)
    assert ctrl.schedule.starts == (0.0, 0.1)


def test_parameter_count_matches_a_hand_count_for_two_muscles_and_one_dof():
    lay = ControllerLayout(["VAS_r", "HAM_r"], ["pelvis_tilt"], symmetric=False)
    names = list(ReflexController.parameter_template(lay))
    per_state = []
    for m, other in (("VAS_r", "HAM_r"), ("HAM_r", "VAS_r")):
        per_state += [f"{m}.C0", f"{m}.KL", f"{m}.KF", f"{m}-{other}.KL",
                      f"{m}-{other}.KF", f"{m}-pelvis_tilt.KP", f"{m}-pelvis_tilt.KV"]
        if m == "VAS_r":
            per_state.append("pelvis_tilt_r.P0")
    hand = [f"{s}.{n}" for s in ("P1", "P2") for n in per_state] + ["P1.duration"]
    assert names == hand and len(names) == 2 * 15 + 1
    # symmetric: both sides of each muscle share the same 31 names, side suffix dropped
    sym = ControllerLayout(["VAS_r", "HAM_r", "VAS_l", "HAM_l"], ["pelvis_tilt"])
    sym_names = list(ReflexController.parameter_template(sym))
    assert len(sym_names) == 31 and "P1.VAS-HAM.KL" in sym_names
    assert "P1.pelvis_tilt.P0" in sym_names


@pytest.mark.parametrize("muscles, dofs, symmetric, gains, count", [
    (MUSCLES_3D, DOFS_3D, False, THESIS_GAINS, 1033),     # the thesis's number
    (MUSCLES_3D, DOFS_3D, True, THESIS_GAINS, 523),
    (MUSCLES_3D, DOFS_3D, False, H1120_GAINS, 1485),
    (MUSCLES_3D, DOFS_3D, True, H1120_GAINS, 749),
    (MUSCLES_H1120, DOFS_H1120, False, THESIS_GAINS, 345),
    (MUSCLES_H1120, DOFS_H1120, True, THESIS_GAINS, 179),
    (MUSCLES_H1120, DOFS_H1120, False, H1120_GAINS, 485),  # = RF1 + RF2 of the .par + 1
    (MUSCLES_H1120, DOFS_H1120, True, H1120_GAINS, 249),
])
def test_model_parameter_counts(muscles, dofs, symmetric, gains, count):
    lay = ControllerLayout(muscles, dofs, MOTORS, symmetric=symmetric, gains=gains)
    t = ReflexController.parameter_template(lay)
    assert len(t) == t.n_free == count
    assert sum(ReflexController.parameter_breakdown(lay).values()) == count


def test_thesis_3d_breakdown():
    lay = ControllerLayout(MUSCLES_3D, DOFS_3D, MOTORS, symmetric=False)
    assert ReflexController.parameter_breakdown(lay) == {
        "C0": 2 * 52, "monosynaptic": 2 * 52 * 2, "antagonistic": 2 * 124 * 2,
        "vestibular": 2 * 52 * 2, "pelvis target P0": 2 * 2, "motor": 2 * 6,
        "state duration": 1}


def test_symmetric_mode_shares_parameters_between_sides():
    lay = ControllerLayout(["VAS_r", "HAM_r", "VAS_l", "HAM_l"], ["pelvis_tilt"])
    ctrl = ReflexController(lay, zero_params(lay, P1__VAS__C0=0.4, P1__HAM__C0=0.6))
    exc, _ = ctrl.update(0.0, *Sensors(lay).args())
    assert exc.tolist() == pytest.approx([0.4, 0.6, 0.4, 0.6])


def test_per_side_limbs_keep_the_arms_per_side_and_share_the_legs():
    lay = ControllerLayout(["VAS_r", "VAS_l", "DEL1_r", "DEL1_l", "PECM1_r", "PECM1_l"],
                           ["pelvis_tilt"], per_side_limbs=("upper",))
    names = set(ReflexController.parameter_template(lay).names)
    assert {"P1.VAS.C0", "P1.DEL1_r.C0", "P1.DEL1_l.C0", "P1.DEL1_r-PECM1_r.KL",
            "P1.PECM1_l-DEL1_l.KL"} <= names
    assert not any(n.startswith(("P1.VAS_r", "P1.DEL1.", "P1.DEL1-")) for n in names)
    ctrl = ReflexController(lay, zero_params(lay, P1__VAS__C0=0.4, P1__DEL1_r__C0=0.2,
                                             P1__DEL1_l__C0=0.7))
    exc, _ = ctrl.update(0.0, *Sensors(lay).args())
    assert exc.tolist() == pytest.approx([0.4, 0.4, 0.2, 0.7, 0.01, 0.01])


def test_missing_parameter_raises_key_error_naming_it():
    lay = ControllerLayout(["VAS_r", "HAM_r"], ["pelvis_tilt"], symmetric=False)
    p = zero_params(lay)
    del p["P2.HAM_r-VAS_r.KF"]
    with pytest.raises(KeyError, match=r"P2\.HAM_r-VAS_r\.KF"):
        ReflexController(lay, p)


def test_template_is_a_valid_parameter_mapping_with_priors():
    lay = ControllerLayout(MUSCLES_H1120, DOFS_H1120, MOTORS)
    t = ReflexController.parameter_template(lay)
    assert isinstance(t, ParameterSet)
    assert np.all(t.min <= t.mean) and np.all(t.mean <= t.max) and np.all(t.std > 0)
    assert t.spec("P1.lumbar_extension.KP").max == 500
    ctrl = ReflexController(lay, t)               # a template is itself a Mapping
    e, m = ctrl.update(0.0, *Sensors(lay).args())
    assert e.shape == (20,) and m.shape == (2,)
    custom = ControllerLayout(MUSCLES_H1120, DOFS_H1120, MOTORS, priors={"C0": "~0.3<0,1>"})
    assert ReflexController.parameter_template(custom)["P1.VAS.C0"] == 0.3


def test_hold_between_control_ticks_and_missed_ticks():
    lay = ControllerLayout(["VAS_r"], ["pelvis_tilt"], symmetric=False, control_step=0.005)
    ctrl = ReflexController(lay, zero_params(lay, P1__VAS_r__C0=0.1, P1__VAS_r__KF=1.0))
    s = Sensors(lay)
    e0, _ = ctrl.update(0.0, *s.args())
    s.F[0] = 0.5
    e1, _ = ctrl.update(0.002, *s.args())          # between ticks: held
    assert e1 is e0
    for t in (0.005, 0.010, 0.015):                # VAS mono delay 20 ms = 4 ticks
        assert ctrl.update(t, *s.args())[0][0] == pytest.approx(0.1)
    ctrl.update(0.030, *s.args())                  # skips ticks 0.020, 0.025 (held)
    assert ctrl.buffer.n_samples == 7
    assert ctrl.update(0.035, *s.args())[0][0] == pytest.approx(0.6)
    with pytest.raises(ValueError, match="reset"):
        ctrl.update(0.0, *s.args())


def test_reset_forgets_history():
    lay = ControllerLayout(["VAS_r"], ["pelvis_tilt"], symmetric=False)
    ctrl = ReflexController(lay, zero_params(lay, P1__VAS_r__KF=1.0))
    s = Sensors(lay)
    s.F[0] = 0.7
    for k in range(50):
        ctrl.update(k * DT, *s.args())
    ctrl.reset()
    s.F[0] = 0.2
    assert ctrl.update(0.0, *s.args())[0][0] == pytest.approx(0.2)


def test_set_parameters_reuses_the_wiring():
    lay = ControllerLayout(["VAS_r"], ["pelvis_tilt"], symmetric=False)
    ctrl = ReflexController(lay, zero_params(lay, P1__VAS_r__C0=0.2))
    ctrl.set_parameters(zero_params(lay, P1__VAS_r__C0=0.3))
    ctrl.reset()
    assert ctrl.update(0.0, *Sensors(lay).args())[0][0] == pytest.approx(0.3)


def test_describe_lists_delays():
    lay = ControllerLayout(MUSCLES_H1120, DOFS_H1120, MOTORS, symmetric=False)
    ctrl = ReflexController(lay, ReflexController.parameter_template(lay))
    d = {name: (sensor, delay) for name, sensor, delay in ctrl.describe()}
    assert d["P1.HAM_r.KL"] == ("L", pytest.approx(0.015))
    assert d["P2.HAM_r-VAS_r.KF"] == ("F", pytest.approx(0.020))
    assert d["P1.TA_l-pelvis_tilt.KV"] == ("QD", pytest.approx(0.055))
    assert d["P1.thorax_extension.KP"] == ("Q", pytest.approx(0.030))


@pytest.mark.parametrize("kwargs, match", [
    (dict(muscles=["FOO_r"]), "FOO"),
    (dict(dof_names=["hip_r"]), "pelvis_tilt"),
    (dict(motor_dofs=["lumbar_extension"]), "lumbar_extension"),
    (dict(muscles=["VAS_r", "VAS_r"]), "duplicate"),
    (dict(nonnegative=("X",)), "nonnegative"),
    (dict(priors={"KL": "~1"}), "priors"),
    (dict(per_side_limbs=("arms",)), "per_side_limbs"),
    (dict(per_side_limbs=("upper",), symmetric=False), "needs symmetric"),
])
def test_layout_validation(kwargs, match):
    args = dict(muscles=["VAS_r"], dof_names=["pelvis_tilt"])
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        ControllerLayout(**args)
    with pytest.raises(ValueError):
        ReflexGains(mono=("KQ",))


_HERE = os.path.dirname(os.path.abspath(__file__))
REAL_PAR = sorted(glob.glob(os.path.join(_HERE, "..", "shared", "models",
                                         "scone_h1120_sit_to_walk", "data", "init_files",
                                         "NormalSeat.par"))
                  + glob.glob(os.path.join(_HERE, "..", "..", "shared", "models",
                                           "scone_h1120_sit_to_walk", "data", "init_files",
                                           "NormalSeat.par")))


@pytest.mark.skipif(not REAL_PAR, reason="shared SCONE models not present")
def test_h1120_names_match_the_real_scone_par_file():
    """With H1120 muscle names, states RF1/RF2 and H1120_GAINS, every muscle reflex
    parameter is one the sit-to-walk study's SCONE setup optimized, and vice versa."""
    h1120 = ["iliacus", "psoas", "glut_max", "hamstrings", "bifemsh", "rect_fem", "vasti",
             "gastroc", "soleus", "tib_ant"]
    lay = ControllerLayout([f"{m}_{s}" for s in "rl" for m in h1120], DOFS_H1120, MOTORS,
                           symmetric=False, gains=H1120_GAINS, states=("RF1", "RF2"))
    ours = {n for n in ReflexController.parameter_template(lay)
            if "extension" not in n and "duration" not in n}
    par = ParameterSet.read_par(REAL_PAR[0])
    theirs = {n for n in par if n.startswith(("RF1.", "RF2.")) and "torso_joints" not in n}
    assert ours == theirs and len(ours) == 2 * 236
    template = ReflexController.parameter_template(lay)
    template.apply_init(par)
    ctrl = ReflexController(lay, template)
    e, _ = ctrl.update(0.0, *Sensors(lay).args())
    assert np.all((e >= 0.01) & (e <= 1))


def test_limb_group_lists_are_table1s_rows():
    from stsbio.control.pathways import LOWER_LIMB_GROUPS, UPPER_LIMB_GROUPS
    assert LOWER_LIMB_GROUPS + UPPER_LIMB_GROUPS == tuple(GROUPS_3D)
    assert len(LOWER_LIMB_GROUPS) == 12 and len(UPPER_LIMB_GROUPS) == 14
    assert UPPER_LIMB_GROUPS[0] == "CORB" and "VAS" in LOWER_LIMB_GROUPS
