"""The study replay and report (issue 7): planar report, sts3d missing rows, --optimize."""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from stsbio.study import StudyError, load_study, resolve_study
from stsbio.study.definition import shipped_studies_dir
from stsbio.study.replay import find_solution
from stsbio.study.report import NOT_OPTIMIZED, write_study_report

PLANAR = load_study("planar")


def _tiny_scenario_toml(tmp: Path, seat: str = "normal", init: str | None = None) -> str:
    from stsbio.scenario import load_scenario
    base = load_scenario(PLANAR.conditions[0].scenario)
    sc = base.with_changes(
        simulation={"duration": 0.2, "fall_after": 0.1}, chair={"seat": seat},
        pose={"seat": seat}, optimizer={"popsize": 4, "max_generations": 2},
        controller={"init": init or str(base.path(base["controller"]["init"]).resolve())})
    return sc.to_toml()


def _tiny_study(tmp: Path, conditions=("normal",)) -> Path:
    lines = ['name = "tiny"', 'title = "tiny planar study"']
    for c in conditions:
        init = None if c == "normal" else "results/AC_normal/best.par"
        (tmp / f"AC_{c}.toml").write_text(_tiny_scenario_toml(tmp, "low" if c == "low"
                                                              else "normal", init))
        lines += ["[[conditions]]", 'strategy = "AC"', f'condition = "{c}"',
                  f'scenario = "AC_{c}.toml"', f'solution = "results/AC_{c}"']
    (tmp / "study.toml").write_text("\n".join(lines) + "\n")
    return tmp / "study.toml"


@pytest.fixture(scope="module")
def planar_report(tmp_path_factory):
    study = PLANAR
    if find_solution(study.conditions[0].solution) is None:
        # no shipped planar solution here: make a tiny one
        from stsbio.study.batch import optimize_study
        tmp = tmp_path_factory.mktemp("tiny")
        study = load_study(_tiny_study(tmp))
        optimize_study(study, evaluator="serial", progress=False, log=None)
    out = tmp_path_factory.mktemp("report")
    return study, out, write_study_report(study, out, fps=10, log=None)


def test_locator_finds_shipped_studies():
    assert resolve_study("planar") == shipped_studies_dir() / "planar" / "study.toml"
    assert len(load_study("sts3d").conditions) == 12
    with pytest.raises(FileNotFoundError, match="shipped: .*planar"):
        resolve_study("no_such_study")


def test_bad_study_file_names_file_and_key(tmp_path):
    p = tmp_path / "study.toml"
    p.write_text('[[conditions]]\nstrategy = "XX"\ncondition = "normal"\nscenario = "a.toml"\n'
                 'solution = "r"\n')
    with pytest.raises(StudyError, match=r"study.toml: \[\[conditions\]\] #1: strategy"):
        load_study(p)
    p.write_text('bogus = 1\n')
    with pytest.raises(StudyError, match="bogus"):
        load_study(p)


def test_table3_matches_replayed_measures(planar_report):
    study, out, rep = planar_report
    t3 = pd.read_csv(out / "table3.csv")
    for col in ("strategy", "condition", "solution", "metabolic_energy_J",
                "thesis_metabolic_energy_J", "peak_push_off_bw", "thesis_peak_push_off_bw",
                "peak_knee_load_bw", "thesis_peak_knee_load_bw"):
        assert col in t3.columns
    row = t3.iloc[0]
    a = rep["analyses"][study.conditions[0].key]
    # the planar solution is replayed; it fails some 3-D study checks, which Table 3 names
    fails = [k.name for k in rep["checks"][study.conditions[0].key] if k.passed is False]
    assert row.solution == ("replayed" if not fails else
                            f"replayed, not a solution (fails: {', '.join(fails)})")
    # the energy is Wang2012 (basal included, SCONE's work term: the fibers' active force)
    # over the STS motion (thesis 3.6): from the initial position (the simulation's start) to
    # the end of the rise; from the detected onset in metabolic_energy_rise_J; over the whole
    # simulation, within a few per cent of the scenario's own Wang2012 measure (its work
    # term the tendon force's)
    ev = a.replay.evaluation
    from stsbio.measures import Wang2012
    scone = dict(work_force="active")
    assert row.metabolic_energy_sim_J == pytest.approx(Wang2012(**scone).value(ev.record),
                                                       rel=1e-5)
    assert row.metabolic_energy_sim_J == pytest.approx(ev.values["Wang2012"], rel=0.05)
    assert row.metabolic_energy_sim_J != pytest.approx(ev.values["Wang2012"], rel=1e-6)
    assert a.metrics["motion_start_s"] == pytest.approx(float(ev.record.t[0]))
    motion = Wang2012(start_time=float(ev.record.t[0]), stop_time=a.events.end,
                      **scone).value(ev.record)
    rise = Wang2012(start_time=a.events.start, stop_time=a.events.end, **scone).value(ev.record)
    assert row.metabolic_energy_J == pytest.approx(motion, rel=1e-5)
    assert row.metabolic_energy_rise_J == pytest.approx(rise, rel=1e-5)
    assert 0 < row.metabolic_energy_rise_J < row.metabolic_energy_J < row.metabolic_energy_sim_J
    assert row.peak_knee_load_bw == pytest.approx(a.metrics["peak_knee_load_bw"], rel=1e-5)
    assert 0.5 < row.peak_knee_load_bw < 50
    assert math.isnan(row.peak_push_off_bw)         # AC: no push-off reported
    assert row.thesis_metabolic_energy_J == pytest.approx(1192.0)
    assert row.thesis_peak_knee_load_bw == pytest.approx(6.01)


def test_kinematics_csv_shape_and_signs(planar_report):
    study, out, rep = planar_report
    k = pd.read_csv(out / "kinematics" / f"{study.conditions[0].key}.csv")
    assert len(k) == 101
    assert k["percent"].iloc[0] == 0 and k["percent"].iloc[-1] == 100
    for c in ("pelvis_tilt", "lumbar_extension", "hip_flexion_r", "knee_angle_r",
              "ankle_angle_r", "arm_flex_r", "elbow_flex_r"):
        assert c in k.columns
    # seated at 0 %: hip and knee flexed (positive, Rajagopal2016), about 90 deg at the knee
    assert k["knee_angle_r"].iloc[0] > 45 and k["hip_flexion_r"].iloc[0] > 30
    # and the model's own knee angle is negative in flexion
    a = rep["analyses"][study.conditions[0].key]
    q0 = a.replay.evaluation.record.coordinate("knee_angle_r")[0]
    assert q0 < 0
    assert k["arm_flex_r"].isna().all()            # the planar model has no arms


def test_figures_and_outputs_written(planar_report):
    study, out, rep = planar_report
    key = study.conditions[0].key
    for rel in (f"motion/{key}_frames.png", f"motion/{key}.gif", "figures/figure7.png",
                "figures/AC_angles.png", "figures/AC_activations.png", "figures/AC_forces.png",
                f"opensim/{key}.mot", f"opensim/{key}.osim", "index.html", "acceptance.csv",
                "table3.md", "summary.json"):
        p = out / rel
        assert p.is_file() and p.stat().st_size > 200, rel
    assert (out / "figures/figure7.png").read_bytes()[:4] == b"\x89PNG"
    from stsbio.io import read_storage
    mot = read_storage(out / "opensim" / f"{key}.mot")
    assert "knee_angle_r" in mot.columns and mot.attrs.get("in_degrees", True)
    acc = pd.read_csv(out / "acceptance.csv", keep_default_na=False)
    assert {"stands", "stands upright", "no fall", "peak vertical GRF", "metabolic energy"} <= set(acc["check"])
    assert set(acc["result"]) <= {"pass", "FAIL", "n/a", "info"}
    past = acc.loc[acc["check"] == "keeps standing past the window", "result"]
    assert len(past) and (past == "info").all()
    # how its run stopped and what its fitness is made of: beside the checks, in the page
    # and in summary.json
    search = acc.loc[acc["check"] == "search converged", "result"]
    assert len(search) and (search == "info").all()
    page = (out / "index.html").read_text()
    assert "<h2>Search: convergence and fitness terms</h2>" in page and "of which effort" in page
    summary = json.loads((out / "summary.json").read_text())["conditions"][key]
    assert summary["search"]["generations"] >= 1 and summary["search"]["converged"] in (True, False)
    terms = summary["fitness_terms"]
    assert 0 < terms["effort"] <= terms["fitness"] and 0 < terms["effort_share"] <= 1
    # the knee load's peak and what makes it: a table on the page, a CSV, summary.json
    assert "<h2>Knee load at its peak</h2>" in page and "figures/knee_peak.png" in page
    assert (out / "figures" / "knee_peak.png").read_bytes()[:4] == b"\x89PNG"
    peak = summary["knee_peak"]
    kp = pd.read_csv(out / "knee_peak.csv")
    assert list(kp["solution"]) == [c.key for c in study.conditions if c.key in rep["analyses"]]
    assert peak["load_bw"] == pytest.approx(rep["analyses"][key].metrics["peak_knee_load_bw"])
    assert peak["extensor_moment_Nm"] > 0 and peak["side"] in ("r", "l")
    # Table 3's energy split by muscle group: it sums to Table 3's energy
    split = summary["energy_split"]
    assert sum(split["energy_J"].values()) == pytest.approx(
        rep["analyses"][key].metrics["metabolic_energy_J"], rel=1e-9)
    es = pd.read_csv(out / "energy_split.csv")
    assert list(es["solution"]) == list(rep["analyses"]) and "Where the rise's energy goes" in page
    # the reflex chatter of its activations over the rise: on the page and in summary.json
    ch = summary["chatter"]
    assert len(ch) == 6 and ch[0]["rms"] >= ch[-1]["rms"] >= 0
    assert "Reflex chatter over the rise" in page and ch[0]["muscle"] in page


def test_sts3d_missing_solutions_are_listed(tmp_path):
    study = load_study("sts3d")
    study.conditions = [dataclasses.replace(c, solution=tmp_path / "none" / c.key)
                        for c in study.conditions]
    rep = write_study_report(study, tmp_path / "out", animation=False, log=None)
    t3 = pd.read_csv(tmp_path / "out" / "table3.csv")
    assert len(t3) == 12 and (t3["solution"] == NOT_OPTIMIZED).all()
    assert t3["metabolic_energy_J"].isna().all()    # never made up
    assert t3.loc[(t3.strategy == "AP") & (t3.condition == "low"),
                  "thesis_peak_push_off_bw"].item() == pytest.approx(0.238)
    page = (tmp_path / "out" / "index.html").read_text()
    assert page.count(NOT_OPTIMIZED) >= 12
    acc = pd.read_csv(tmp_path / "out" / "acceptance.csv")
    assert (acc[acc.check == "solution"]["result"] == "FAIL").sum() == 12
    assert all(c.passed is None for c in rep["across"])
    # each adaptation check names the note that says why ours differ (notes 5-7)
    across = acc[acc.scope == "study"].set_index("check")["note"]
    assert across["AS: low seat costs more"] == 5 and across["TP: unloading lowers the knee load"] == 6
    assert across["AP: lowest knee load at the normal seat"] == 7
    assert "<p id='note-7'><b>(7)</b> AP&#x27;s knee at the normal seat" in page
    assert "<a href='#note-5'>" in page
    # the verdict first: no solution passes its own checks, no check across is judged
    assert page.index("<h2 id='glance'>At a glance</h2>") < page.index("<h2>Table 3</h2>")
    assert "<b>0 of 12</b> solutions pass every check of their own" in page
    assert "Across conditions: no check judged." in page


def test_optimize_wiring_warm_starts_and_documents(tmp_path):
    from stsbio.cli import main
    from stsbio.control import ParameterSet
    study_file = _tiny_study(tmp_path, ("normal", "low"))
    rc = main(["study", "--study", str(study_file), "--out", str(tmp_path / "rep"),
               "--optimize", "--serial", "--max-generations", "2", "--no-animation"])
    assert rc == 0
    for c in ("normal", "low"):
        f = tmp_path / "results" / f"AC_{c}"
        assert (f / "best.par").is_file() and (f / "scenario.toml").is_file()
        assert "study" in (f / "command.txt").read_text()
        assert float((f / "wall_time").read_text().split()[0]) > 0
    # the low seat started from the normal seat's best
    init = ParameterSet.read_par(tmp_path / "results" / "AC_low" / "init.par")
    best = ParameterSet.read_par(tmp_path / "results" / "AC_normal" / "best.par")
    n = "P1.duration"
    assert init[n] == pytest.approx(best[n])
    t3 = pd.read_csv(tmp_path / "rep" / "table3.csv")
    # 0.2 s runs do not stand: they are replayed and said to be no solution
    assert all(v.startswith("replayed, not a solution (fails: stands") for v in t3["solution"])


def test_motion_frames_are_in_time_order():
    from types import SimpleNamespace as NS
    from stsbio.study.figures import _frame_times
    rec = NS(t=np.array([0.0, 3.0]))

    def frames(st):
        a = NS(replay=NS(evaluation=NS(record=rec), state_transition=st),
               events=NS(start=0.3, duration=1.2))
        return _frame_times(a)
    late = frames(1.17)                        # after 50 % of the rise (0.9 s)
    assert [x[0] for x in late] == ["1: initial", "2: 50 % motion", "3: state transition",
                                    "4: final"]
    assert [x[1] for x in late] == pytest.approx([0.0, 0.9, 1.17, 3.0])
    assert [x[0] for x in frames(0.5)][1] == "2: state transition"
    missing = frames(None)
    assert missing[1][0] == "2: state transition" and np.isnan(missing[1][1])


def test_optimize_runs_a_conditions_stages_first(tmp_path):
    """A condition's stages (the low seat in steps) run before it, into results/<stage>,
    and the condition starts from the last stage's best."""
    from stsbio.control import ParameterSet
    from stsbio.scenario import load_scenario
    from stsbio.study.batch import optimize_study
    study_file = _tiny_study(tmp_path, ("normal", "low"))
    (tmp_path / "stages").mkdir()
    step = load_scenario(tmp_path / "AC_low.toml").with_changes(
        name="AC_low_step", controller={"init": str(tmp_path / "results" / "AC_normal" / "best.par")})
    (tmp_path / "stages" / "AC_low_step.toml").write_text(step.to_toml())
    text = study_file.read_text().replace('solution = "results/AC_low"',
                                          'solution = "results/AC_low"\nstages = ["stages/AC_low_step.toml"]')
    study_file.write_text(text)
    study = load_study(study_file)
    assert study.condition("AC", "low").stages == (tmp_path / "stages" / "AC_low_step.toml",)
    walls = optimize_study(study, evaluator="serial", progress=False, log=None)
    assert set(walls) == {"AC_normal", "AC_low_step", "AC_low"}
    stage = ParameterSet.read_par(tmp_path / "results" / "AC_low_step" / "best.par")
    init = ParameterSet.read_par(tmp_path / "results" / "AC_low" / "init.par")
    assert init["P1.duration"] == pytest.approx(stage["P1.duration"])
    # a missing stage file is named
    study_file.write_text(text.replace("AC_low_step.toml", "nope.toml"))
    with pytest.raises(ValueError, match="nope.toml"):
        load_study(study_file)


def test_curve_titles_name_the_variables(planar_report, tmp_path):
    from stsbio.study import figures
    study, out, rep = planar_report
    a = rep["analyses"][study.conditions[0].key]
    fig = figures.strategy_curves("AC", {"normal": a}, "forces", tmp_path / "f.png",
                                  not_solutions={"normal"})
    titles = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    assert titles and all(t in figures.FORCES.values() for t in titles), titles
    labels = [ln.get_label() for ln in fig.axes[0].lines if not ln.get_label().startswith("_")]
    assert labels == ["normal (not a solution)"]
    assert fig._suptitle.get_text() == "AC: forces over the rise"
    # with two conditions the ST/SO lines are the normal seat's, and the title says so
    two = figures.strategy_curves("AC", {"unloaded": a, "normal": a}, "forces",
                                  tmp_path / "f2.png")
    assert two._suptitle.get_text().endswith("(ST, SO: normal)")


def test_figure7_rows_name_the_variables(planar_report, tmp_path):
    from stsbio.study import figures
    study, out, rep = planar_report
    key = study.conditions[0].key
    fig = figures.figure7({key: rep["analyses"][key]}, ["AC"], tmp_path / "f7.png",
                          not_solutions={key})
    assert [ax.get_ylabel() for ax in fig.axes] == [lab for _, lab in figures.F7_VARIABLES]


def test_table3_push_off_is_where_each_strategy_pushes():
    """AP's push-off (total and per arm) is its armrest force, TP's its thigh push; AC and
    AS report none, even where their forearms touched the thighs."""
    from types import SimpleNamespace
    from stsbio.study.table3 import table3_frame
    study = load_study("sts3d")
    m = {"peak_push_off_bw": 0.5, "peak_push_off_r_bw": 0.3, "peak_push_off_l_bw": 0.2,
         "peak_armrest_bw": 0.35, "peak_armrest_r_bw": 0.18, "peak_armrest_l_bw": 0.17}
    keys = ("AP_normal", "TP_normal", "AC_normal")
    t3 = table3_frame(study, {k: SimpleNamespace(metrics=m) for k in keys},
                      {c.key: "replayed" for c in study.conditions})
    row = {f"{r.strategy}_{r.condition}": r for r in t3.itertuples()}
    ap, tp, ac = (row[k] for k in keys)
    assert (ap.peak_push_off_bw, ap.peak_push_off_r_bw, ap.peak_push_off_l_bw) == (0.35, 0.18, 0.17)
    assert (tp.peak_push_off_bw, tp.peak_push_off_r_bw, tp.peak_push_off_l_bw) == (0.5, 0.3, 0.2)
    assert math.isnan(ac.peak_push_off_bw) and math.isnan(ac.peak_push_off_r_bw)


def test_optimize_runs_final_after_the_chain_and_in_dependency_order(tmp_path):
    """A condition's ``final`` scenario goes into its solution folder from the last stage's
    best; a condition whose runs start from another's solution runs after it, whatever the
    file's order; ``fresh_copy`` optimizes a copy without the results."""
    from stsbio.scenario import load_scenario
    from stsbio.study.batch import fresh_copy, optimize_study
    study_file = _tiny_study(tmp_path, ("normal", "low"))
    (tmp_path / "stages").mkdir()
    base = load_scenario(tmp_path / "AC_low.toml")
    (tmp_path / "stages" / "AC_low_last.toml").write_text(
        base.with_changes(name="AC_low_last", search={"states": ["P2"]}, controller={
            "init": "../results/AC_normal/best.par"}).to_toml())
    text = study_file.read_text().replace(
        'solution = "results/AC_low"', 'solution = "results/AC_low"\n'
        'final = "stages/AC_low_last.toml"')
    # a TP_normal listed first that starts from AC_normal's solution must run after it
    (tmp_path / "TP_normal.toml").write_text(base.with_changes(
        name="TP_normal", chair={"seat": "normal"}, pose={"seat": "normal"}).to_toml())
    head, rest = text.split("[[conditions]]", 1)
    study_file.write_text(head + '[[conditions]]\nstrategy = "TP"\ncondition = "normal"\n'
                          'scenario = "TP_normal.toml"\nsolution = "results/TP_normal"\n'
                          '[[conditions]]' + rest)
    study = load_study(study_file)
    assert [c.key for c in study.conditions] == ["TP_normal", "AC_normal", "AC_low"]
    assert [c.key for c in study.ordered_for_optimization()] == [
        "AC_normal", "TP_normal", "AC_low"]
    copy = fresh_copy(study, tmp_path / "copy")
    assert not (tmp_path / "copy" / "results").exists()
    assert copy.root == (tmp_path / "copy").resolve() and copy.name == "tiny"
    walls = optimize_study(copy, evaluator="serial", progress=False, log=None)
    assert list(walls) == ["AC_normal", "TP_normal", "AC_low"]
    ran = load_scenario(tmp_path / "copy" / "results" / "AC_low" / "scenario.toml")
    assert ran.name == "AC_low_last" and ran["search"]["states"] == ["P2"]
    assert not (tmp_path / "results").exists()            # the original is left alone
    assert fresh_copy(study, tmp_path / "copy").root == copy.root   # reused: resumes
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "x.txt").write_text("x")
    with pytest.raises(ValueError, match="not empty"):
        fresh_copy(study, tmp_path / "other")
