"""IK time per frame: stsbio vs OpenSim 4.6's InverseKinematicsTool, in one run.

    python bench/bench_ik.py [--frames N]

For gait10 (subject01, 151 frames) and walk3d (scaled Rajagopal, 238 frames): wall time
per frame of both (OpenSim at its default accuracy 1e-5, model loading excluded), the
ratio, the largest per-coordinate RMS difference and the mean marker RMS error of each.
Machines are noisy: compare the ratio, not the absolute times.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

SHARED = Path(os.environ.get("STSBIO_SHARED", Path(__file__).resolve().parents[1] / ".." / "shared"))


def opensim_ik(model_file, trc, tasks_xml, t0, t1, out_dir, accuracy=1e-5):
    import opensim as osim
    osim.Logger.setLevelString("off")
    model = osim.Model(str(model_file))
    tasks = osim.IKTaskSet(str(tasks_xml))
    tool = osim.InverseKinematicsTool()
    tool.setName("bench")
    tool.setModel(model)
    tool.setMarkerDataFileName(str(trc))
    tool.set_IKTaskSet(tasks)
    tool.setStartTime(t0)
    tool.setEndTime(t1)
    tool.set_accuracy(accuracy)
    tool.set_report_errors(True)
    tool.setResultsDir(str(out_dir))
    tool.setOutputMotionFileName(str(Path(out_dir) / "bench_ik.mot"))
    start = time.perf_counter()
    tool.run()
    return time.perf_counter() - start


def main() -> int:
    from stsbio.compile import compile_model
    from stsbio.inverse import inverse_kinematics, read_ik_tasks
    from stsbio.io import read_storage, read_trc
    from stsbio.io.errors import DataFileWarning
    from stsbio.osim import read_osim

    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=0, help="first N frames only (0: all)")
    args = ap.parse_args()
    d = SHARED / "data"
    tmp = Path(tempfile.mkdtemp(prefix="bench_ik_"))
    from lxml import etree
    setup = etree.parse(str(d / "opensim_gait10" / "gait10_walk_Setup_IK.xml"))
    doc = etree.Element("OpenSimDocument", Version="30000")
    doc.append(setup.find(".//IKTaskSet"))
    gait_tasks = tmp / "gait10_tasks.xml"
    etree.ElementTree(doc).write(str(gait_tasks))
    cases = [("gait10", d / "opensim_gait10" / "subject01.osim",
              d / "opensim_gait10" / "example_gait10_subject01_walk.trc", gait_tasks),
             ("walk3d", d / "opensim_walk3d" / "subject_walk_scaled.osim",
              d / "opensim_walk3d" / "markers_walk.trc", d / "opensim_walk3d" / "ik_tasks_walk.xml")]
    print(f"{'case':8s} {'frames':>6s} {'stsbio ms/frame':>16s} {'OpenSim ms/frame':>17s} "
          f"{'speed-up':>8s} {'max coord RMS diff':>19s} {'marker RMS ours/OpenSim mm':>27s}")
    for name, model_file, trc_file, tasks_file in cases:
        markers = read_trc(trc_file)
        n = len(markers.time) if not args.frames else min(args.frames, len(markers.time))
        t0, t1 = float(markers.time[0]), float(markers.time[n - 1])
        model = compile_model(read_osim(model_file))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DataFileWarning)
            res = inverse_kinematics(model, markers, read_ik_tasks(tasks_file), time_range=(t0, t1))
        ours = res.seconds / n
        theirs = opensim_ik(model_file, trc_file, tasks_file, t0, t1, tmp) / n
        mot = read_storage(tmp / "bench_ik.mot")
        err = read_storage(tmp / "bench_ik_marker_errors.sto")
        worst, which = 0.0, ""
        for j, c in enumerate(model.coordinate_names):
            a, b = mot[c].to_numpy(), res.q[:, j]
            kind = model.motion_types[j]
            if kind == "rotational":
                b = np.rad2deg(b)
            elif kind == "coupled":
                a, b = np.rad2deg(a), np.rad2deg(b)
            else:
                a, b = 1e3 * a, 1e3 * b
            r = float(np.sqrt(np.mean((a - b) ** 2)))
            if r > worst:
                worst, which = r, c
        print(f"{name:8s} {n:6d} {1e3 * ours:16.2f} {1e3 * theirs:17.2f} {theirs / ours:7.2f}x "
              f"{worst:9.3f} {which:>9s} {1e3 * res.marker_error_rms.mean():12.3f} / "
              f"{1e3 * err['marker_error_RMS'].mean():.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
