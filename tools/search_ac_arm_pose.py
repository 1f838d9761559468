"""Search MCFB1's arms-crossed (AC) seated arm angles (the recipe in stsbio/pose_recipes.py).

    python tools/search_ac_arm_pose.py [--samples 2500] [--seed 2]

Eight angles (arm_flex, arm_add, arm_rot, elbow_flex per side), parametrized as the right
side's values plus left-minus-right differences of at most 0.3 rad (the controller is
symmetric, so the two arms must hold nearly the same posture).  A candidate's margin is the
smallest of (mm, or mm-like units):

* every arm capsule/sphere from the torso (it may rest on the chest: at most 5 mm into it)
  and from the other arm (at least 3 mm), seated;
* every arm geometry from both thighs, at least 10 mm, seated *and* with the trunk and hips
  set to the deep forward leans that optimized AC rises reach (``LEANS``);
* every arm muscle's normalized fiber length (rigid tendon) within 0.5..1.5;
* the wrists crossed: the right one at least 3 cm left of the midline and vice versa;
* arm_rot within 1.5 rad (the joint's range ends at pi/2), elbow_flex within 0.1..2.5 rad.

What this pose does not do: rest the upper arms on the torso.  Relaxed, they fall 12-15
deg onto it within 0.1 s (curriculum stage 23), so holding them is muscle work, as the
thesis found (its AC spent 394 J in the arms).  Requiring them to rest there (within 2 mm)
leaves no candidate with a positive margin (best -5.4: the forearms then pass through
the round torso capsule or each other, or sink into the thighs in the lean).

Random samples, then Nelder-Mead from the four best; prints each refined candidate (its
margin and the eight angles).  Takes 2-4 minutes; with the defaults the best is the
recipe's pose (margin 8.9; 8.88 with the exact segment distances of
stsbio.geometry, which replaced a 21-point sampling of the first segment).
"""
from __future__ import annotations

import argparse
import math

import numpy as np
from scipy.optimize import minimize

from stsbio.compile import compile_model
from stsbio.control.pathways import UPPER_LIMB_GROUPS
from stsbio.muscles import MuscleParameters
from stsbio.muscles.degroote_fregly_2016 import _fiber_geometry
from stsbio.paths import path_lengths
from stsbio.poses import _spec_of, contact_gap, contact_segment, seated_pose

#: (pelvis tilt, lumbar extension, hip flexion) in deg: leans of curriculum stages 19-22
LEANS = ((12.0, -77.0, 59.0), (21.0, -74.0, 49.0), (-3.0, -68.0, 72.0), (5.0, -85.0, 65.0))
ARM = [f"{g}_{s}" for s in "rl" for g in ("upper_arm", "forearm", "wrist")]
ARM_MUSCLES = UPPER_LIMB_GROUPS


class Pose:
    def __init__(self, seat: str = "normal"):
        self.spec = _spec_of("MCFB1")
        self.model = compile_model(self.spec)
        self.q = seated_pose("MCFB1", "AC", seat)
        self.geo = {g.name: g for g in self.spec.contact_geometry}
        self.params = MuscleParameters.from_muscles(self.spec.muscles())
        names = [m.name for m in self.spec.muscles()]
        self.arm_muscles = [i for i, n in enumerate(names) if n.rsplit("_", 1)[0] in ARM_MUSCLES]

    def state(self, arms: dict, lean=None):
        st = self.model.make_state()
        for k, v in {**self.q, **arms}.items():
            st.set_coordinate(k, v)
        if lean is not None:
            st.set_coordinate("pelvis_tilt", math.radians(lean[0]))
            st.set_coordinate("lumbar_extension", math.radians(lean[1]))
            for s in "rl":
                st.set_coordinate(f"hip_flexion_{s}", math.radians(lean[2]))
        return st

    def segment(self, st, name):
        return contact_segment(self.model, st, self.geo[name])

    def gap_mm(self, st, a, b) -> float:
        return 1000.0 * contact_gap(self.model, st, self.geo[a], self.geo[b])


def arms(x) -> dict:
    out = {}
    for side, k in (("r", 0), ("l", 1)):
        out.update({f"arm_flex_{side}": x[0 + k], f"arm_add_{side}": x[2 + k],
                    f"arm_rot_{side}": x[4 + k], f"elbow_flex_{side}": x[6 + k]})
    return out


def angles(p) -> np.ndarray:
    """(flex, dflex, add, dadd, rot, drot, elbow, delbow) -> [flex_r, flex_l, add_r, ...]."""
    return np.array([p[0], p[0] + p[1], p[2], p[2] + p[3], p[4], p[4] + p[5], p[6], p[6] + p[7]])


def margin(pose: Pose, p) -> float:
    x = angles(p)
    a = arms(x)
    st = pose.state(a)
    body = [pose.gap_mm(st, g, "torso") + 5.0 for g in ARM]
    body += [pose.gap_mm(st, g, h) - 3.0 for g in ARM[:3] for h in ARM[3:]
             if not (g.startswith("upper") and h.startswith("upper"))]
    legs = [pose.gap_mm(s2, g, t) - 10.0 for s2 in [st] + [pose.state(a, le) for le in LEANS]
            for g in ARM for t in ("thigh_r", "thigh_l")]
    lm = _fiber_geometry(pose.params, path_lengths(pose.model, st),
                         pose.params.tendon_slack_length)[1][pose.arm_muscles]
    fibers = 500.0 * min(lm.min() - 0.5, 1.5 - lm.max())
    w = [pose.segment(st, f"wrist_{s}")[0][2] for s in "rl"]
    crossed = 1000.0 * min(-w[0] - 0.03, w[1] - 0.03)
    limits = 1000.0 * min(1.5 - max(x[4], x[5]), min(x[6], x[7]) - 0.1, 2.5 - max(x[6], x[7]))
    symmetric = 100.0 * (0.3 - max(abs(p[1]), abs(p[3]), abs(p[5]), abs(p[7])))
    return min(min(body), min(legs), fibers, crossed, limits, symmetric)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=2500)
    ap.add_argument("--seed", type=int, default=2)
    args = ap.parse_args()
    pose = Pose()
    lo = np.array([0.0, -0.3, -0.3, -0.3, 0.6, -0.3, 1.2, -0.3])
    hi = np.array([1.2, 0.3, 0.5, 0.3, 1.5, 0.3, 2.4, 0.3])
    rng = np.random.default_rng(args.seed)
    samples = [lo + rng.random(8) * (hi - lo) for _ in range(args.samples)]
    scored = sorted(((margin(pose, p), i) for i, p in enumerate(samples)), reverse=True)
    for m0, i in scored[:4]:
        o = minimize(lambda p: -margin(pose, p), samples[i], method="Nelder-Mead",
                     options={"maxfev": 300})
        x = angles(o.x)
        print(f"margin {-o.fun:6.1f} (sampled {m0:6.1f})  right (flex, add, rot, elbow) "
              f"{x[0]:.3f}, {x[2]:.3f}, {x[4]:.3f}, {x[6]:.3f}  left {x[1]:.3f}, {x[3]:.3f}, "
              f"{x[5]:.3f}, {x[7]:.3f}")


if __name__ == "__main__":
    main()
