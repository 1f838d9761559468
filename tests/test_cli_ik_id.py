"""``stsbio ik`` and ``stsbio id`` on the command line."""
from __future__ import annotations

import numpy as np
import pytest

from stsbio.cli import main
from stsbio.io import read_storage

GAIT10 = "data/opensim_gait10"
WALK3D = "data/opensim_walk3d"


def test_ik_then_id(shared_dir, tmp_path, capsys):
    d = shared_dir / GAIT10
    out = tmp_path / "walk.mot"
    rc = main(["ik", str(d / "subject01.osim"), str(d / "example_gait10_subject01_walk.trc"),
               "--tasks", str(d / "gait10_walk_Setup_IK.xml"), "--out", str(out),
               "--start", "0.5", "--end", "0.9"])
    text = capsys.readouterr().out
    assert rc == 0 and "25 frames, 31 markers tracked" in text
    motion = read_storage(out)
    assert motion.attrs["in_degrees"] and len(motion) == 25
    assert motion.attrs["name"] == "Coordinates"
    # OpenSim's own result for these frames (shipped; accuracy 1e-5)
    ref = read_storage(d / "example_gait10_subject01_walk_ik.mot").loc[0.49:0.91]
    assert np.abs(motion["knee_angle_r"].to_numpy() - ref["knee_angle_r"].to_numpy()).max() < 0.1
    errors = read_storage(tmp_path / "walk_ik_marker_errors.sto")
    assert list(errors.columns) == ["total_squared_error", "marker_error_RMS", "marker_error_max"]
    assert 0.03 < errors["marker_error_RMS"].mean() < 0.04
    forces = tmp_path / "walk_id.sto"
    rc = main(["id", str(d / "subject01.osim"), str(out), "--out", str(forces)])
    assert rc == 0
    tau = read_storage(forces)
    assert "knee_angle_r_moment" in tau.columns and "pelvis_ty_force" in tau.columns
    assert len(tau) == 25 and np.isfinite(tau.to_numpy()).all()
    # no ground forces given: the pelvis carries the whole weight (plus inertia)
    assert 300 < tau["pelvis_ty_force"].mean() < 1500


def test_id_with_loads(shared_dir, tmp_path, capsys):
    d = shared_dir / WALK3D
    ik = tmp_path / "walk3d.mot"
    assert main(["ik", str(d / "subject_walk_scaled.osim"), str(d / "markers_walk.trc"),
                 "--tasks", str(d / "ik_tasks_walk.xml"), "--out", str(ik),
                 "--start", "0.6", "--end", "0.8"]) == 0
    assert "warning" in capsys.readouterr().out  # the *Ground markers are not in the file
    out = tmp_path / "walk3d_id.sto"
    assert main(["id", str(d / "subject_walk_scaled.osim"), str(ik), "--loads",
                 str(d / "grf_walk.xml"), "--out", str(out), "--lowpass", "6"]) == 0
    tau = read_storage(out)
    # with the GRF the pelvis residual force is a small fraction of body weight
    assert np.abs(tau["pelvis_ty_force"]).mean() < 0.25 * 9.81 * 75


def test_bad_files_give_one_line_errors(tmp_path, shared_dir, capsys):
    bad = tmp_path / "bad.trc"
    lines = (shared_dir / GAIT10 / "example_gait10_subject01_walk.trc").read_text().splitlines()
    bad.write_text("\n".join(lines[:10] + [lines[10][:40]]) + "\n")
    rc = main(["ik", str(shared_dir / GAIT10 / "subject01.osim"), str(bad),
               "--out", str(tmp_path / "x.mot")])
    err = capsys.readouterr().err
    assert rc == 2 and "bad.trc:" in err and "error" in err
    assert not (tmp_path / "x.mot").exists()
    tasks = tmp_path / "tasks.xml"
    tasks.write_text("<IKTaskSet><objects>\n<IKMarkerTask name='A'><apply>maybe</apply>"
                     "</IKMarkerTask></objects></IKTaskSet>")
    rc = main(["ik", str(shared_dir / GAIT10 / "subject01.osim"),
               str(shared_dir / GAIT10 / "example_gait10_subject01_walk.trc"),
               "--tasks", str(tasks), "--out", str(tmp_path / "x.mot")])
    assert rc == 2 and "tasks.xml:2:" in capsys.readouterr().err
