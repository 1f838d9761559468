"""OpenCap STS1 through stsbio IK -> rise segmentation -> report (validation/opencap_sts1)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from repo_modules import load

REPO = Path(__file__).resolve().parents[1]


def _recipe():
    return load("validation/opencap_sts1/recipe.py", "opencap_recipe")


@pytest.fixture(scope="module")
def result(shared_dir, tmp_path_factory):
    d = shared_dir / "data" / "opencap_sts1_armswing"
    if not (d / "sample_markers.trc").is_file():
        pytest.skip(f"{d}/sample_markers.trc missing")
    out = tmp_path_factory.mktemp("opencap")
    return _recipe().run(out, shared_dir, verbose=False), out


def test_ik_runs_on_all_frames_with_centimetre_marker_errors(result):
    res, out = result
    ik = res["ik"]
    assert len(ik.time) == 861 and len(ik.marker_names) == 51
    assert 5e-3 < ik.marker_error_rms.mean() < 0.02   # unscaled model: ~14 mm
    assert ik.marker_error_rms.max() < 0.06
    assert (out / "experiment" / "STS1_ik.mot").is_file()
    assert (out / "STS1_ik_marker_errors.sto").is_file()


def test_ik_follows_opencaps_ik(result):
    versus = result[0]["versus"]
    assert versus.loc["knee_angle_r", "rms_deg"] < 4.0
    assert versus.loc["knee_angle_l", "rms_deg"] < 4.0
    assert versus.loc["hip_flexion_r", "rms_deg"] < 7.0
    assert versus.loc["elbow_flex_r", "rms_deg"] < 4.0
    assert versus.loc["arm_flex_r", "rms_deg"] < 6.0
    assert np.median(versus["rms_deg"]) < 3.5


def test_five_rises_segmented_like_opencaps(result):
    res, _ = result
    rises, ref = res["rises"], res["reference_rises"]
    assert len(rises) == 5 and len(ref) == 5
    for (_, ours), theirs in zip(rises.iterrows(), ref):
        assert abs(ours.start_s - theirs.start) < 0.1
        assert abs(ours.end_s - theirs.end) < 0.1
        assert abs(ours.seat_off_s - theirs.seat_off) < 0.1
    assert (np.diff(rises.start_s) > 1.2).all()


def test_report_shows_the_five_rises(result):
    res, out = result
    index = res["index"]
    assert (index.parent / "kinematics.png").stat().st_size > 50_000
    m = pd.read_csv(index.parent / "metrics.csv", index_col="variable")
    assert (m["n_rises"] == 5).all() and len(m) == 10
    assert m.loc["knee_angle_r", "r"] > 0.99 and m.loc["knee_angle_r", "rmse"] < 3.0
    curves = pd.read_csv(index.parent / "curves.csv")
    assert len(curves) == 101
    knee = curves[["knee_angle_r.min", "knee_angle_r.mean", "knee_angle_r.max"]].to_numpy()
    assert (knee[:, 0] <= knee[:, 1] + 1e-9).all() and (knee[:, 1] <= knee[:, 2] + 1e-9).all()
    assert knee[0, 1] > 80 and knee[-1, 1] < 25   # seated ~90 deg to standing
    assert "OpenCap STS1" in index.read_text()
