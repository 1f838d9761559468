"""``stsbio ik MODEL MARKERS.trc --out OUT.mot [--tasks TASKS.xml]``: inverse kinematics."""
from __future__ import annotations

import warnings


def add_parser(sub) -> None:
    p = sub.add_parser("ik", help="inverse kinematics: fit a model to marker trajectories",
                       description="Weighted least-squares marker fit per frame, as "
                       "OpenSim's InverseKinematicsTool. Writes the coordinates (.mot, "
                       "degrees) and <stem>_ik_marker_errors.sto beside it.")
    p.add_argument("model", help=".osim file or the name of a shipped model")
    p.add_argument("markers", help="marker trajectories (.trc)")
    p.add_argument("--out", required=True, help="output coordinates (.mot)")
    p.add_argument("--tasks", help="IK task set XML (IKTaskSet or an "
                   "InverseKinematicsTool setup); default: every common marker, weight 1")
    p.add_argument("--start", type=float, help="first time (s)")
    p.add_argument("--end", type=float, help="last time (s)")
    p.add_argument("--accuracy", type=float, default=1e-5,
                   help="convergence accuracy (default 1e-5, OpenSim's)")


def run(args) -> int:
    from ..compile import compile_model
    from ..io.errors import DataFileWarning
    from ..io.trc import read_trc
    from ..inverse.ik_output import marker_errors_path, write_ik_motion, write_marker_errors
    from ..inverse.ik_tasks import read_ik_tasks
    from ..inverse.inverse_kinematics import inverse_kinematics
    from ..models import resolve_model_path
    from ..osim import read_osim

    model = compile_model(read_osim(resolve_model_path(args.model)))
    tasks = read_ik_tasks(args.tasks) if args.tasks else None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DataFileWarning)
        markers = read_trc(args.markers)
        t = markers.time
        time_range = None
        if args.start is not None or args.end is not None:
            time_range = (t[0] if args.start is None else args.start,
                          t[-1] if args.end is None else args.end)
        result = inverse_kinematics(model, markers, tasks, time_range=time_range,
                                    accuracy=args.accuracy)
    for w in caught:
        print(f"stsbio ik: warning: {w.message}")
    out = write_ik_motion(args.out, result)
    err = write_marker_errors(marker_errors_path(out), result)
    rms = result.marker_error_rms
    print(f"{len(result.time)} frames, {len(result.marker_names)} markers tracked; marker "
          f"RMS error mean {1e3 * rms.mean():.2f} mm, max {1e3 * rms.max():.2f} mm; "
          f"{1e3 * result.seconds_per_frame():.2f} ms per frame")
    print(f"wrote {out} and {err}")
    return 0
