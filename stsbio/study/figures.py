"""The report's figures: motion frames (thesis Figure 2), time-normalized curves per strategy
(Figures 3-5 style: one panel per variable, one line per condition, ST and SO marked) and
the Figure 7 comparison across conditions, and the knee load's peak against what makes it
(:mod:`.knee_peak`).  matplotlib's object API on Agg, saved
atomically (:func:`stsbio.validation.figures.save_figure`)."""
from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: F401  (Agg canvas)

from ..validation.figures import save_figure
from .stick import Skeleton

__all__ = ["motion_frames", "strategy_curves", "figure7", "knee_peak_figure", "GROUPS",
           "CONDITION_STYLE"]

CONDITION_STYLE = {"normal": dict(color="#d62728", linestyle="--", linewidth=1.8),
                   "low": dict(color="#1f77b4", linestyle="-", linewidth=1.4),
                   "unloaded": dict(color="#2ca02c", linestyle="-.", linewidth=1.4)}
ANGLE_LABELS = {"pelvis_tilt": "pelvis tilt", "lumbar_extension": "lumbar extension",
                "hip_flexion_r": "hip flexion", "knee_angle_r": "knee flexion",
                "ankle_angle_r": "ankle dorsiflexion", "arm_flex_r": "shoulder flexion",
                "elbow_flex_r": "elbow flexion"}
MUSCLES = ("GMAX", "GMED", "AMAG", "ILIAC", "HAM", "RF", "VAS", "GAS", "SOL", "TA", "DEL1",
           "TRIL")
FORCES = {"grf_y_bw": "vertical GRF (BW)", "seat_y_bw": "seat force (BW)",
          "push_off_r_bw": "push-off right (BW)", "push_off_l_bw": "push-off left (BW)",
          "knee_load_bw": "knee load (BW)", "lumbar_moment_Nm": "lumbar ext. moment (Nm)"}
GROUPS = ("angles", "activations", "forces")


def _frame_times(a) -> list:
    t0 = float(a.replay.evaluation.record.t[0])
    st = a.replay.state_transition
    mid = a.events.start + 0.5 * a.events.duration
    end = float(a.replay.evaluation.record.t[-1])
    frames = [("initial", t0), ("state transition", st if st is not None else math.nan),
              ("50 % motion", mid), ("final", end)]
    # in time order (a late state transition comes after 50 %); a missing one stays second
    order = sorted(range(4), key=lambda i: (frames[i][1] if math.isfinite(frames[i][1])
                                            else frames[i - 1][1], i))
    return [(f"{k + 1}: {frames[i][0]}", frames[i][1]) for k, i in enumerate(order)]


def _q_at(rec, t):
    return np.array([np.interp(t, rec.t, rec.q[:, j]) for j in range(rec.q.shape[1])])


def motion_frames(a, path, skeleton=None) -> None:
    """Thesis Figure 2: initial, state transition, 50 % of the rise, final posture."""
    rec = a.replay.evaluation.record
    sk = skeleton or Skeleton(a.replay.model)
    fig = Figure(figsize=(12, 3.8))
    axes = fig.subplots(1, 4, sharey=True)
    for ax, (label, t) in zip(axes, _frame_times(a)):
        if math.isfinite(t):
            sk.draw(ax, _q_at(rec, t), color="#1f3b73")
            ax.set_title(f"{label}\nt = {t:.2f} s", fontsize=9)
        else:
            ax.set_title(f"{label}\n(no controller state transition)", fontsize=9)
        ax.set_xlim(-0.6, 0.9)
        ax.set_ylim(-0.05, 1.9)
        ax.tick_params(labelsize=7)
    axes[0].set_ylabel("height (m)")
    fig.suptitle(f"{a.key}: motion (sagittal view; left side lighter)", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)


def _columns(group, analyses) -> list:
    first = next(iter(analyses.values()))
    cols = first.normalized.columns
    if group == "angles":
        return [(c, f"{ANGLE_LABELS[c]} (deg)") for c in ANGLE_LABELS
                if c in cols and np.isfinite(first.normalized[c]).any()]
    if group == "activations":
        return [(f"{m}_r.activation", f"{m} (right) activation") for m in MUSCLES
                if f"{m}_r.activation" in cols]
    return [(c, lab) for c, lab in FORCES.items() if c in cols]


def _events(ax, a) -> None:
    st, so = a.percent_of(a.replay.state_transition), a.percent_of(a.events.seat_off)
    # labels on the outer side of their lines, so that ST and SO a few percent apart do
    # not print over each other
    st_first = not (math.isfinite(st) and math.isfinite(so)) or st <= so
    for x, lab, ls, ha in ((st, "ST", "-", "right" if st_first else "left"),
                           (so, "SO", "-.", "left" if st_first else "right")):
        if math.isfinite(x) and 0 <= x <= 100:
            ax.axvline(x, color="0.25", linewidth=0.9, linestyle=ls)
            # a space on the line's side keeps coinciding lines' labels apart ("SO  ST")
            ax.text(x, 1.0, f"{lab} " if ha == "right" else f" {lab}",
                    transform=ax.get_xaxis_transform(), ha=ha, va="bottom", fontsize=7)


def _style(cond: str, solution: bool) -> tuple[str, dict]:
    """A condition's label and line style; a replayed run that is no solution is drawn
    faint and says so."""
    st = dict(CONDITION_STYLE.get(cond, {}))
    if solution:
        return cond, st
    st.update(alpha=0.4, linewidth=1.0)
    return f"{cond} (not a solution)", st


def strategy_curves(strategy, analyses: dict, group: str, path, ncols: int = 4,
                    not_solutions=()) -> Figure:
    """One strategy's time-normalized curves of ``group``; ``analyses``: condition ->
    Analysis (ST/SO lines of the normal seat, or of the first condition); conditions in
    ``not_solutions`` are drawn faint and labelled so."""
    cols = _columns(group, analyses)
    n = max(1, len(cols))
    nrows = int(math.ceil(n / ncols))
    fig = Figure(figsize=(3.2 * min(n, ncols), 2.5 * nrows + 0.6))
    axes = np.atleast_1d(fig.subplots(nrows, min(n, ncols), squeeze=False)).ravel()
    ref_cond = "normal" if "normal" in analyses else next(iter(analyses))
    ref = analyses[ref_cond]
    for ax, (c, label) in zip(axes, cols):
        for cond, a in analyses.items():
            name, style = _style(cond, cond not in not_solutions)
            ax.plot(a.normalized.index, a.normalized[c], label=name, **style)
        _events(ax, ref)
        ax.set_title(label, fontsize=9, pad=11)
        ax.set_xlim(0, 100)
        ax.set_xticks([0, 25, 50, 75, 100])
        ax.tick_params(labelsize=7)
        if group == "activations":
            ax.set_ylim(0, 1.02)
    for ax in axes[len(cols):]:
        ax.set_visible(False)
    axes[0].legend(fontsize=7, loc="best")
    fig.supxlabel("rise (%)", fontsize=9)
    # the lines mark one condition's events: say whose where others are drawn too
    whose = f" (ST, SO: {ref_cond})" if len(analyses) > 1 else ""
    fig.suptitle(f"{strategy}: {group} over the rise{whose}", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
    return fig


F7_VARIABLES = (("lumbar_moment_Nm", "lumbar extension moment (Nm)"),
                ("GMAX_r.activation", "GMAX activation"),
                ("VAS_r.activation", "VAS activation"), ("grf_y_bw", "vertical GRF (BW)"),
                ("push_off_bw", "push-off, both arms (BW)"))


def figure7(analyses: dict, strategies, path, not_solutions=()) -> Figure:
    """Thesis Figure 7: rows = variables, columns = strategies, lines = conditions; keys in
    ``not_solutions`` (``"TP_low"``) are drawn faint and labelled so."""
    fig = Figure(figsize=(3.0 * len(strategies) + 0.5, 2.1 * len(F7_VARIABLES) + 0.6))
    axes = fig.subplots(len(F7_VARIABLES), len(strategies), squeeze=False)
    for j, s in enumerate(strategies):
        axes[0, j].set_title(s, fontsize=10)
        for i, (c, label) in enumerate(F7_VARIABLES):
            ax = axes[i, j]
            for cond in ("normal", "low", "unloaded"):
                a = analyses.get(f"{s}_{cond}")
                if a is not None and c in a.normalized:
                    name, style = _style(cond, f"{s}_{cond}" not in not_solutions)
                    ax.plot(a.normalized.index, a.normalized[c], label=name, **style)
            if not ax.lines:
                ax.text(0.5, 0.5, "not optimized yet", transform=ax.transAxes,
                        ha="center", va="center", fontsize=8, color="0.4")
            ax.set_xlim(0, 100)
            ax.tick_params(labelsize=7)
            if j == 0:
                ax.set_ylabel(label, fontsize=8)
    # one legend for the figure, with every condition shown anywhere in it
    shown = {ln.get_label(): ln for ax in axes.ravel() for ln in ax.lines}
    if shown:
        order = [label for cond in ("normal", "low", "unloaded")
                 for label in (cond, f"{cond} (not a solution)") if label in shown]
        fig.legend([shown[c] for c in order], order, fontsize=7, loc="upper right",
                   ncol=len(order), frameon=False)
    fig.supxlabel("rise (%)", fontsize=9)
    fig.suptitle("Figure 7 variables across conditions\n(right-side activations; "
                 "GRF and push-off both sides)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
    return fig


STRATEGY_MARKERS = {"AC": "o", "AS": "s", "AP": "^", "TP": "D"}


def knee_peak_figure(peaks: dict, path) -> Figure:
    """The knee load's peak of each solution (``peaks``: key ``"<S>_<condition>"`` ->
    :class:`~stsbio.study.knee_peak.KneePeak`; others are left out) against the muscles'
    net knee moment and against the vasti's force at that instant, one marker per strategy,
    coloured by condition, with each panel's least-squares line and correlation."""
    from .knee_peak import KneePeak
    pts = [(k.split("_", 1), p) for k, p in peaks.items() if isinstance(p, KneePeak)]
    fig = Figure(figsize=(9.0, 3.8))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, attr, label in ((axes[0], "net_moment_Nm", "muscles' net knee moment (N m)"),
                            (axes[1], "vasti_force_bw", "vasti force (BW)")):
        x = np.array([getattr(p, attr) for _, p in pts], dtype=float)
        y = np.array([p.load_bw for _, p in pts], dtype=float)
        for ((s, cond), p), xi in zip(pts, x):
            ax.plot(xi, p.load_bw, STRATEGY_MARKERS.get(s, "x"), linestyle="none",
                    color=CONDITION_STYLE.get(cond, {}).get("color", "0.3"), markersize=7)
            ax.annotate(f"{s} {cond}", (xi, p.load_bw), fontsize=6, xytext=(4, 2),
                        textcoords="offset points")
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() >= 3 and np.ptp(x[ok]) > 0:
            b, a = np.polyfit(x[ok], y[ok], 1)
            xs = np.linspace(x[ok].min(), x[ok].max(), 2)
            r = float(np.corrcoef(x[ok], y[ok])[0, 1])
            ax.plot(xs, a + b * xs, color="0.5", linewidth=1,
                    label=f"least squares, r = {r:.2f}")
        for cond, style in CONDITION_STYLE.items():          # legend entries only
            ax.plot([], [], "o", color=style["color"], label=cond)
        ax.legend(fontsize=7, loc="upper left", frameon=False)
        ax.set_xlabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_ylabel("peak knee load (BW)", fontsize=8)
    fig.suptitle("Knee load at its peak (markers: AC circle, AS square, AP triangle, "
                 "TP diamond)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
    return fig
