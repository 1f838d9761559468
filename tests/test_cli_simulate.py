"""``stsbio simulate``: one simulation from the command line, the files it writes, exit codes."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from stsbio.cli import main
from stsbio.io import read_storage, write_storage


def test_double_pendulum_quick_start(tmp_path, capsys):
    out, png = tmp_path / "demo" / "X.sto", tmp_path / "demo" / "X.png"
    assert main(["simulate", "double_pendulum", "--duration", "2", "--out", str(out),
                 "--plot", str(png)]) == 0
    said = capsys.readouterr().out
    assert "completed" in said and str(out) in said
    df = read_storage(out)
    assert len(df) == 2001 and df.index[-1] == pytest.approx(2.0)
    assert list(df.columns[:4]) == ["shoulder_angle", "elbow_angle", "shoulder_angle.speed",
                                    "elbow_angle.speed"]
    assert df["shoulder_angle"].iloc[0] == pytest.approx(1.2)
    assert np.ptp(df["elbow_angle"]) > 1.0  # it swings
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


@pytest.mark.oracle
def test_written_sto_reads_in_opensim(tmp_path):
    import opensim
    out = tmp_path / "p.sto"
    assert main(["simulate", "double_pendulum", "--duration", "0.1", "--out", str(out),
                 "--quiet", "--in-degrees"]) == 0
    table = opensim.TimeSeriesTable(str(out))
    labels = list(table.getColumnLabels())
    assert labels[:2] == ["shoulder_angle", "elbow_angle"] and "com.y" in labels
    assert table.getNumRows() == 101
    assert table.getTableMetaDataAsString("inDegrees") == "yes"
    col = table.getDependentColumn("shoulder_angle")
    assert col[0] == pytest.approx(np.degrees(1.2), rel=1e-12)


def test_initial_state_file_and_excitation(tmp_path, model_path, shared_data_dir):
    start = shared_data_dir / "moco_2d_walk" / "referenceCoordinates.sto"
    out = tmp_path / "g.sto"
    code = main(["simulate", str(model_path("2D_gait.osim")), "--duration", "0.01",
                 "--excitation", "0.2", "--initial", str(start), "--dt", "0.0005",
                 "--out", str(out), "--quiet"])
    df = read_storage(out)
    ref = read_storage(start).iloc[0]
    assert df["knee_angle_r"].iloc[0] == ref["/jointset/knee_r/knee_angle_r/value"]
    assert np.all(df["vasti_r.excitation"] == 0.2)
    assert code in (0, 1)  # 1: stopped early, the file still holds what was simulated


def test_initial_row_in_degrees(tmp_path):
    df = pd.DataFrame({"shoulder_angle": [0.0, 90.0], "elbow_angle": [0.0, 0.0]},
                      index=pd.Index([0.0, 1.0], name="time"))
    init = write_storage(tmp_path / "init.mot", df, in_degrees=True)
    out = tmp_path / "o.sto"
    assert main(["simulate", "double_pendulum", "--duration", "0.002", "--initial",
                 str(init), "--initial-row", "1", "--out", str(out), "--quiet"]) == 0
    assert read_storage(out)["shoulder_angle"].iloc[0] == pytest.approx(np.pi / 2)


def test_bad_input_exit_code(tmp_path, capsys):
    assert main(["simulate", "no_such_model", "--duration", "1", "--out",
                 str(tmp_path / "x.sto")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["simulate", "double_pendulum", "--duration", "1", "--dt", "0",
                 "--out", str(tmp_path / "x.sto")]) == 2
    assert not (tmp_path / "x.sto").exists()
