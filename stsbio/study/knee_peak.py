"""The knee load at its peak: when it comes, and what the knee's muscles and the body do then.

A lower peak knee load needs either less co-contraction (flexors pulling against the
extensors) or a smaller net knee moment at that instant (a slower rise, or the mass centre
further over the feet when the seat is left).  :func:`knee_peak` measures both on a
replayed solution, at the sample where the larger knee's load (the reaction of all forces
on the tibia, :class:`~stsbio.measures.JointLoad`) peaks, from movement onset on:

* the knee flexion (deg, Rajagopal2016 sign: flexion positive);
* the muscles' knee moment on that side (N·m): the sum of tendon force times moment arm
  over the extensors (``extensor_moment_Nm`` > 0) and over the flexors
  (``flexor_moment_Nm`` <= 0), and their sum, per kg of body mass too;
* the vasti's force (BW) and the force they would need to make the net moment alone, with
  no flexor against them (``vasti_alone_bw`` = net moment / their moment arm, in BW), and
  the flexors' pull (``flexor_force_bw``: the tendon forces of the muscles with a flexing
  moment arm, summed), which loads the knee itself besides the vasti's extra force;
* where the body is: the mass centre's fore-aft distance ahead of the rearmost foot
  contact sphere (the heels; m, negative behind them), the knee joint centre's ahead of
  that foot's centre of pressure (the spheres' centres weighted by their vertical contact
  forces), and the fore-aft ground reaction force of both feet (BW, negative pointing
  backwards: the feet braking the body's forward motion);
* the arms' push-off force then (both arms' hand and forearm forces on the chair and the
  legs, BW, as :func:`stsbio.study.analysis.push_off_forces`): AP's and TP's unloading
  through the arms can only act while they push.

The MCFB1 knee angle is negative in flexion, so its knee extensors have positive moment
arms; the extensor/flexor split is by the sign of each moment arm at that pose.

>>> from stsbio.study import load_study
>>> from stsbio.study.analysis import analyze
>>> from stsbio.study.replay import find_solution, replay
>>> c = next(c for c in load_study("sts3d").conditions if c.key == "TP_unloaded")
>>> a = analyze(replay(c, find_solution(c.solution)))           # doctest: +SKIP
>>> print(knee_peak(a.replay, a.events.start).describe())       # doctest: +SKIP
6.55 BW (l) at 1.180 s, knee 84 deg: muscles' knee moment 83 N m (109 extensors, -26 ...
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["KneePeak", "knee_peak", "knee_centre", "measure_knee_peaks", "knee_peak_frame",
           "knee_peak_html", "VASTI"]

#: the knee extensor group whose force :class:`KneePeak` reports (MCFB1, H1120)
VASTI = "VAS"


@dataclass(frozen=True)
class KneePeak:
    time_s: float
    side: str                       # "r" or "l": the knee whose load peaks
    load_bw: float
    knee_flexion_deg: float
    extensor_moment_Nm: float
    flexor_moment_Nm: float
    net_moment_Nm: float
    net_moment_Nm_per_kg: float
    vasti_force_bw: float
    vasti_alone_bw: float
    flexor_force_bw: float          # the knee flexors' pull (tendon forces summed), BW
    com_ahead_of_heels_m: float
    knee_ahead_of_cop_m: float
    grf_fore_aft_bw: float
    push_off_bw: float

    def describe(self) -> str:
        return (f"{self.load_bw:.2f} BW ({self.side}) at {self.time_s:.3f} s, knee "
                f"{self.knee_flexion_deg:.0f} deg: muscles' knee moment {self.net_moment_Nm:.0f}"
                f" N m ({self.extensor_moment_Nm:.0f} extensors, {self.flexor_moment_Nm:.0f}"
                f" flexors); vasti {self.vasti_force_bw:.2f} BW ({self.vasti_alone_bw:.2f} for"
                f" the net moment alone), flexors {self.flexor_force_bw:.2f} BW; mass centre"
                f" {100 * self.com_ahead_of_heels_m:+.1f} cm"
                f" ahead of the heels, knee {100 * self.knee_ahead_of_cop_m:+.1f} cm ahead of the"
                f" centre of pressure, fore-aft GRF {self.grf_fore_aft_bw:+.2f} BW, push-off"
                f" {self.push_off_bw:.2f} BW")


def knee_peak(rp, start_time: float = 0.0) -> KneePeak:
    """The knee load's peak of replay ``rp`` (:class:`~stsbio.study.replay.Replay`) at or
    after ``start_time`` (s), and the knee's muscle moments and the mass centre then.
    The knees are the joints ``knee_r`` and ``knee_l`` (their coordinates ``knee_angle_*``)."""
    from ..kinematics import center_of_mass
    from ..measures import JointLoad
    from ..paths import moment_arms
    rec, model = rp.evaluation.record, rp.model
    kt, kf = JointLoad(joints=("knee_r", "knee_l")).load_bw(rec)
    after = kt >= start_time
    if not after.any():
        raise ValueError(f"no knee load sampled from {start_time:.3f} s on")
    k = np.flatnonzero(after)[int(np.argmax(kf[after].max(axis=1)))]
    side = "rl"[int(np.argmax(kf[k]))]
    i = min(int(np.searchsorted(rec.t, kt[k] - 1e-12)), rec.t.size - 1)
    st = model.make_state()
    st.q = np.asarray(rec.q[i], dtype=float)
    knee = model.coordinate(f"knee_angle_{side}")
    arms = moment_arms(model, st)[:, knee]
    moment = arms * rec.force[i]
    bw, names = rec.body_weight, list(model.muscle_names)
    net = float(moment.sum())
    vas = f"{VASTI}_{side}"
    if vas in names and arms[names.index(vas)] > 0:
        vf = float(rec.force[i, names.index(vas)]) / bw
        alone = net / float(arms[names.index(vas)]) / bw
    else:
        vf = alone = math.nan
    feet = _foot_spheres(model, st)
    heels = min(p[0] for p in feet.values())
    return KneePeak(
        time_s=float(kt[k]), side=side, load_bw=float(kf[k].max()),
        knee_flexion_deg=_flexion_deg(side, float(st.q[knee])),
        extensor_moment_Nm=float(moment[moment > 0].sum()),
        flexor_moment_Nm=float(moment[moment < 0].sum()),
        net_moment_Nm=net, net_moment_Nm_per_kg=net / rec.body_mass,
        vasti_force_bw=vf, vasti_alone_bw=alone,
        flexor_force_bw=float(rec.force[i][arms < 0].sum()) / bw,
        com_ahead_of_heels_m=float(center_of_mass(model, st)[0] - heels),
        knee_ahead_of_cop_m=knee_centre(model, st, side)[0]
        - _centre_of_pressure_x(feet, rec, i, side),
        grf_fore_aft_bw=float(rec.grf[i, 0]) / bw,
        push_off_bw=_push_off_bw(rp.evaluation.trajectory, i, bw))


def _flexion_deg(side: str, q: float) -> float:
    """The knee angle in Rajagopal2016's sign (flexion positive), as the report's angles."""
    from .analysis import _NEGATED
    return -math.degrees(q) if f"knee_angle_{side}" in _NEGATED else math.degrees(q)


def _push_off_bw(trajectory, i: int, bw: float) -> float:
    from .analysis import push_off_forces
    return sum(float(np.linalg.norm(f[i])) for f in push_off_forces(trajectory).values()) / bw


def knee_centre(model, state, side: str) -> np.ndarray:
    """Ground position (3,) of joint ``knee_<side>``'s centre (its child frame's origin)."""
    from ..kinematics import station_positions
    joint = next((j for j in model.spec.joints if j.name == f"knee_{side}"), None)
    if joint is None:
        raise ValueError(f"the model has no joint knee_{side}")
    return station_positions(model, state, joint.child_body,
                             np.asarray(joint.child_offset.translation, float))[0]


def _foot_spheres(model, state) -> dict:
    """Ground positions of the spheres of the ``ground*`` contacts (both feet;
    :func:`stsbio.measures.balance.contact_spheres`), by sphere name."""
    from ..kinematics import station_positions
    from ..measures.balance import contact_spheres
    used = contact_spheres(model, "ground")
    if not used:
        raise ValueError("the model has no sphere in a 'ground*' contact")
    pos = station_positions(model, state, [g.body for g in used], [g.location for g in used])
    return dict(zip((g.name for g in used), pos))


def _centre_of_pressure_x(pos: dict, rec, i: int, side: str) -> float:
    """Fore-aft centre of pressure of foot ``side`` at sample ``i``: the centres of its
    contact spheres in the ``ground_<side>`` contacts weighted by their vertical forces
    (``pos``: sphere name -> ground position, :func:`_foot_spheres`)."""
    num = den = 0.0
    for name, f in rec.contact_detail.items():
        if name.startswith(f"ground_{side}."):
            for g in name.split(".")[1:]:
                if g in pos:
                    num += pos[g][0] * f[i, 1]
                    den += f[i, 1]
    return num / den if den > 0 else math.nan


_COLUMNS = (("load_bw", "knee load BW", "{:.2f}"), ("time_s", "at s", "{:.3f}"),
            ("knee_flexion_deg", "knee flexion deg", "{:.0f}"),
            ("extensor_moment_Nm", "extensors N m", "{:.0f}"),
            ("flexor_moment_Nm", "flexors N m", "{:.0f}"),
            ("net_moment_Nm_per_kg", "net N m/kg", "{:.2f}"),
            ("vasti_force_bw", "vasti BW", "{:.2f}"),
            ("vasti_alone_bw", "vasti alone BW", "{:.2f}"),
            ("flexor_force_bw", "flexors BW", "{:.2f}"),
            ("com_ahead_of_heels_m", "mass centre ahead of heels m", "{:+.3f}"),
            ("knee_ahead_of_cop_m", "knee ahead of centre of pressure m", "{:+.3f}"),
            ("grf_fore_aft_bw", "fore-aft GRF BW", "{:+.2f}"),
            ("push_off_bw", "push-off BW", "{:.2f}"))


def knee_peak_frame(peaks: dict):
    """One row per measured solution (``peaks``: key -> :class:`KneePeak`; the reasons of
    those not measured are skipped), for knee_peak.csv."""
    import pandas as pd
    from dataclasses import asdict, fields
    return pd.DataFrame([dict(solution=k, **asdict(p)) for k, p in peaks.items()
                         if isinstance(p, KneePeak)],
                        columns=["solution"] + [f.name for f in fields(KneePeak)])


def knee_peak_html(peaks: dict, seat_off: dict) -> str:
    """The report's table: per solution, its knee load peak and what makes it (``peaks``:
    key -> :class:`KneePeak`, or the reason it could not be measured, a string;
    ``seat_off``: key -> seat-off time, s, shown beside the peak's time)."""
    import html
    head = "".join(f"<th>{html.escape(h)}</th>" for _, h, _ in _COLUMNS)
    rows = []
    for k, p in peaks.items():
        if isinstance(p, str):
            rows.append(f"<tr class='missing'><td>{html.escape(k)}</td>"
                        f"<td colspan='{len(_COLUMNS)}'>not measured: {html.escape(p)}</td></tr>")
            continue
        cells = [f.format(getattr(p, n)) for n, _, f in _COLUMNS]
        so = seat_off.get(k, math.nan)
        cells[1] += f" (seat-off {so:.3f})" if math.isfinite(so) else ""
        rows.append(f"<tr><td>{html.escape(k)} ({p.side})</td>"
                    + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    return (f"<table><tr><th>solution (knee)</th>{head}</tr>{''.join(rows)}</table>"
            "<p>At the instant the larger knee's load peaks: the muscles' moment about that "
            "knee (tendon force times moment arm, extensors positive, flexors negative, net "
            "per kg of body mass), the vasti's force and the force they would need to make "
            "the net moment with no flexor pulling against them, the mass centre's distance "
            "ahead of the rearmost foot contact sphere, the knee's ahead of that foot's centre "
            "of pressure, the fore-aft ground reaction force (negative: backwards) and the "
            "arms' push-off force. A lower peak needs less co-contraction (vasti less above "
            "their force alone) or a smaller net moment then (stsbio.study.knee_peak; "
            "<a href='knee_peak.csv'>knee_peak.csv</a>).</p>")


def measure_knee_peaks(analyses: dict) -> dict:
    """:func:`knee_peak` of every analysis whose replay sampled knee loads, from its
    movement onset: key -> :class:`KneePeak`, or the reason it failed (a string: the
    report shows it, it does not stop the report)."""
    out = {}
    for k, a in analyses.items():
        if not a.replay.evaluation.record.joint_load:
            continue
        try:
            out[k] = knee_peak(a.replay, a.events.start)
        except (ValueError, KeyError, IndexError) as err:
            out[k] = f"{type(err).__name__}: {err}"
    return out
