"""Table 3 of the thesis and ours beside it.

The thesis's values are from *Modelling adaptability: predictive simulations of STS arm
compensation strategies*, Table 3 ("Comparing quantitative variables across simulations
with changed conditions"): metabolic expenditure (J, Wang et al. 2012), peak push-off force
(N/BW; AP and TP only) and peak knee joint load (BW), per strategy x condition (Original =
normal seat, Low seat height = 10 cm lower, Unloaded knees = knee joint load penalty).
"""
from __future__ import annotations

import html
import math

import pandas as pd

from ..atomic import atomic_write_text
from .acceptance import PUSH_OFF_METRIC

__all__ = ["THESIS_TABLE3", "THESIS_SOURCE", "table3_frame", "write_table3", "table3_html"]

THESIS_SOURCE = ("thesis 'Modelling adaptability: predictive simulations of STS arm "
                 "compensation strategies', Table 3")

#: (strategy, condition) -> (metabolic energy J, peak push-off N/BW or None, knee load BW)
THESIS_TABLE3 = {
    ("AC", "normal"): (1192.0, None, 6.01), ("AC", "low"): (1820.0, None, 7.27),
    ("AC", "unloaded"): (1198.0, None, 4.66),
    ("AS", "normal"): (923.6, None, 7.04), ("AS", "low"): (1444.0, None, 7.50),
    ("AS", "unloaded"): (1023.0, None, 3.61),
    ("AP", "normal"): (879.6, 0.130, 4.25), ("AP", "low"): (1240.0, 0.238, 4.85),
    ("AP", "unloaded"): (940.2, 0.176, 2.93),
    ("TP", "normal"): (989.5, 0.145, 6.90), ("TP", "low"): (1222.0, 0.278, 7.81),
    ("TP", "unloaded"): (1022.0, 0.155, 3.53),
}

COLUMNS = ["strategy", "condition", "solution", "metabolic_energy_J",
           "thesis_metabolic_energy_J", "peak_push_off_bw", "thesis_peak_push_off_bw",
           "peak_knee_load_bw", "thesis_peak_knee_load_bw", "peak_push_off_r_bw",
           "peak_push_off_l_bw", "metabolic_energy_rise_J", "metabolic_energy_sim_J",
           "peak_grf_bw", "thesis_row"]


def _thesis(key):
    if not key:
        return (math.nan, math.nan, math.nan)
    s, _, c = key.partition("_")
    e, p, k = THESIS_TABLE3.get((s, c), (math.nan, math.nan, math.nan))
    return e, (math.nan if p is None else p), k


def _push_off(metrics: dict, strategy: str, side: str = "") -> float:
    """The peak push-off (both arms, or ``side`` "_r"/"_l") where ``strategy`` pushes
    (acceptance.PUSH_OFF_METRIC); NaN for the strategies that do not push."""
    where = PUSH_OFF_METRIC.get(strategy)
    return metrics.get(f"{where[0]}{side}_bw", math.nan) if where else math.nan


def table3_frame(study, analyses: dict, states: dict) -> pd.DataFrame:
    """One row per condition; ``states``: key -> "replayed" / "not optimized yet" / error."""
    rows = []
    for c in study.conditions:
        a = analyses.get(c.key)
        e, p, k = _thesis(c.thesis) if study.show_thesis else (math.nan,) * 3
        m = a.metrics if a is not None else {}
        rows.append({
            "strategy": c.strategy, "condition": c.condition, "solution": states[c.key],
            "metabolic_energy_J": m.get("metabolic_energy_J", math.nan),
            "thesis_metabolic_energy_J": e,
            "peak_push_off_bw": _push_off(m, c.strategy),
            "thesis_peak_push_off_bw": p,
            "peak_knee_load_bw": m.get("peak_knee_load_bw", math.nan),
            "thesis_peak_knee_load_bw": k,
            "peak_push_off_r_bw": _push_off(m, c.strategy, "_r"),
            "peak_push_off_l_bw": _push_off(m, c.strategy, "_l"),
            "metabolic_energy_rise_J": m.get("metabolic_energy_rise_J", math.nan),
            "metabolic_energy_sim_J": m.get("metabolic_energy_sim_J", math.nan),
            "peak_grf_bw": m.get("peak_grf_bw", math.nan),
            "thesis_row": c.thesis or "",
        })
    return pd.DataFrame(rows, columns=COLUMNS)


def write_table3(frame: pd.DataFrame, path) -> None:
    atomic_write_text(path, frame.to_csv(index=False, float_format="%.6g"))


def _cell(v, fmt) -> str:
    if isinstance(v, float) and not math.isfinite(v):
        return "-"
    return fmt.format(v)


def _pair(ours, thesis, fmt) -> str:
    o, t = _cell(ours, fmt), _cell(thesis, fmt)
    if t == "-":
        return f"<td>{o}</td>"
    diff = ""
    if isinstance(ours, float) and math.isfinite(ours) and thesis:
        diff = f" <small>({100 * (ours - thesis) / thesis:+.0f} %)</small>"
    return f"<td>{o}{diff}<br><small class='thesis'>thesis {t}</small></td>"


def table3_html(frame: pd.DataFrame) -> str:
    head = ("<tr><th>strategy</th><th>condition</th><th>solution</th>"
            "<th>metabolic energy (J)</th><th>peak push-off force (N/BW)</th>"
            "<th>peak knee joint load (BW)</th></tr>")
    body = []
    for r in frame.itertuples(index=False):
        status = html.escape(str(r.solution))
        cls = "" if r.solution == "replayed" else " class='missing'"  # also: not a solution
        body.append(f"<tr{cls}><td>{r.strategy}</td><td>{r.condition}</td><td>{status}</td>"
                    + _pair(r.metabolic_energy_J, r.thesis_metabolic_energy_J, "{:.0f}")
                    + _pair(r.peak_push_off_bw, r.thesis_peak_push_off_bw, "{:.3f}")
                    + _pair(r.peak_knee_load_bw, r.thesis_peak_knee_load_bw, "{:.2f}")
                    + "</tr>")
    return f"<table>{head}{''.join(body)}</table>"


def table3_markdown(frame: pd.DataFrame) -> str:
    lines = ["| strategy | condition | solution | energy J (thesis) | push-off N/BW (thesis) "
             "| knee load BW (thesis) |", "|---|---|---|---|---|---|"]
    for r in frame.itertuples(index=False):
        lines.append(f"| {r.strategy} | {r.condition} | {r.solution} | "
                     f"{_cell(r.metabolic_energy_J, '{:.0f}')} "
                     f"({_cell(r.thesis_metabolic_energy_J, '{:.0f}')}) | "
                     f"{_cell(r.peak_push_off_bw, '{:.3f}')} "
                     f"({_cell(r.thesis_peak_push_off_bw, '{:.3f}')}) | "
                     f"{_cell(r.peak_knee_load_bw, '{:.2f}')} "
                     f"({_cell(r.thesis_peak_knee_load_bw, '{:.2f}')}) |")
    return "\n".join(lines) + f"\n\nThesis values: {THESIS_SOURCE}.\n"
