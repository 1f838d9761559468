"""Scenario files, the simulation objective and the optimize/evaluate/controller commands."""
from __future__ import annotations

import json
import pickle
from pathlib import Path

import numpy as np
import pytest

from scenario_cases import write_short_scenario
from stsbio.control.search_space import ARM_PARAMETER
from stsbio.scenario import (ScenarioError, SimulationObjective, from_dict, load_scenario,
                             optimize_scenario)

REPO = Path(__file__).resolve().parents[1]
PLANAR = REPO / "studies" / "planar" / "H1120_normal.toml"

@pytest.fixture()
def short_scenario(tmp_path):
    return write_short_scenario(tmp_path)


def test_planar_study_scenario_loads_and_builds():
    sc = load_scenario(PLANAR)
    assert sc.name == "H1120_normal" and sc["simulation"]["duration"] == 3.0
    obj = SimulationObjective(sc)
    t = obj.template
    # H1120 gains, symmetric: 249 parameters (the hand count is in test_reflex_controller)
    assert len(t) == 249 and t.n_free == 249
    # the initial guess came from the .par (a value no prior has)
    assert t["P1.duration"] == pytest.approx(0.45279126, rel=1e-6)


@pytest.mark.parametrize("text,match", [
    ("name='x'\n[model]\nfile='H1120_planar'\n[chair]\nseats='low'\n[[measures]]\ntype='Survival'",
     r"\[chair\] unknown key\(s\) \['seats'\]"),
    ("name='x'\n[model]\nfile='H1120_planar'\n[simulation]\ndt='fast'\n[[measures]]\ntype='Survival'",
     r"\[simulation\] dt = 'fast': expected float"),
    ("name='x'\n[model]\nfile='H1120_planar'", "at least one \\[\\[measures\\]\\]"),
    ("name='x'\n[model]\nfile='H1120_planar'\n[[measures]]\ntype='Height'",
     r"\[\[measures\]\] #1: unknown measure type 'Height'"),
    ("name='x'\n[[measures]]\ntype='Survival'", r"\[model\] file is required"),
    ("name='x'\n[model]\nfile='H1120_planar'\n[controller]\ngains='mine'\n[[measures]]\ntype='Survival'",
     "gains = 'mine'"),
    ("name = \n", "not valid TOML"),
    ("name='x'\n[model]\nfile='H1120_planar'\n[pose]\ncoordinates_deg={knee_angle_r='bent'}"
     "\n[[measures]]\ntype='Survival'", r"\[pose\] coordinates_deg = .*expected a table"),
    # two measures of one name: the second's score would replace the first's
    ("name='x'\n[model]\nfile='H1120_planar'\n[[measures]]\ntype='Survival'\n"
     "[[measures]]\ntype='PelvisHeight'\nname='Survival'",
     r"\[\[measures\]\] #2: name 'Survival' is already measure #1's"),
    ("name='x'\n[model]\nfile='H1120_planar'\n[[measures]]\ntype='Survival'\n"
     "[[measures]]\ntype='Survival'", r"#2: name 'Survival' is already measure #1's"),
])
def test_bad_scenarios_name_the_file_and_key(tmp_path, text, match):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ScenarioError, match=match) as err:
        load_scenario(p)
    assert str(p) in str(err.value)


def test_pose_coordinates_deg_override_the_recipe():
    from stsbio.scenario.setup import build
    sc = load_scenario(PLANAR)
    base = build(sc)
    i = base.model.coordinate_names.index("lumbar_extension")
    over = build(sc.with_changes(pose={"coordinates_deg": {"lumbar_extension": -30.0}}))
    assert np.degrees(over.initial_q["lumbar_extension"]) == pytest.approx(-30.0)
    assert base.initial_q["lumbar_extension"] != pytest.approx(over.initial_q["lumbar_extension"])
    assert i >= 0 and over.initial_q["knee_angle_r"] == base.initial_q["knee_angle_r"]
    for name, match in (("elbow_flex_r", "no coordinate 'elbow_flex_r'"),
                        ("pelvis_tx", "'pelvis_tx' is translational")):
        with pytest.raises(ScenarioError, match=match) as err:
            build(sc.with_changes(pose={"coordinates_deg": {name: 10.0}}))
        assert "[pose]" in str(err.value)


def test_toml_round_trip_and_changes(short_scenario):
    sc = load_scenario(short_scenario)
    again = from_dict(__import__("tomllib").loads(sc.to_toml()))
    assert again.sections == sc.sections and again.measures == sc.measures
    low = sc.with_changes(chair={"seat": "low"}, name="low")
    assert low["chair"]["seat"] == "low" and low.name == "low" and sc["chair"]["seat"] == "normal"


def test_objective_is_deterministic_and_picklable(short_scenario):
    obj = SimulationObjective(load_scenario(short_scenario))
    x = obj.template.mean[obj.template.free]
    f1, m1 = obj(x)
    clone = pickle.loads(pickle.dumps(obj))
    assert clone._setup is None                      # the model is rebuilt, not shipped
    f2, m2 = clone(x)
    assert f1 == f2 and m1 == m2
    assert set(m1) >= {"PelvisHeight", "CubedMuscleActivation", "Wang2012", "end_time"}
    ev = obj.evaluate(x)
    assert ev.fitness == pytest.approx(f1)
    assert ev.fitness == pytest.approx(sum(ev.scores.values()))
    assert not ev.terminated_early and ev.end_time == pytest.approx(0.15)
    # a different candidate changes the result
    f3, _ = obj(x * 1.5)
    assert f3 != f1


def test_fall_terminates_and_is_reported(tmp_path, short_scenario):
    text = short_scenario.read_text().replace("duration = 0.15",
                                              "duration = 0.3\nfall_height = 5.0\nfall_after = 0.1")
    p = tmp_path / "fall.toml"
    p.write_text(text)
    ev = SimulationObjective(load_scenario(p)).evaluate()
    assert ev.terminated_early and ev.status == "terminated" and "fell" in ev.message
    assert 0.1 <= ev.end_time <= 0.12


def test_optimize_writes_results_and_best(tmp_path, short_scenario):
    sc = load_scenario(short_scenario)
    out = tmp_path / "run"
    res = optimize_scenario(sc, out, (1,), evaluator="serial", progress=False)
    assert res.generations == 2 and np.isfinite(res.best_fitness)
    files = {p.name for p in out.iterdir()}
    assert {"history.csv", "checkpoint.pkl", "scenario.toml", "init.par", "best.sto", "best.par",
            "best_measures.json"} <= files
    assert any(n.endswith(".par") and n[0].isdigit() for n in files)
    best = json.loads((out / "best_measures.json").read_text())
    assert best["fitness"] == pytest.approx(res.best_fitness)
    # the copied scenario replays the best .par to the same fitness
    from stsbio.cli import main
    par = sorted(p for p in out.glob("[0-9]*.par"))[-1]
    import contextlib, io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["evaluate", str(out / "scenario.toml"), "--par", str(par), "--json"]) == 0
    assert json.loads(buf.getvalue())["fitness"] == pytest.approx(res.best_fitness, rel=1e-9)


def test_controller_describe_lists_every_parameter(capsys):
    from stsbio.cli import main
    assert main(["controller", "describe", str(PLANAR), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["count"] == len(info["parameters"]) == 249
    by = {r["name"]: r for r in info["parameters"]}
    vas = by["P1.VAS.KF"]
    assert vas["category"] == "monosynaptic" and vas["sensor"] == "F" and vas["delay_ms"] == 20
    assert by["P1.VAS-HAM.KL"]["delay_ms"] == 20 and by["P1.GAS.KL"]["delay_ms"] == 35
    assert sum(info["by_category"].values()) == 249


def _optimize_then_signal(cmd, cwd, out, ready, sig, stderr=None):
    """Start `stsbio optimize` (``cmd``), wait until ``ready(status.json)``, send ``sig``;
    returns the exit status.  cwd: not the checkout, so `-m stsbio` is the installed
    package (with its shim).  ``stderr``: a file to keep the process's stderr in."""
    import os
    import subprocess
    import time
    err = open(stderr, "wb") if stderr else subprocess.PIPE
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, cwd=cwd)
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                if ready(json.loads((out / "status.json").read_text())):
                    break
            except (FileNotFoundError, json.JSONDecodeError, KeyError):
                pass
            assert proc.poll() is None, (proc.stderr.read().decode() if proc.stderr
                                         else Path(stderr).read_text())
            assert time.monotonic() < deadline, "no progress"
            time.sleep(0.01)
        os.kill(proc.pid, sig)
        return proc.wait(60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        if stderr:
            err.close()


def test_cli_optimize_resumes_after_kill_minus_9(tmp_path, short_scenario):
    """kill -9 in the middle of `stsbio optimize`, then `--resume`: the history goes on with
    a gap of at most one generation and the best is kept."""
    import csv
    import signal
    import subprocess
    import sys
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "stsbio", "optimize", str(short_scenario), "--out", str(out),
           "--serial", "--max-generations", "12", "--quiet"]
    _optimize_then_signal(cmd, tmp_path, out, lambda st: st["generation"] >= 4, signal.SIGKILL)
    before = list(csv.DictReader(open(out / "history.csv")))
    best_before = min(float(r["best"]) for r in before)
    done = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=300,
                          cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    after = list(csv.DictReader(open(out / "history.csv")))
    gens = [int(r["generation"]) for r in after]
    assert gens == list(range(len(gens))) and len(gens) == 12
    assert [r["best"] for r in after[:len(before)]] == [r["best"] for r in before]
    assert float(after[-1]["best_so_far"]) <= best_before


def test_cli_optimize_writes_the_newest_best_when_terminated(tmp_path, short_scenario):
    """SIGTERM (kill, pkill, a cluster's time limit) ends `stsbio optimize` cleanly: best.par
    and best_measures.json are the best so far, not the last one the 60 s throttle wrote."""
    import signal
    import sys
    from stsbio.control import ParameterSet
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "stsbio", "optimize", str(short_scenario), "--out", str(out),
           "--serial", "--max-generations", "200", "--quiet"]
    # until a best newer than generation 0's (which is written at once)
    rc = _optimize_then_signal(cmd, tmp_path, out, lambda st: st["best_generation"] >= 1 and
                               st["generation"] >= st["best_generation"] + 1, signal.SIGTERM)
    assert rc == 128 + signal.SIGTERM
    st = json.loads((out / "status.json").read_text())
    written = json.loads((out / "best_measures.json").read_text())
    assert written["generation"] == st["best_generation"] >= 1
    assert written["fitness"] == pytest.approx(st["best"], rel=1e-12)
    newest = ParameterSet.read_par(out / st["best_par"])
    best = ParameterSet.read_par(out / "best.par")
    assert all(best[n] == pytest.approx(newest[n], rel=1e-12, abs=1e-15) for n in newest.names)


def test_cli_optimize_says_how_to_resume_when_interrupted(tmp_path, short_scenario):
    """Ctrl-C (SIGINT) ends `stsbio optimize` with a line on how to resume, not a traceback,
    and the run's status.json says it was interrupted."""
    import signal
    import sys
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "stsbio", "optimize", str(short_scenario), "--out", str(out),
           "--serial", "--max-generations", "200", "--quiet"]
    err = tmp_path / "stderr.txt"
    rc = _optimize_then_signal(cmd, tmp_path, out, lambda st: st["generation"] >= 2,
                               signal.SIGINT, stderr=err)
    assert rc == 128 + signal.SIGINT
    text = err.read_text()
    assert "--resume" in text and "Traceback" not in text
    assert json.loads((out / "status.json").read_text())["state"] == "interrupted"


def test_cli_optimize_runs_several_seeds_as_a_batch(tmp_path, short_scenario, capsys):
    from stsbio.cli import main
    out = tmp_path / "batch"
    assert main(["optimize", str(short_scenario), "--out", str(out), "--runs", "2",
                 "--serial", "--max-generations", "2", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "seed 1: best" in text and "seed 2: best" in text
    for s in (1, 2):
        assert (out / f"seed_{s}" / "history.csv").exists()
        assert (out / f"seed_{s}" / "best.par").exists()
    assert (out / "runs.json").exists()


def test_seat_heights_score_every_seat_and_the_fitness_is_their_mean(short_scenario):
    """``[chair] seat_heights``: the same parameters on each seat; the fitness is the mean,
    the scores ("<height>:<measure>", each / n) still sum to it, and the trajectory is the
    first (nominal) seat's."""
    sc = load_scenario(short_scenario)
    both = SimulationObjective(sc.with_changes(chair={"seat_heights": [0.514, 0.49]}))
    ev = both.evaluate()
    one = [SimulationObjective(sc.with_changes(chair={"seat_height": h})).evaluate()
           for h in (0.514, 0.49)]
    assert one[0].fitness != one[1].fitness                 # the seat matters
    assert ev.fitness == pytest.approx((one[0].fitness + one[1].fitness) / 2, rel=1e-12)
    assert sum(ev.scores.values()) == pytest.approx(ev.fitness, rel=1e-12)
    assert ev.values["0.49:PelvisHeight"] == one[1].values["PelvisHeight"]
    assert set(ev.values) == set(ev.scores) and len(ev.values) == 2 * len(one[0].values)
    np.testing.assert_array_equal(ev.record.q, one[0].record.q)
    again = pickle.loads(pickle.dumps(both))                # what a process pool gets
    assert again(None)[0] == pytest.approx(ev.fitness, rel=1e-12)
    assert "seat_heights = [0.514, 0.49]" in both.scenario.to_toml()


def test_robust_offsets_score_each_seat_again_with_the_parameter_shifted(short_scenario):
    """``[robust] offsets``: every seat once more per offset, the parameter shifted by it;
    the fitness is the mean of all the runs, the scores ("<height>@<name><offset>:<m>")
    still sum to it, and the trajectory is the first seat's unshifted run."""
    sc = load_scenario(short_scenario)
    obj = SimulationObjective(sc)
    t = obj.template
    name = "P1.RF.C0"                                       # its pre-activation
    robust = SimulationObjective(sc.with_changes(chair={"seat_heights": [0.514, 0.49]},
                                                 robust={"offsets": {name: [0.3]}}))
    ev = robust.evaluate()
    base = {n: t[n] for n in t.names}
    shifted = dict(base, **{name: base[name] + 0.3})
    runs = {f"{h:g}{tag}": SimulationObjective(sc.with_changes(chair={"seat_height": h}))
            .evaluate(x) for h in (0.514, 0.49) for tag, x in (("", base),
                                                                 (f"@{name}+0.3", shifted))}
    assert runs["0.514"].fitness != runs[f"0.514@{name}+0.3"].fitness   # the shift matters
    assert ev.fitness == pytest.approx(sum(r.fitness for r in runs.values()) / 4, rel=1e-12)
    assert sum(ev.scores.values()) == pytest.approx(ev.fitness, rel=1e-12)
    for label, r in runs.items():
        assert ev.values[f"{label}:PelvisHeight"] == r.values["PelvisHeight"]
    np.testing.assert_array_equal(ev.record.q, runs["0.514"].record.q)
    again = pickle.loads(pickle.dumps(robust))
    assert again(None)[0] == pytest.approx(ev.fitness, rel=1e-12)
    text = robust.scenario.to_toml()
    assert f'[robust]\noffsets = {{ "{name}" = [0.3] }}' in text
    assert "[robust]" not in sc.to_toml()                  # an optional section
    alone = SimulationObjective(sc.with_changes(robust={"offsets": {name: [0.3]}}))
    assert set(alone.evaluate().values) >= {"nominal:PelvisHeight", f"nominal@{name}+0.3:PelvisHeight"}
    with pytest.raises(ValueError, match=r"\[robust\] offsets: no controller parameter 'P9.x'"):
        SimulationObjective(sc.with_changes(robust={"offsets": {"P9.x": [0.1]}})).evaluate()


@pytest.mark.parametrize("section,body,match", [
    ("robust", "offsets = { 'P1.duration' = [] }", "non-empty list"),
    ("robust", "offsets = { 'P1.duration' = [0.0] }", "non-zero"),
    ("robust", "offsets = { 'P1.duration' = 0.01 }", "non-empty list"),
    ("robust", "offsets = [0.01]", "expected dict"),
    ("chair", "seat_heights = []", "non-empty list"),
    ("chair", "seat_heights = [0.5, -0.1]", "non-empty list"),
    ("chair", "seat_heights = 0.5", "non-empty list"),
    ("chair", "seat_height = 0.5\nseat_heights = [0.5, 0.48]", "give one"),
])
def test_bad_robust_offsets_and_seat_heights_are_refused(tmp_path, section, body, match):
    p = tmp_path / "s.toml"
    p.write_text(f"name='x'\n[model]\nfile='H1120_planar'\n[{section}]\n{body}\n"
                 "[[measures]]\ntype='Survival'\n")
    with pytest.raises(ScenarioError, match=rf"s\.toml: \[{section}\] .*{match}"):
        load_scenario(p)


def test_per_side_arms_started_from_a_symmetric_par_repeat_its_motion():
    """AC_normal_sided's arm muscles have per-side parameters, started from a symmetric
    controller's .par: until the search moves them, both sides hold the shared values, so
    the motion is the symmetric controller's, sample for sample."""
    sided = load_scenario(REPO / "studies" / "sts3d" / "stages" / "AC_normal_sided.toml")
    sided = sided.with_changes(simulation={"duration": 0.6})
    shared = sided.with_changes(controller={"per_side_limbs": []})
    runs = []
    for sc in (sided, shared):
        obj = SimulationObjective(sc)
        t = obj.template
        runs.append((t, obj.evaluate({n: t[n] for n in t.names}, keep_trajectory=True)))
    (ts, es), (tp, ep) = runs
    assert "P2.DEL1_r.C0" in ts and "P2.DEL1_l.C0" in ts and "P2.DEL1.C0" in tp
    assert "P2.VAS.C0" in ts and "P2.VAS_r.C0" not in ts
    assert ts["P2.DEL1_r.C0"] == ts["P2.DEL1_l.C0"] == tp["P2.DEL1.C0"]
    arm = [n for n in tp.names if tp.spec(n).is_free and ARM_PARAMETER.match(n)]
    assert arm and ts.n_free == tp.n_free + len(arm)       # each searched arm one twice
    assert es.fitness == ep.fitness
    np.testing.assert_array_equal(es.record.q, ep.record.q)


def test_a_per_side_par_for_a_symmetric_controller_is_an_error_naming_the_file():
    """AC_normal's solution names its arm parameters per side; a symmetric AS scenario
    started from it would otherwise take its arms from the template's priors, silently."""
    from stsbio.scenario.setup import build
    study = REPO / "studies" / "sts3d"
    sc = load_scenario(study / "AS_normal.toml").with_changes(
        controller={"init": str(study / "results" / "AC_normal" / "best.par")})
    with pytest.raises(ScenarioError, match=r"AS_normal\.toml: \[controller\] init: .*"
                                            r"AC_normal/best\.par: 'P1\.CORB_r\.C0'.*per_side_limbs"):
        build(sc)


def test_pose_shank_back_draws_the_feet_back():
    """``[pose] shank_back_deg``: the shanks turned back before the feet are put on the
    floor; written to TOML only when set, and a string is refused naming the key."""
    from stsbio.scenario.setup import build
    sc = load_scenario(PLANAR)
    assert "shank_back_deg" not in sc.to_toml()
    base, back = build(sc), build(sc.with_changes(pose={"shank_back_deg": 5.0}))
    assert "shank_back_deg = 5.0" in sc.with_changes(pose={"shank_back_deg": 5.0}).to_toml()
    for s in "rl":
        assert np.degrees(back.initial_q[f"ankle_angle_{s}"]
                          - base.initial_q[f"ankle_angle_{s}"]) == pytest.approx(5.0)
        assert back.initial_q[f"knee_angle_{s}"] < base.initial_q[f"knee_angle_{s}"]
    with pytest.raises(ScenarioError, match="shank_back_deg"):
        sc.with_changes(pose={"shank_back_deg": "far"})


def test_cli_optimize_score_start_scores_the_scenario_start(tmp_path, short_scenario, capsys):
    # --score-start: the start (the scenario's init) is evaluated, its .par written, and the
    # run's best is never above it; the scenario file as run records the setting
    from stsbio.cli import main
    sc = load_scenario(short_scenario)
    start = SimulationObjective(sc)
    f0 = start.evaluate(start.template.mean[start.template.free]).fitness
    out = tmp_path / "run"
    assert main(["optimize", str(short_scenario), "--out", str(out), "--serial",
                 "--max-generations", "1", "--quiet", "--score-start"]) == 0
    from stsbio.optimize import par_name
    assert sorted(p.name for p in out.glob("start_*.par")) == [par_name(-1, f0)]
    best = json.loads((out / "best_measures.json").read_text())
    assert best["fitness"] <= f0 + 1e-9
    assert "score_start = true" in (out / "scenario.toml").read_text()
    assert load_scenario(out / "scenario.toml")["optimizer"]["score_start"] is True
    # left at its default, the key is not written (the shipped scenarios keep their text)
    assert "score_start" not in sc.to_toml()
