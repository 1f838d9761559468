"""Acceptance checks of issue 7, per solution and across conditions.

Each check is a :class:`Check`: ``passed`` True / False, or None when it cannot be judged
(a condition missing, a model without arms); ``value`` says what was measured.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .convergence import search_state
from .horizon import past_window

__all__ = ["Check", "solution_checks", "study_checks", "STAND_HEIGHT", "PUSH_OFF_METRIC"]

STAND_HEIGHT = 0.88          # m, pelvis, from STAND_FROM to the end
STAND_FROM = 1.5             # s
PUSH_OFF_MIN = 0.05          # BW per arm (AP, TP)
GRF_RANGE = (1.0, 1.8)       # BW
ENERGY_RANGE = (500.0, 2000.0)  # J per rise
#: a flight: the vertical GRF below FLIGHT_BW for at least FLIGHT_MIN s (a hop; contact
#: chatter lifts a foot for a sample or two, 2.5 ms in the shipped rises)
FLIGHT_BW, FLIGHT_MIN = 0.01, 0.010
SHOULDER_FLEX_MIN = 10.0     # deg of arm_flex gained during the rise (AS)
CROSSED_HALF_RANGE = 15.0    # deg around the seated arm angles (AC)
NO_SUPPORT = ("AC", "AS")    # strategies whose arms must not push on the legs or chair
#: the push-off of the strategies that push (metric prefix, where): AP pushes off the
#: armrests (the thesis measured it there), TP off the thighs (its chair has no armrests)
PUSH_OFF_METRIC = {"AP": ("peak_armrest", "on the armrests"), "TP": ("peak_push_off", "push-off")}
KNEE_UNLOAD = 0.20           # at least 20 % less peak knee load when unloaded
UPRIGHT_MAX = 30.0           # deg from upright at the end (OpenCap STS1 stands at about -15)
TRUNK_CHAIN = ("pelvis_tilt", "lumbar_extension", "thorax_extension")


@dataclass(frozen=True)
class Check:
    name: str
    requirement: str
    passed: Optional[bool]
    value: str
    informational: bool = False   # shown beside the checks, never judged (passed None)

    @property
    def label(self) -> str:
        if self.informational:
            return "info"
        return {True: "pass", False: "FAIL", None: "n/a"}[self.passed]


def _seat_top(model) -> Optional[tuple]:
    for g in model.spec.contact_geometry:
        if g.name == "chair_seat":
            hx, hy = g.half_dimensions[0], g.half_dimensions[1]
            return g.location[1] + hy, g.location[0] - hx, g.location[0] + hx
    return None


def _butt_clearance(model, rec) -> float:
    """Least height (m) of the butt sphere's centre (or the pelvis mass centre) above the
    seat's top while it is over the seat; +inf when it never is."""
    seat = _seat_top(model)
    if seat is None:
        return math.inf
    top, x0, x1 = seat
    spheres = [g for g in model.spec.contact_geometry if g.name == "butt"]
    body = spheres[0].body if spheres else "pelvis"
    point = spheres[0].location if spheres else model.spec.body("pelvis").mass_center
    idx = np.array([model.body_index(body)], dtype=np.int32)
    pt = np.ascontiguousarray(np.reshape(point, (1, 3)), dtype=float)
    out, least = np.empty((1, 3)), math.inf
    step = max(1, rec.t.size // 300)
    for i in range(0, rec.t.size, step):
        if np.isfinite(rec.q[i]).all():
            model._sys.station_positions(np.ascontiguousarray(rec.q[i]), idx, pt, out)
            if x0 <= out[0, 0] <= x1:
                least = min(least, out[0, 1] - top)
    return least


def _longest_flight(rec) -> float:
    """The longest time (s) the vertical ground reaction force stays below FLIGHT_BW."""
    from ..measures.loads import longest_below
    return longest_below(rec.t, rec.grf[:, 1] / rec.body_weight, FLIGHT_BW)


def _recorded_fitness(sol) -> Optional[float]:
    import json
    try:
        info = json.loads((sol.folder / "best_measures.json").read_text())
        return float(info["fitness"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def solution_checks(a, past: bool = True) -> list:
    """The per-solution checks of one :class:`~stsbio.study.analysis.Analysis`; ``past``:
    add the informational :func:`~stsbio.study.horizon.past_window` line (one more
    simulation, 1 s longer)."""
    rp, m = a.replay, a.metrics
    ev, rec, model = rp.evaluation, rp.evaluation.record, rp.model
    sim = rp.setup.scenario["simulation"]
    out = []
    h = rec.pelvis_height
    w = rec.t >= STAND_FROM
    ran = not ev.terminated_early and ev.status == "completed"
    low = float(np.nanmin(h[w])) if w.any() and np.isfinite(h[w]).any() else math.nan
    out.append(Check("stands", f"pelvis >= {STAND_HEIGHT} m from {STAND_FROM} s to the end",
                     bool(ran and low >= STAND_HEIGHT), f"lowest {low:.3f} m"))
    out.append(Check("no fall", f"runs the full {sim['duration']:g} s (COM above "
                     f"{sim['fall_height']} m, no blow-up)", bool(ran),
                     f"{ev.status}, ended at {ev.end_time:.3f} s"
                     + (f": {ev.message}" if ev.message else "")))
    chain = [c for c in TRUNK_CHAIN if c in model.coordinate_names]
    if "lumbar_extension" in chain and ran:
        lean = float(np.degrees(sum(rec.coordinate(c)[-1] for c in chain)))
        out.append(Check("stands upright", f"trunk within {UPRIGHT_MAX:g} deg of upright at "
                         f"the end ({' + '.join(chain)})", bool(abs(lean) <= UPRIGHT_MAX),
                         f"{lean:+.0f} deg"))
    fly = _longest_flight(rec)
    out.append(Check("feet stay on the ground", f"no stretch of {FLIGHT_MIN * 1000:.0f} ms or "
                     f"more with the vertical GRF below {FLIGHT_BW} BW (a hop)",
                     bool(fly < FLIGHT_MIN), f"longest {fly * 1000:.1f} ms"))
    clear = _butt_clearance(model, rec)
    out.append(Check("stays on the chair", "butt sphere centre never below the seat's top",
                     bool(clear >= 0.0), "never over the seat" if math.isinf(clear)
                     else f"least clearance {clear * 1000:.0f} mm"))
    rec_fit = _recorded_fitness(rp.solution)
    if rec_fit is not None:
        same = abs(ev.fitness - rec_fit) <= 1e-3 * max(1.0, abs(rec_fit))
        out.append(Check("replay reproduces the optimization", "replayed fitness = the "
                         "results folder's best_measures.json", bool(same),
                         f"replayed {ev.fitness:.6g}, recorded {rec_fit:.6g}"))
    out.append(Check("rise detected", "one rise found in the pelvis height",
                     bool(a.rise_detected), f"{a.events.start:.2f}-{a.events.end:.2f} s"))
    g, raw = m["peak_grf_bw"], m.get("peak_grf_raw_bw", math.nan)
    out.append(Check("peak vertical GRF", f"{GRF_RANGE[0]}-{GRF_RANGE[1]} BW (20 Hz low-pass)",
                     bool(GRF_RANGE[0] <= g <= GRF_RANGE[1]),
                     f"{g:.2f} BW" + (f" (unfiltered {raw:.2f})" if math.isfinite(raw) else "")))
    e = m["metabolic_energy_J"]
    out.append(Check("metabolic energy", f"{ENERGY_RANGE[0]:.0f}-{ENERGY_RANGE[1]:.0f} J",
                     bool(ENERGY_RANGE[0] <= e <= ENERGY_RANGE[1]), f"{e:.0f} J"))
    k = m["peak_knee_load_bw"]
    out.append(Check("knee load reported", "peak knee load in BW", bool(math.isfinite(k)),
                     f"{k:.2f} BW"))
    s = rp.condition.strategy
    names = list(model.coordinate_names)
    if s in PUSH_OFF_METRIC:
        key, where = PUSH_OFF_METRIC[s]
        r, l = m[f"{key}_r_bw"], m[f"{key}_l_bw"]
        out.append(Check("uses the hands", f"peak {where} >= {PUSH_OFF_MIN} BW per arm",
                         bool(min(r, l) >= PUSH_OFF_MIN), f"right {r:.3f}, left {l:.3f} BW"))
        if s == "AP":
            r, l = m["peak_arm_on_legs_r_bw"], m["peak_arm_on_legs_l_bw"]
            out.append(Check("keeps the arms off the legs", f"peak arm contact with the legs "
                             f"< {PUSH_OFF_MIN} BW per arm (on the thighs it is TP)",
                             bool(max(r, l) < PUSH_OFF_MIN), f"right {r:.3f}, left {l:.3f} BW"))
    elif s == "AS":
        gains = []
        for side in "rl":
            c = f"arm_flex_{side}"
            if c in names:
                seg = a.time_angles[c][(a.time_angles.index >= a.events.start)
                                       & (a.time_angles.index <= a.events.end)]
                gains.append(float(seg.max() - seg.iloc[0]) if len(seg) else math.nan)
        out.append(Check("flexes the shoulders", f"arm_flex rises >= {SHOULDER_FLEX_MIN} deg "
                         "during the rise (both arms)",
                         bool(gains and min(gains) >= SHOULDER_FLEX_MIN) if gains else None,
                         ", ".join(f"{x:+.0f} deg" for x in gains) or "model has no arms"))
    elif s == "AC":
        dev = []
        for c in names:
            if c.startswith(("arm_flex", "arm_add", "arm_rot", "elbow_flex")):
                q0 = rp.setup.initial_q.get(c, rec.q[0, names.index(c)])
                dev.append(float(np.nanmax(np.abs(np.degrees(rec.q[:, names.index(c)] - q0)))))
        out.append(Check("keeps the arms crossed", f"arm angles within +-{CROSSED_HALF_RANGE:g}"
                         " deg of the seated ones", bool(max(dev) <= CROSSED_HALF_RANGE)
                         if dev else None, f"largest change {max(dev):.0f} deg" if dev
                         else "model has no arms"))
    if s in NO_SUPPORT:
        r, l = m["peak_push_off_r_bw"], m["peak_push_off_l_bw"]
        if math.isfinite(r) and math.isfinite(l):
            out.append(Check("does not push off", f"peak push-off (arms on the legs or chair) "
                             f"< {PUSH_OFF_MIN} BW per arm", bool(max(r, l) < PUSH_OFF_MIN),
                             f"right {r:.3f}, left {l:.3f} BW"))
    search = search_state(rp.solution.folder)
    if search is not None:
        out.append(Check("search converged", "not asked: its last CMA-ES run stopped on its "
                         "min_progress criterion", None, search.describe(), informational=True))
    if past:
        p = past_window(rp)
        out.append(Check("keeps standing past the window", f"not asked: the replay "
                         f"{p.until - p.duration:g} s longer than the optimized "
                         f"{p.duration:g} s", None, p.describe(), informational=True))
    return out


def study_checks(analyses: dict, strategies, failed: Optional[dict] = None) -> list:
    """Adaptation checks across conditions; ``analyses``: ``"AP_low"`` -> Analysis.
    ``failed``: ``"AP_low"`` -> the names of its failed checks; a condition with any is no
    solution, and the checks that need it are not judged (n/a, saying why)."""
    failed = failed or {}

    def metric(s, c, k):
        a = analyses.get(f"{s}_{c}")
        return a.metrics[k] if a is not None and not failed.get(f"{s}_{c}") else None

    def windows(s, *conds):
        # the energy is Wang2012 over each STS motion (its start to the rise's end): say
        # which windows compared
        # (called once both solutions are judged; an analysis without the rise's times
        # leaves them unsaid)
        spans = [tuple(analyses[f"{s}_{c}"].metrics.get(k)
                       for k in ("motion_start_s", "rise_end_s")) for c in conds]
        if any(v is None or not math.isfinite(v) for span in spans for v in span):
            return ""
        return "; over " + " and ".join(f"{a:.2f}-{b:.2f} s" for a, b in spans)

    def missing(s, *conds):
        bad = [f"{s}_{c} fails {', '.join(failed[f'{s}_{c}'])}" for c in conds
               if f"{s}_{c}" in analyses and failed.get(f"{s}_{c}")]
        return "needs both solutions" + (f" ({'; '.join(bad)})" if bad else "")
    out = []
    for s in strategies:
        n, lo = metric(s, "normal", "metabolic_energy_J"), metric(s, "low", "metabolic_energy_J")
        out.append(Check(f"{s}: low seat costs more", "metabolic energy low > normal",
                         None if n is None or lo is None else bool(lo > n),
                         missing(s, "normal", "low") if n is None or lo is None
                         else f"{n:.0f} -> {lo:.0f} J ({100 * (lo - n) / n:+.1f} %"
                         f"{windows(s, 'normal', 'low')})"))
        n, u = metric(s, "normal", "peak_knee_load_bw"), metric(s, "unloaded", "peak_knee_load_bw")
        out.append(Check(f"{s}: unloading lowers the knee load",
                         f"peak knee load unloaded <= {1 - KNEE_UNLOAD:.0%} of normal",
                         None if n is None or u is None else bool(u <= (1 - KNEE_UNLOAD) * n),
                         missing(s, "normal", "unloaded") if n is None or u is None
                         else f"{n:.2f} -> {u:.2f} BW ({100 * (u - n) / n:+.1f} %)"))
    loads = {s: metric(s, "normal", "peak_knee_load_bw") for s in strategies}
    if "AP" in strategies:
        have = all(v is not None for v in loads.values()) and len(loads) == 4
        low = min(loads, key=lambda s: loads[s]) if have else None
        out.append(Check("AP: lowest knee load at the normal seat", "AP's peak knee load is "
                         "the lowest of the four", bool(low == "AP") if have else None,
                         ", ".join(f"{s} {v:.2f}" for s, v in loads.items()) + " BW" if have
                         else "needs all four normal-seat solutions"))
    return out
