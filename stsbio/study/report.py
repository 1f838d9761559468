"""``stsbio study``: replay every condition's solution and write the study report.

Layout of the output folder::

    index.html                      the report: its verdict first (stsbio.study.glance), then
                                    tables, checks, figures and notes
    table3.csv  table3.md           Table 3, ours beside the thesis's
    acceptance.csv                  every check, per solution and across conditions (with
                                    the note that explains a check, where one does)
    summary.json                    per condition: solution state, metrics, checks, fitness
                                    terms, knee peak, reflex chatter (stsbio.study.chatter)
    knee_peak.csv                   per solution: the knee load's peak and what makes it
    energy_split.csv                per solution: Table 3's energy by muscle group
    kinematics/<S>_<C>.csv          101 rows (0-100 % of the rise), degrees, Rajagopal2016 signs
    motion/<S>_<C>_frames.png       thesis Figure 2 frames;  motion/<S>_<C>.gif  animation
    opensim/<S>_<C>.osim  .mot      the model with its chair and the motion (OpenSim GUI)
    figures/<S>_angles.png  _activations.png  _forces.png   (Figures 3-5 style)
    figures/figure7.png             Figure 7's variables across conditions
    figures/knee_peak.png           each solution's knee load peak against its knee moment

A condition without a solution is listed as "not optimized yet"; one whose replay fails
is listed with the error.  Neither is skipped silently, nothing is made up.
"""
from __future__ import annotations

import html
import json
import math
import time
from dataclasses import asdict
from pathlib import Path
from typing import Callable, Optional

import numpy as np
import pandas as pd

from ..atomic import atomic_write_text
from ..native import shim
from ..timenorm import ONSET_FRACTION, STAND_FRACTION
from .acceptance import solution_checks, study_checks
from .analysis import KINEMATICS_COLUMNS, analyze
from .chatter import CUTOFF_HZ, solution_chatter
from .convergence import search_state
from .energy_split import energy_split, energy_split_frame, energy_split_html
from .cross_scores import CHECK_NAME, cross_checks, cross_scores
from .fitness_terms import fitness_terms
from .glance import across_verdict, glance_html
from .knee_peak import KneePeak, knee_peak_frame, knee_peak_html, measure_knee_peaks
from .notes import explaining, note_link, notes_html
from .replay import find_solution, replay
from .table3 import THESIS_SOURCE, table3_frame, table3_html, table3_markdown, write_table3

__all__ = ["write_study_report", "StudyReport", "NOT_OPTIMIZED"]

NOT_OPTIMIZED = "not optimized yet"
#: the muscles with the most reflex chatter the report names per solution
CHATTER_SHOWN = 6
REPLAYED = "replayed"
#: a replayed run is a solution only if it passes every per-solution check (it must stand,
#: do what its strategy says, and keep its GRF and energy in range); one that does not is
#: shown, labelled with what it fails, in Table 3 and left out of the adaptation checks
NOT_A_SOLUTION = "not a solution"


def solution_state(fails) -> str:
    """Table 3's word on a replayed run, given the names of the checks it fails."""
    return f"{REPLAYED}, {NOT_A_SOLUTION} (fails: {', '.join(fails)})" if fails else REPLAYED


class StudyReport(dict):
    """What was written: ``analyses``, ``states``, ``checks``, ``table3``, ``index``."""


def _write_kinematics(a, path: Path) -> None:
    cols = [c for c in a.time_angles.columns]
    df = a.normalized[cols].copy()
    df.insert(0, "time_s", np.linspace(a.events.start, a.events.end, len(df)))
    atomic_write_text(path, df.reset_index().to_csv(index=False, float_format="%.6g"))


def _write_opensim(a, folder: Path) -> None:
    from ..io import write_storage
    from ..osim import write_osim
    from ..scenario.optimization import compact
    model = a.replay.model
    write_osim(model.spec, folder / f"{a.key}.osim")
    tr = compact(a.replay.evaluation.trajectory)
    coords = list(model.coordinate_names)
    df = tr.to_dataframe(coords)
    for c in coords:
        if c in tr.rotational:
            df[c] = np.degrees(df[c].to_numpy())
    write_storage(folder / f"{a.key}.mot", df, name=a.key, in_degrees=True)


def _checks_html(checks, explains=None) -> str:
    """The checks as a table; with ``explains`` (the study's check -> note), a last column
    names the note that says why ours disagree with the thesis there, and says so where a
    failed check has none."""
    def why(c):
        note = explaining(c.name, explains)
        if note is None:
            return "<td>no note explains it</td>" if c.label == "FAIL" else "<td></td>"
        return f"<td>{note_link(note)}</td>"
    rows = "".join(f"<tr class='{c.label.lower().replace('/', '')}'><td>{html.escape(c.name)}"
                   f"</td><td>{html.escape(c.requirement)}</td><td>{c.label}</td>"
                   f"<td>{html.escape(c.value)}</td>{why(c) if explains else ''}</tr>"
                   for c in checks)
    return ("<table><tr><th>check</th><th>requirement</th><th>result</th><th>measured</th>"
            + ("<th>why (where ours differ)</th>" if explains else "") + f"</tr>{rows}</table>")


def _img(rel: str, alt: str) -> str:
    return f"<a href='{rel}'><img src='{rel}' alt='{html.escape(alt)}'></a>"


_CSS = """body{font-family:sans-serif;max-width:1400px;margin:1em auto;padding:0 1em}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;padding:3px 7px;
font-size:13px;vertical-align:top}th{background:#eee}.fail td{background:#fdd}
.pass td:nth-child(3){color:#060}.na td:nth-child(3){color:#777}.missing td{color:#777}
.info td{color:#555;font-style:italic}
small.thesis{color:#555}img{max-width:100%;border:1px solid #ddd;margin:4px 0}
p[id^=note-]{margin:.5em 0;line-height:1.35}"""


def _page(study, frame, states, checks, across, analyses, figs, wall, searches,
          terms, peaks, chatter, splits) -> str:
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(study.title)}"
             f"</title><style>{_CSS}</style></head><body>",
             f"<h1>{html.escape(study.title)}</h1>",
             f"<p>Study <code>{html.escape(str(study.source))}</code>: {len(study.conditions)} "
             f"conditions, {sum(1 for s in states.values() if s.startswith(REPLAYED))} replayed "
             f"(wall time {wall:.0f} s). Thesis values: {html.escape(THESIS_SOURCE)}.</p>",
             glance_html(checks, across, study.explains,
                         {k: s for k, s in states.items() if not s.startswith(REPLAYED)}),
             "<h2>Table 3</h2>", table3_html(frame),
             "<p>Metabolic energy: Wang2012, basal included, its work term SCONE's (the "
             "fibers' active force), over the STS motion (thesis 3.6):"
             " from the initial position, where the simulation starts at rest, to the end of the"
             f" rise (the pelvis velocity back below {100 * ONSET_FRACTION:.0f} % of"
             " its peak with the pelvis standing, within"
             f" {100 * (1 - STAND_FRACTION):.0f} % of the rise's height of its highest"
             " point); table3.csv's metabolic_energy_rise_J is from the detected movement onset"
             " (the figures' 0 %), metabolic_energy_sim_J over the whole simulation. Push-off:"
             " both arms' hand and forearm forces on chair and legs summed. Knee load: the "
             "reaction of all forces (muscles included) on the tibia, larger knee. Peaks from "
             "movement onset on. Files: <a href='table3.csv'>table3.csv</a>, "
             "<a href='table3.md'>table3.md</a>.</p>",
             *energy_split_html(splits),
             "<h2>Search: convergence and fitness terms</h2>",
             _search_html(study, searches, terms),
             "<h2>Acceptance across conditions</h2>", _checks_html(across, study.explains)]
    if any(c.name.endswith(CHECK_NAME) for c in across):
        parts.append("<p>\"Best of its strategy's solutions\": each solution replayed under "
                     "the objective of its strategy's other conditions with the same chair and "
                     "pose (normal seat and knee unloading). A comparison between two "
                     "conditions is the conditions' only if neither's solution scores better "
                     "on the other's objective than the other's own "
                     "(stsbio.study.cross_scores).</p>")
    if peaks:
        parts += ["<h2>Knee load at its peak</h2>", knee_peak_html(
            peaks, {k: analyses[k].metrics["seat_off_s"] for k in peaks})]
        if "knee_peak" in figs:
            parts.append(_img(figs["knee_peak"], "knee load at its peak"))
    if study.differences.strip():
        parts += ["<h2 id='differences'>Where ours differ from the thesis, and why</h2>",
                  notes_html(study.differences.strip())]
    diffs = _differences(frame)
    if diffs:
        parts += ["<p>Differences of more than 25 % from the thesis:</p><ul>"
                  + "".join(f"<li>{html.escape(d)}</li>" for d in diffs) + "</ul>"]
    if "figure7" in figs:
        parts += ["<h2>Figure 7 variables</h2>", _img(figs["figure7"], "figure 7")]
    for c in study.conditions:
        parts.append(f"<h2 id='{c.key}'>{c.key}</h2>")
        if not states[c.key].startswith(REPLAYED):
            parts.append(f"<p class='missing'><b>{html.escape(states[c.key])}</b> "
                         f"(solution folder <code>{html.escape(str(c.solution))}</code>)</p>")
            continue
        a = analyses[c.key]
        sol = a.replay.solution
        m = a.metrics
        parts.append(f"<p>Solution <code>{html.escape(str(sol.par))}</code>; fitness "
                     f"{m['fitness']:.4g}; rise {m['rise_start_s']:.2f}-{m['rise_end_s']:.2f} s,"
                     f" seat-off {m['seat_off_s']:.2f} s, state transition "
                     f"{m['state_transition_s']:.2f} s. <a href='kinematics/{c.key}.csv'>"
                     f"kinematics</a>, <a href='opensim/{c.key}.mot'>.mot</a> with "
                     f"<a href='opensim/{c.key}.osim'>.osim</a>"
                     + (f", <a href='motion/{c.key}.gif'>animation</a>" if f"{c.key}.gif"
                        in figs else "") + ".</p>")
        parts.append(_checks_html(checks[c.key]))
        ch = chatter[c.key]
        parts.append(f"<p>Reflex chatter over the rise (activation above {CUTOFF_HZ:g} Hz, RMS;"
                     " stsbio.study.chatter): " + html.escape(
                         "; ".join(x.describe() for x in ch) if isinstance(ch, list) else ch)
                     + ".</p>")
        if f"{c.key}_frames" in figs:
            parts.append(_img(figs[f"{c.key}_frames"], f"{c.key} frames"))
    for s in study.strategies:
        keys = [k for k in figs if k.startswith(f"curves_{s}_")]
        if keys:
            parts.append(f"<h2>{s}: time-normalized curves</h2>")
            parts += [_img(figs[k], k) for k in keys]
    parts.append("</body></html>")
    return "\n".join(parts)


def _search_html(study, searches: dict, terms: dict) -> str:
    """Per solution: how its last CMA-ES run stopped (stsbio.study.convergence) and what its
    fitness is made of (stsbio.study.fitness_terms)."""
    rows, done, known = [], 0, 0
    for c in study.conditions:
        if c.key not in terms:
            continue
        st = searches[c.key]
        known += st is not None
        done += bool(st and st.converged)
        run = html.escape(st.describe()) if st else "no run record"
        rows.append(f"<tr><td>{c.key}</td><td>{run}</td>"
                    f"<td>{html.escape(terms[c.key].describe())}</td></tr>")
    return (f"<p>{done} of {known} solutions' last runs converged on their stop criterion."
            + (" The others are the best found when their runs were stopped: searching on "
               "from them may change the numbers above." if done < known else "")
            + " Effort: the share of the fitness its effort measures (Wang2012, cubed"
            " activation, motor torque) make; the rest are the task's penalties. Where they"
            " dominate, the search was spent on them, not on the energy Table 3 reports."
            "</p><table><tr><th>solution</th><th>its last run"
            f"</th><th>its fitness</th></tr>{''.join(rows)}</table>")


def _differences(frame) -> list:
    out = []
    for r in frame.itertuples(index=False):
        for what, ours, thesis, unit in (
                ("metabolic energy", r.metabolic_energy_J, r.thesis_metabolic_energy_J, "J"),
                ("peak push-off", r.peak_push_off_bw, r.thesis_peak_push_off_bw, "BW"),
                ("peak knee load", r.peak_knee_load_bw, r.thesis_peak_knee_load_bw, "BW")):
            if math.isfinite(ours) and math.isfinite(thesis) and thesis and \
                    abs(ours - thesis) > 0.25 * abs(thesis):
                out.append(f"{r.strategy} {r.condition}: {what} {ours:.3g} {unit} vs the "
                           f"thesis's {thesis:.3g} {unit} ({100 * (ours - thesis) / thesis:+.0f} %)")
    return out


def write_study_report(study, out_dir, *, animation: bool = True, fps: float = 20.0,
                       log: Optional[Callable[[str], None]] = print) -> StudyReport:
    """Replay every solution of ``study`` and write the report into ``out_dir``."""
    from . import figures
    from .animation import write_gif
    from .stick import Skeleton
    say = log or (lambda s: None)
    out = Path(out_dir)
    for sub in ("kinematics", "motion", "opensim", "figures"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    wall0 = time.perf_counter()
    analyses, states, checks, failed, figs = {}, {}, {}, {}, {}
    for c in study.conditions:
        sol = find_solution(c.solution)
        if sol is None:
            states[c.key] = NOT_OPTIMIZED
            say(f"{c.key}: {NOT_OPTIMIZED} ({c.solution})")
            continue
        shim()  # a missing build is one error for the whole study, not one per replay
        t0 = time.perf_counter()
        try:
            a = analyze(replay(c, sol))
        except Exception as err:  # shown in the report, never hidden
            states[c.key] = f"replay failed: {type(err).__name__}: {err}"
            say(f"{c.key}: {states[c.key]}")
            continue
        analyses[c.key], states[c.key] = a, "replayed"
        checks[c.key] = solution_checks(a)
        _write_kinematics(a, out / "kinematics" / f"{c.key}.csv")
        _write_opensim(a, out / "opensim")
        sk = Skeleton(a.replay.model)
        figures.motion_frames(a, out / "motion" / f"{c.key}_frames.png", sk)
        figs[f"{c.key}_frames"] = f"motion/{c.key}_frames.png"
        if animation:
            write_gif(a, out / "motion" / f"{c.key}.gif", fps=fps, skeleton=sk)
            figs[f"{c.key}.gif"] = f"motion/{c.key}.gif"
        fails = failed[c.key] = [k.name for k in checks[c.key] if k.passed is False]
        states[c.key] = solution_state(fails)
        say(f"{c.key}: replayed {sol.par.name} in {time.perf_counter() - t0:.1f} s; "
            + (f"FAILS {', '.join(fails)}" if fails else "all checks pass"))
    for s in study.strategies:
        per = {c.condition: analyses[c.key] for c in study.conditions
               if c.strategy == s and c.key in analyses}
        if per:
            for g in figures.GROUPS:
                rel = f"figures/{s}_{g}.png"
                figures.strategy_curves(s, per, g, out / rel, not_solutions={
                    c for c in per if failed.get(f"{s}_{c}")})
                figs[f"curves_{s}_{g}"] = rel
    if analyses:
        figures.figure7(analyses, study.strategies, out / "figures" / "figure7.png",
                        not_solutions={k for k, f in failed.items() if f})
        figs["figure7"] = "figures/figure7.png"
    across = study_checks(analyses, study.strategies, failed)
    # each solution on its sibling conditions' objectives (same chair and pose): is it the
    # best we have for its own?  Only solutions are compared (a failed one is no candidate)
    cross = cross_scores({k: a.replay for k, a in analyses.items() if not failed.get(k)},
                         study.strategies)
    across += cross_checks(cross)
    frame = table3_frame(study, analyses, states)
    write_table3(frame, out / "table3.csv")
    atomic_write_text(out / "table3.md", table3_markdown(frame))
    rows = [dict(scope=k, check=x.name, requirement=x.requirement, result=x.label,
                 measured=x.value) for k, xs in checks.items() for x in xs]
    # across conditions, the note of the report's "where ours differ" that explains a check
    rows += [dict(scope="study", check=x.name, requirement=x.requirement, result=x.label,
                  measured=x.value, note=explaining(x.name, study.explains)) for x in across]
    rows += [dict(scope=c.key, check="solution", requirement="a replayable solution",
                  result="FAIL", measured=states[c.key]) for c in study.conditions
             if not states[c.key].startswith(REPLAYED)]
    table = pd.DataFrame(rows, columns=["scope", "check", "requirement", "result", "measured",
                                        "note"])
    table["note"] = table["note"].astype("Int64")
    atomic_write_text(out / "acceptance.csv", table.to_csv(index=False))
    # read once per solution: the Search table and summary.json show both
    searches = {k: search_state(a.replay.solution.folder) for k, a in analyses.items()}
    terms = {k: fitness_terms(a.replay) for k, a in analyses.items()}
    chatter = {k: _chatter(a) for k, a in analyses.items()}
    splits = {k: energy_split(a.replay.evaluation.record, a.metrics["motion_start_s"],
                              a.events.end)
              for k, a in analyses.items()}
    if splits:
        atomic_write_text(out / "energy_split.csv", energy_split_frame(splits).round(
            {"motion_s": 3}).to_csv(index=False, float_format="%.6g"))
    peaks = measure_knee_peaks(analyses)
    if peaks:
        atomic_write_text(out / "knee_peak.csv", knee_peak_frame(peaks).to_csv(index=False))
        figures.knee_peak_figure(peaks, out / "figures" / "knee_peak.png")
        figs["knee_peak"] = "figures/knee_peak.png"
    wall = time.perf_counter() - wall0
    summary = {c.key: {"solution": states[c.key],
                       "metrics": analyses[c.key].metrics if c.key in analyses else None,
                       "checks": {x.name: x.label for x in checks.get(c.key, [])},
                       "search": _search_json(searches.get(c.key)),
                       "fitness_terms": _terms_json(terms.get(c.key)),
                       "energy_split": asdict(splits[c.key]) if c.key in splits else None,
                       "chatter": [asdict(x) for x in chatter[c.key]]
                       if isinstance(chatter.get(c.key), list) else chatter.get(c.key),
                       "knee_peak": _finite(asdict(peaks[c.key]))
                       if isinstance(peaks.get(c.key), KneePeak) else peaks.get(c.key)}
               for c in study.conditions}
    atomic_write_text(out / "summary.json", json.dumps(
        {"study": study.name, "wall_time_s": wall, "conditions": summary,
         "across": {x.name: x.label for x in across}}, indent=2, default=_json) + "\n")
    atomic_write_text(out / "index.html",
                      _page(study, frame, states, checks, across, analyses, figs, wall, searches,
                            terms, peaks, chatter, splits))
    say(_across_summary(across, study.explains))
    say(f"report: {out / 'index.html'} ({wall:.0f} s)")
    return StudyReport(analyses=analyses, states=states, checks=checks, across=across,
                       table3=frame, index=out / "index.html", figures=figs)


def _across_summary(across, explains) -> str:
    """The log's word on the checks across conditions: how many pass, and each failure
    with the note that explains it."""
    passed, judged, failures = across_verdict(across, explains)
    if not judged:
        return "across conditions: no check judged (each needs its conditions' solutions)"
    lines = [f"across conditions: {passed} of {judged} checks pass"]
    lines += [f"  FAIL {x.name}: {x.value}" + (f" (why: note {note})" if note is not None else "")
              for x, note in failures]
    return "\n".join(lines)


def _chatter(a):
    """The muscles with the most chatter, or why it could not be measured (a rise too short
    to resample leaves the rest of the report standing)."""
    try:
        return solution_chatter(a)[:CHATTER_SHOWN]
    except ValueError as e:
        return f"not measured: {e}"


def _search_json(st) -> Optional[dict]:
    return None if st is None else _finite(dict(vars(st), converged=st.converged))


def _terms_json(t) -> Optional[dict]:
    if t is None:
        return None
    return _finite(dict(fitness=t.fitness, effort=t.effort, effort_share=t.effort_share,
                        largest=dict(t.largest[:5])))


def _finite(d: dict) -> dict:
    """NaN and infinities as null: summary.json stays strict JSON."""
    return {k: None if isinstance(v, float) and not math.isfinite(v) else v
            for k, v in d.items()}


def _json(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    return str(v)


assert all(isinstance(c, str) for c in KINEMATICS_COLUMNS)
