"""OpenCap STS1 through stsbio's own IK, rise segmentation and the validation report.

    python validation/opencap_sts1/recipe.py [--out DIR] [--shared DIR]

1. The shared model (generic LaiArnoldModified2017 with arms, no markers) gets the
   trial's 51 mocap markers by registration (:mod:`stsbio.inverse.marker_registration`)
   on the first 2 s (one seated-rise-sit cycle): once against OpenCap's own IK of those
   frames, then once more against our IK of them (same-side bodies only).
2. ``inverse_kinematics`` on all 861 frames (every marker weight 1) -> ``STS1_ik.mot``
   and ``STS1_ik_marker_errors.sto``; ``ik_vs_opencap.csv``: RMS and mean difference
   of every rotational coordinate against OpenCap's IK, frames after the calibration.
3. Our IK as an experiment (``experiment/manifest.toml``): rises segmented
   automatically (pelvis height and hip flexion, no seat force), ``rises.csv``.
4. ``report/``: ``stsbio.validation.write_report`` with OpenCap's IK of rise 3 as the
   red dashed "simulation" against the mean and min-max band of our five rises.

The model is not scaled to the subject (1.96 m; the scaled model is not available),
so segment-length differences show up as marker errors and as offsets in the angles.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
DEFAULT_SHARED = HERE.parents[1] / ".." / "shared"
CALIBRATION_S = 2.0
COLUMNS = ["pelvis_tilt", "pelvis_ty", "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
           "lumbar_extension", "arm_flex_r", "arm_add_r", "arm_rot_r", "elbow_flex_r"]


def _manifest(folder: Path, mot_name: str) -> Path:
    text = f'''# written by validation/opencap_sts1/recipe.py: stsbio IK of OpenCap STS1
name = "OpenCap STS1, stsbio IK (arm swing, 5 rises)"
root = "."
rate = 100.0

[kinematics]
columns = {json.dumps(COLUMNS)}
translations = ["pelvis_tx", "pelvis_ty", "pelvis_tz"]

[events]
pelvis_height = "pelvis_ty"
lean_angle = "hip_flexion_r"

[[participants]]
id = "subject2"
body_mass = 78.2
trials = [{{ name = "STS1", kinematics = "{mot_name}" }}]
'''
    path = folder / "manifest.toml"
    path.write_text(text)
    return path


def run(out: Path, shared: Path = DEFAULT_SHARED, *, verbose: bool = True) -> dict:
    from stsbio.compile import compile_model
    from stsbio.io import read_storage, read_trc, write_storage
    from stsbio.io.errors import DataFileWarning
    from stsbio.inverse import inverse_kinematics
    from stsbio.inverse.ik_output import marker_errors_path, write_ik_motion, write_marker_errors
    from stsbio.inverse.inverse_dynamics_tool import coordinate_columns
    from stsbio.inverse.marker_registration import model_with_markers, register_markers
    from stsbio.osim import read_osim
    from stsbio.validation import load_experiment, load_simulation, write_report
    from stsbio.validation.variables import is_translation

    d = Path(shared) / "data" / "opencap_sts1_armswing"
    out = Path(out)
    (out / "experiment").mkdir(parents=True, exist_ok=True)
    say = print if verbose else (lambda *a, **k: None)

    generic = compile_model(read_osim(d / "LaiArnoldModified2017_poly_withArms_weldHand.osim"))
    markers = read_trc(d / "sample_markers.trc")
    opencap = read_storage(d / "STS1_coordinates_recovered.mot")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataFileWarning)  # the patella (beta) angles
        t_ref, q_ref = coordinate_columns(generic, opencap)
    if not np.allclose(t_ref, markers.time):
        raise ValueError("OpenCap's IK and the markers have different frames")
    cal = np.flatnonzero(markers.time < CALIBRATION_S)[::2]
    cal_markers = dataclasses.replace(markers, time=markers.time[cal], xyz=markers.xyz[cal],
                                      frame=markers.frame[cal])
    exclude = ("patella_r", "patella_l")
    registered = register_markers(generic, cal_markers, q_ref[cal], exclude_bodies=exclude)
    model = model_with_markers(generic, registered)
    q_cal = inverse_kinematics(model, cal_markers).q
    registered = register_markers(generic, cal_markers, q_cal, exclude_bodies=exclude)
    model = model_with_markers(generic, registered)
    pd.DataFrame([dataclasses.asdict(r) for r in registered]).to_csv(
        out / "registered_markers.csv", index=False)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataFileWarning)
        ik = inverse_kinematics(model, markers)
    mot = write_ik_motion(out / "experiment" / "STS1_ik.mot", ik)
    write_marker_errors(marker_errors_path(out / "STS1_ik.mot"), ik)
    say(f"IK: {len(ik.time)} frames, {len(ik.marker_names)} markers, "
        f"{1e3 * ik.seconds_per_frame():.1f} ms/frame, marker RMS mean "
        f"{1e3 * ik.marker_error_rms.mean():.1f} mm (max {1e3 * ik.marker_error_rms.max():.1f})")

    after = markers.time >= CALIBRATION_S
    rows = []
    for j, name in enumerate(generic.coordinate_names):
        if generic.motion_types[j] != "rotational":
            continue
        diff = np.rad2deg(ik.q[after, j] - q_ref[after, j])
        rows.append({"coordinate": name, "rms_deg": float(np.sqrt(np.mean(diff ** 2))),
                     "mean_deg": float(diff.mean())})
    versus = pd.DataFrame(rows).set_index("coordinate")
    versus.to_csv(out / "ik_vs_opencap.csv")

    _manifest(out / "experiment", mot.name)
    exp = load_experiment(out / "experiment")
    rises = pd.DataFrame([{"rise": i + 1, "start_s": r.start, "seat_off_s": r.seat_off,
                           "end_s": r.end, "seat_off_percent": r.seat_off_percent}
                          for i, r in enumerate(exp.rises)])
    rises.to_csv(out / "rises.csv", index=False)
    say(f"rises found: {len(exp.rises)}")
    say(rises.to_string(index=False))

    # the "simulation": OpenCap's own IK of its third rise, in SI units
    ref_exp = load_experiment(HERE, root=d)
    r2, r3, r4 = ref_exp.rises[1:4]
    cut = opencap.loc[(r2.end + r3.start) / 2:(r3.end + r4.start) / 2].copy()
    for c in cut.columns:
        if not is_translation(c):
            cut[c] = np.deg2rad(cut[c])
    sim_path = write_storage(out / "opencap_rise3.sto", cut, in_degrees=False)
    sim = load_simulation(sim_path, events={})
    index = write_report(sim, exp, out / "report",
                         title="OpenCap STS1: stsbio IK (5 rises) vs OpenCap IK (rise 3)")
    say(f"report: {index}")
    return {"ik": ik, "versus": versus, "rises": rises, "reference_rises": ref_exp.rises,
            "index": index, "registered": registered}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="opencap_sts1_report", type=Path)
    ap.add_argument("--shared", default=DEFAULT_SHARED, type=Path)
    args = ap.parse_args()
    result = run(args.out, args.shared)
    print(result["versus"].round(2).to_string())
    return 0


if __name__ == "__main__":
    sys.exit(main())
