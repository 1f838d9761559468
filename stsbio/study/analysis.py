"""What the report shows of one replayed solution: rise events, time-normalized curves,
OpenSim-convention joint angles and the Table 3 numbers.

Conventions (stated in the report):

* Angles are converted to OpenSim's Rajagopal2016 signs: hip and knee flexion, ankle
  dorsiflexion, shoulder (arm) and elbow flexion positive.  The H1120/MCFB1 knee is
  negative in flexion (its pin rotates the tibia forward for positive angles), so
  ``knee_angle`` is negated; every other coordinate already matches.
* The rise (0-100 %) runs from movement onset to the end of the rise
  (:func:`stsbio.timenorm.detect_rises`: pelvis height, hip flexion as the lean, the seat's
  vertical force for seat-off).
* Metabolic energy: Wang2012, basal included, "over the duration of the STS motion"
  (thesis 3.6), its work term SCONE's (the fibers' active force, :data:`TABLE3_WORK_FORCE`;
  the optimizations' Wang2012 measures keep the tendon force their fitness was recorded
  with).  A simulated motion starts at the initial position, at rest, with the
  controller in its first state (thesis 3.3; Figure 2's first frame is that position), so
  ``metabolic_energy_J`` runs from the simulation's start (``motion_start_s``) to the end of
  the rise.  ``metabolic_energy_rise_J`` is the same from the detected movement onset, the
  window the figures normalize (onset detection is built for recordings, which have no
  initial instant; in a simulation it can land on a second lean and leave out a first one:
  AS_low and AP_low rock the trunk forward and back before the lean it finds).
  ``metabolic_energy_sim_J`` is over the whole simulation (what the optimization's Wang2012
  measure integrates, standing included).  Peaks of the GRF, push-off force and
  knee load are taken from movement onset to the end of the simulation (the first
  instants, where the model settles onto the chair, are left out).
* Forces (GRF, push-off, armrest, arms on the legs) are low-pass filtered at 20 Hz
  (``force_filter``) before their peaks and curves are taken; ``peak_grf_raw_bw`` keeps the
  unfiltered GRF peak.
* Push-off force of an arm: the magnitude of the vector sum of its hand and forearm contact
  forces on the chair or the legs (its contacts with the trunk, where AC's crossed arms
  rest, are not push-off); ``push_off`` is both arms' sum, as Figure 7 (dual-sided).
  ``peak_armrest_r/l_bw``: the peak of the armrest contacts alone, which AP's "uses the
  hands" reads (an AP rise whose forearms drop onto the thighs does not push off the armrests),
  and ``peak_armrest_bw`` both arms' sum, AP's push-off in Table 3 (the thesis measured AP's
  at the armrests).  ``peak_arm_on_legs_r/l_bw``: the arms' contacts with the legs alone
  (AP must keep off them: leaning on the thighs is TP).
* Lumbar extension moment: everything actuating lumbar_extension: the lumbar motor's torque
  plus each muscle's tendon force times its moment arm (coordinate limit forces, which
  act only near the range ends, are not included).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import pandas as pd

from ..measures.loads import FORCE_CUTOFF_HZ, force_filter
from ..measures.record import contact_selected
from ..timenorm import RiseEvents, detect_rises, percent_grid, time_normalize

__all__ = ["Analysis", "analyze", "rajagopal_angles", "KINEMATICS_COLUMNS", "push_off_forces",
           "force_filter", "FORCE_CUTOFF_HZ", "TABLE3_WORK_FORCE"]

#: the Wang2012 work term of Table 3's energies (and the energy split's): SCONE's, with the
#: fibers' active force, as the thesis measured (stsbio.measures.wang2012)
TABLE3_WORK_FORCE = "active"
#: the columns every kinematics CSV has (NaN where the model lacks the coordinate)
KINEMATICS_COLUMNS = ("pelvis_tilt", "lumbar_extension", "hip_flexion_r", "knee_angle_r",
                      "ankle_angle_r", "arm_flex_r", "elbow_flex_r")
_EXTRA_COLUMNS = ("thorax_extension", "hip_flexion_l", "knee_angle_l", "ankle_angle_l",
                  "hip_adduction_r", "arm_add_r", "arm_rot_r", "arm_flex_l", "arm_add_l",
                  "arm_rot_l", "elbow_flex_l")
#: coordinates whose sign is flipped to Rajagopal2016's (flexion positive)
_NEGATED = ("knee_angle_r", "knee_angle_l")


@dataclass
class Analysis:
    replay: object
    events: RiseEvents
    rise_detected: bool
    time_angles: pd.DataFrame         # time-indexed, degrees, Rajagopal2016 signs
    normalized: pd.DataFrame          # percent-indexed curves (see analyze)
    metrics: dict = field(default_factory=dict)

    @property
    def key(self) -> str:
        return self.replay.condition.key

    def percent_of(self, t: Optional[float]) -> float:
        if t is None or not math.isfinite(t):
            return math.nan
        return 100.0 * (t - self.events.start) / self.events.duration


def rajagopal_angles(model, t: np.ndarray, q: np.ndarray) -> pd.DataFrame:
    """Joint angles (deg) in Rajagopal2016's signs; the required columns always present."""
    names = list(model.coordinate_names)
    cols = {}
    for c in KINEMATICS_COLUMNS + _EXTRA_COLUMNS:
        if c in names:
            v = np.degrees(q[:, names.index(c)])
            cols[c] = -v if c in _NEGATED else v
        elif c in KINEMATICS_COLUMNS:
            cols[c] = np.full(t.size, np.nan)
    return pd.DataFrame(cols, index=pd.Index(t, name="time"))


def _contact_sum(tr, prefixes, exclude_env=()) -> np.ndarray:
    out = np.zeros((len(tr), 3))
    for ch in tr.channels:
        if not ch.endswith(".force_x"):
            continue
        name = ch[:-len(".force_x")]
        if contact_selected(name, prefixes, exclude_env):
            out += tr.get([f"{name}.force_{x}" for x in "xyz"])
    return out


def push_off_forces(tr) -> dict:
    """Per arm (N): the hand/forearm contact force vectors on chair and legs, (k, 3)."""
    return {s: _contact_sum(tr, (f"armrest_{s}", f"arm_body_{s}"), exclude_env=("torso",))
            for s in "rl"}


def _events(rec, angles, seat_fy):
    h = rec.pelvis_height
    t = rec.t
    ok = np.isfinite(h)
    lean = angles["hip_flexion_r"].to_numpy()
    try:
        if ok.all() and t.size > 10:
            rises = detect_rises(t, h, lean_angle=lean if np.isfinite(lean).all() else None,
                                 seat_force=seat_fy)
            if rises:
                r = rises[0]
                # seat-off for good: the seat force stays below 10 N from then on (a model
                # bouncing on the seat drops below it earlier, which detect_rises takes)
                on = np.flatnonzero(seat_fy >= 10.0)
                if on.size and on[-1] + 1 < t.size:
                    so = float(t[on[-1] + 1])
                    r = RiseEvents(r.start, min(max(so, r.start), r.end), r.end, "seat_force")
                return r, True
    except ValueError:
        pass
    return RiseEvents(float(t[0]), math.nan, float(t[-1]), "none"), False


def _lumbar_moment(model, rec, times: np.ndarray) -> np.ndarray:
    from ..paths import moment_arms
    from ..spec import CoordinateActuatorSpec
    names = list(model.coordinate_names)
    if "lumbar_extension" not in names:
        return np.full(times.size, np.nan)
    j = names.index("lumbar_extension")
    acts = list(getattr(model, "actuator_names", ()))
    coord_of = {f.name: f.coordinate for f in model.spec.forces
                if isinstance(f, CoordinateActuatorSpec)}
    motor = np.zeros(rec.t.size)
    for k, a in enumerate(acts):
        if coord_of.get(a) == "lumbar_extension":
            motor = motor + rec.motor_torque[:, k]
    out = np.empty(times.size)
    st = model.make_state()
    for i, ti in enumerate(times):
        q = np.array([np.interp(ti, rec.t, rec.q[:, c]) for c in range(rec.q.shape[1])])
        st.q = q
        f = np.array([np.interp(ti, rec.t, rec.force[:, m]) for m in range(rec.force.shape[1])])
        out[i] = float(np.interp(ti, rec.t, motor) + moment_arms(model, st)[:, j] @ f)
    return out


def analyze(rp) -> Analysis:
    """Events, curves and numbers of one :class:`~stsbio.study.replay.Replay`."""
    from ..measures import JointLoad, Wang2012
    ev, rec, model = rp.evaluation, rp.evaluation.record, rp.model
    tr = ev.trajectory
    t = rec.t
    bw = rec.body_weight
    angles = rajagopal_angles(model, t, rec.q)
    seat = rec.contact.get("seat", np.zeros((t.size, 3)))[:, 1]
    events, detected = _events(rec, angles, seat)
    push = push_off_forces(tr)
    push_mag = {s: np.linalg.norm(push[s], axis=1) / bw for s in "rl"}
    armrest = {s: np.linalg.norm(_contact_sum(tr, (f"armrest_{s}",)), axis=1) / bw
               for s in "rl"}
    on_legs = {s: np.linalg.norm(_contact_sum(tr, (f"arm_body_{s}",), exclude_env=("torso",)),
                                 axis=1) / bw for s in "rl"}
    grf_raw = rec.grf[:, 1] / bw
    grf_y = force_filter(t, grf_raw)
    push_mag = {k: force_filter(t, v) for k, v in push_mag.items()}
    armrest = {k: force_filter(t, v) for k, v in armrest.items()}
    on_legs = {k: force_filter(t, v) for k, v in on_legs.items()}

    grid_t = np.linspace(events.start, events.end, 101)
    cols = {c: time_normalize(t, angles[c].to_numpy(), events.start, events.end)
            for c in angles.columns}
    for m_i, m in enumerate(model.muscle_names):
        cols[f"{m}.activation"] = time_normalize(t, rec.activation[:, m_i], events.start,
                                                 events.end)
    for name, y in (("grf_y_bw", grf_y), ("seat_y_bw", seat / bw),
                    ("push_off_r_bw", push_mag["r"]), ("push_off_l_bw", push_mag["l"]),
                    ("push_off_bw", push_mag["r"] + push_mag["l"]),
                    ("pelvis_height_m", rec.pelvis_height)):
        cols[name] = time_normalize(t, np.nan_to_num(y), events.start, events.end)
    knee = JointLoad(joints=("knee_r", "knee_l"))
    kt, kf = knee.load_bw(rec) if rec.joint_load else (np.zeros(0), np.zeros((0, 2)))
    cols["knee_load_bw"] = (np.interp(grid_t, kt, kf.max(axis=1)) if kt.size > 1
                            else np.full(101, np.nan))
    cols["lumbar_moment_Nm"] = _lumbar_moment(model, rec, grid_t)
    normalized = pd.DataFrame(cols, index=pd.Index(percent_grid(), name="percent"))

    after = t >= events.start
    k_after = kt >= events.start
    metrics = {
        "metabolic_energy_J": (Wang2012(start_time=float(t[0]), stop_time=events.end,
                                        work_force=TABLE3_WORK_FORCE).breakdown(rec)["total"]),
        "metabolic_energy_rise_J": (Wang2012(start_time=events.start, stop_time=events.end,
                                             work_force=TABLE3_WORK_FORCE)
                                    .breakdown(rec)["total"]),
        "metabolic_energy_sim_J": Wang2012(work_force=TABLE3_WORK_FORCE).breakdown(rec)["total"],
        "peak_push_off_bw": float(np.max(push_mag["r"][after] + push_mag["l"][after])),
        "peak_push_off_r_bw": float(np.max(push_mag["r"][after])),
        "peak_push_off_l_bw": float(np.max(push_mag["l"][after])),
        "peak_armrest_r_bw": float(np.max(armrest["r"][after])),
        "peak_armrest_l_bw": float(np.max(armrest["l"][after])),
        "peak_armrest_bw": float(np.max(armrest["r"][after] + armrest["l"][after])),
        "peak_arm_on_legs_r_bw": float(np.max(on_legs["r"][after])),
        "peak_arm_on_legs_l_bw": float(np.max(on_legs["l"][after])),
        "peak_knee_load_bw": float(kf[k_after].max()) if k_after.any() else math.nan,
        "peak_grf_bw": float(np.max(grf_y[after])),
        "peak_grf_raw_bw": float(np.max(grf_raw[after])),
        "peak_lumbar_moment_Nm": float(np.nanmax(cols["lumbar_moment_Nm"])),
        "peak_GMAX_r_activation": _peak(cols, "GMAX_r.activation"),
        "peak_VAS_r_activation": _peak(cols, "VAS_r.activation"),
        "motion_start_s": float(t[0]), "rise_start_s": events.start,
        "seat_off_s": events.seat_off, "rise_end_s": events.end,
        "state_transition_s": rp.state_transition if rp.state_transition is not None
        else math.nan,
        "fitness": ev.fitness, "end_time_s": ev.end_time, "status": ev.status,
        "body_mass_kg": rec.body_mass,
    }
    return Analysis(rp, events, detected, angles, normalized, metrics)


def _peak(cols, name) -> float:
    return float(np.nanmax(cols[name])) if name in cols else math.nan
