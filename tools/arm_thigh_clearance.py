"""Which arm angle lowers the forearms onto the thighs?  Replays a rise and prints, through
its lean, the smallest forearm-thigh gap (mm, negative: in contact) of the rise as it was
and with one group of arm angles put back to the seated pose's.

    python tools/arm_thigh_clearance.py SCENARIO.toml RUN.par [--from 0.3 --to 1.4]

Example (AC run 7's best; its scenario is the curriculum snapshot's):

    python tools/arm_thigh_clearance.py studies/sts3d/curriculum/runs/AC_normal_arms_run7/scenario.toml \\
        studies/sts3d/init/AC_normal_run7_best.par

A column that stays positive where "as run" is in contact names the angle whose drift makes
the contact (AC run 5 and 7: the humerus rotation).  The gaps use the model's contact
capsules and the exact segment distance (stsbio.geometry), as the AC pose search does.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from search_ac_arm_pose import Pose  # noqa: E402

from stsbio.control import ParameterSet  # noqa: E402
from stsbio.scenario import SimulationObjective, load_scenario  # noqa: E402

#: the arm angles put back one group at a time (both sides), then all of them
HOLDS = {"arm_rot": ("arm_rot",), "arm_add": ("arm_add",), "arm_flex": ("arm_flex",),
         "elbow_flex": ("elbow_flex",), "all arm": ("arm_", "elbow_")}


def forearm_thigh_gap(pose: Pose, coordinate, i: int, hold: tuple = ()) -> float:
    """Smallest forearm-thigh gap (mm) at sample ``i``; coordinates starting with one of
    ``hold`` take the seated pose's values."""
    st = pose.model.make_state()
    for c in pose.model.coordinate_names:
        st.set_coordinate(c, pose.q[c] if hold and c.startswith(hold) else float(coordinate(c)[i]))
    return min(pose.gap_mm(st, f"forearm_{a}", f"thigh_{b}") for a in "rl" for b in "rl")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("par")
    ap.add_argument("--from", dest="start", type=float, default=0.3)
    ap.add_argument("--to", dest="stop", type=float, default=1.4)
    ap.add_argument("--step", type=float, default=0.1)
    args = ap.parse_args()
    obj = SimulationObjective(load_scenario(args.scenario))
    par = ParameterSet.read_par(args.par)
    ev = obj.evaluate({n: par[n] for n in obj.template.names}, keep_trajectory=True)
    rec = ev.record
    pose = Pose()
    print(f"fitness {ev.fitness:.2f}; smallest forearm-thigh gap (mm): as run, then with one "
          "group of arm angles at the seated pose's")
    print("   t  " + " ".join(f"{h:>10}" for h in ("as run",) + tuple(HOLDS)))
    for t in np.arange(args.start, args.stop + 1e-9, args.step):
        i = min(int(np.searchsorted(rec.t, t)), rec.t.size - 1)
        gaps = [forearm_thigh_gap(pose, rec.coordinate, i, h) for h in [()] + list(HOLDS.values())]
        print(f"{rec.t[i]:5.2f} " + " ".join(f"{g:10.1f}" for g in gaps))
    dev = {c: max(abs(math.degrees(float(v) - pose.q[c])) for v in rec.coordinate(c))
           for c in pose.model.coordinate_names if c.startswith(HOLDS["all arm"])}
    print("largest change from the seated angle (deg):",
          ", ".join(f"{c} {d:.0f}" for c, d in dev.items()))


if __name__ == "__main__":
    main()
