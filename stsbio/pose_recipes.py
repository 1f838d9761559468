"""The seated-pose recipes of the shipped models (tables used by :mod:`stsbio.poses`).

H1120_planar figures (SCONE initial-state files of van der Kruk & Geijtenbeek 2024):

* normal seat: ``BasedOnLessDeg_P1242_C101_InitState_adj4_SH_044_Jan22.zml``
  (pelvis_tilt 0.44, pelvis_tx -0.01713, hip 0.802, knee -1.48, ankle 0.24, lumbar -0.78)
* low seat: ``BasedOnLessDeg_P1242_C101_InitState_adj4_SH_035_v2_Sept22.zml``
  (pelvis_tilt 0.44, pelvis_tx 0.03, hip 1.1, knee -1.7, ankle 0.18, lumbar -0.78)

Their pelvis_ty is not used (SCONE's ``initial_load = 1`` moves the model vertically to
full load anyway).  Their pelvis_tx is the pelvis *mass centre* x in Hyfydy (the normal-seat
value is the ``pelvis.pos.x`` of the P1242_C101.sto it was made from); here it is converted
to the pelvis frame origin, which is what an OpenSim pelvis_tx means.

MCFB1 (thesis section 3.3): the thesis's initial positions are averages of participants'
starting positions (van der Kruk et al. 2022) that it does not list, so MCFB1 keeps the
H1120 seated pelvis, leg and trunk angles above (its legs and trunk are H1120's; the
3-D coordinates pelvis_list/rotation and hip adduction/rotation are 0) and adds arm angles
per strategy (rad; relative to the thorax, OpenSim's arm_flex/add/rot, elbow_flex):

* AS (arm swing): upper arms along the trunk, slightly abducted, elbows bent about 90 deg
  (forearms forward, hands beside the thighs): arm_flex 0, arm_add -0.2, arm_rot 0,
  elbow_flex 1.6.
* AP, TP: AS with the humerus internally rotated 30 deg (arm_rot +0.5236) and the forearm
  extended 30 deg (elbow_flex -0.5236), as the thesis states; then arm_flex and arm_add are
  solved so the wrist sphere rests on the armrest top (AP, over the armrest's centre line)
  or on top of the thigh capsule (TP): the thesis's "additional offset to ensure contact".
* AC (arms crossed on the chest, "guessed" in the thesis too): upper arms along the trunk
  (flexed 11 and 2 deg, right and left), internally rotated 83 and 85 deg, elbows bent 92
  and 80 deg, so that the forearms cross close to the front of the lower chest, the right
  wrist 7 cm left of the midline, the left wrist 4 cm right of it.  Angles from a small
  bounded search (tools/search_ac_arm_pose.py: random, then Nelder-Mead; nearly
  symmetric, since the controller is): every arm capsule at least 4 mm from the torso
  and 3 mm from the other arm, and at least 10 mm
  (found: 19 mm) from the thighs, seated *and* in the deep forward leans the optimized
  rises reach (pelvis tilt -3..21 deg, lumbar -68..-85 deg, hips 49..72 deg); every arm
  normalized fiber length within 0.5..1.5 (rigid tendon).  The earlier pose (elbows 69
  deg, forearms 12 cm in front of the lower chest; arm_flex 0.20/0.44, arm_add 0.12/0.07,
  arm_rot 1.40, elbow_flex 1.20 rad) was clear only when seated: in those leans its
  forearms sat 3-6 cm inside the thighs, and the optimized AC rises pushed off them with
  0.4-0.7 BW (studies/sts3d curriculum stages 19-22).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["SeatedPoseRecipe", "HandTarget", "RECIPES", "STRATEGIES"]

STRATEGIES = ("AC", "AS", "AP", "TP")


@dataclass(frozen=True)
class HandTarget:
    """Solve ``coordinates`` (two shoulder angles) so that the ``wrist`` sphere rests on
    ``target``: "armrest" (the top of ``chair_armrest_<side>``) or "thigh" (on top of the
    capsule named ``surface``)."""

    side: str
    wrist: str
    coordinates: tuple
    target: str
    surface: str = ""


@dataclass(frozen=True)
class SeatedPoseRecipe:
    """How to seat one model.  ``base[seat]`` are the source's coordinate values;
    ``strategy[s]`` overrides them per arm strategy; ``legs`` are (hip, knee, foot
    geometry names) triples adjusted so the feet touch the floor; ``hands[s]`` are the
    :class:`HandTarget` root-finds of strategy s; ``seat_geometry`` the spheres and
    capsules that rest on the seat (the lowest one over the seat box touches it)."""

    base: dict = field(default_factory=dict)  # seat -> {coordinate: value}
    strategy: dict = field(default_factory=dict)  # strategy -> {coordinate: value}
    seat_geometry: tuple = ("butt",)
    legs: tuple = ()
    ankles: tuple = ()  # per leg: the ankle turned with the knee by ``shank_back_deg``
    hands: dict = field(default_factory=dict)  # strategy -> (HandTarget, ...)
    vertical: str = "pelvis_ty"
    pelvis: str = "pelvis"
    pelvis_x: str = "pelvis_tx"
    pelvis_tilt: str = "pelvis_tilt"
    pelvis_x_is_com: bool = True  # the source's pelvis_tx is the pelvis mass-centre x
    chair: dict = field(default_factory=dict)  # strategy -> Chair keywords (armrests)
    sources: dict = field(default_factory=dict)  # seat -> source file name


def _h1120(hip, knee, ankle, tilt, tx, lumbar):
    return {"pelvis_tilt": tilt, "pelvis_tx": tx, "hip_flexion_r": hip, "knee_angle_r": knee,
            "ankle_angle_r": ankle, "hip_flexion_l": hip, "knee_angle_l": knee,
            "ankle_angle_l": ankle, "lumbar_extension": lumbar, "thorax_extension": 0.0}


_H1120_SOURCES = {"normal": "BasedOnLessDeg_P1242_C101_InitState_adj4_SH_044_Jan22.zml",
                  "low": "BasedOnLessDeg_P1242_C101_InitState_adj4_SH_035_v2_Sept22.zml"}
_H1120_BASE = {"normal": _h1120(0.802, -1.48, 0.24, 0.44, -0.01713, -0.78),
               "low": _h1120(1.1, -1.7, 0.18, 0.44, 0.03, -0.78)}


def _arms(flex, add, rot, elbow, left=None):
    """Arm angles for both sides (``left`` overrides the left side's four values)."""
    out = {}
    for s, v in (("r", (flex, add, rot, elbow)), ("l", left or (flex, add, rot, elbow))):
        out.update({f"arm_flex_{s}": v[0], f"arm_add_{s}": v[1], f"arm_rot_{s}": v[2],
                    f"elbow_flex_{s}": v[3]})
    return out


_AS = (0.0, -0.2, 0.0, 1.6)
_PUSH = (_AS[0], _AS[1], _AS[2] + math.radians(30), _AS[3] - math.radians(30))


def _mcfb1_base(seat):
    b = dict(_H1120_BASE[seat])
    for s in "rl":
        b.update({f"hip_adduction_{s}": 0.0, f"hip_rotation_{s}": 0.0})
    b.update({"pelvis_list": 0.0, "pelvis_rotation": 0.0, "pelvis_tz": 0.0})
    return b


def _hands(target):
    return tuple(HandTarget(s, f"wrist_{s}", (f"arm_flex_{s}", f"arm_add_{s}"), target,
                            f"thigh_{s}") for s in "rl")


RECIPES: dict[str, SeatedPoseRecipe] = {
    "H1120_planar": SeatedPoseRecipe(
        base=_H1120_BASE,
        strategy={s: {} for s in STRATEGIES},  # no arms in the planar model
        legs=(("hip_flexion_r", "knee_angle_r", ("heel_r", "toe_r")),
              ("hip_flexion_l", "knee_angle_l", ("heel_l", "toe_l"))),
        ankles=("ankle_angle_r", "ankle_angle_l"),
        sources=_H1120_SOURCES),
    "MCFB1": SeatedPoseRecipe(
        base={seat: _mcfb1_base(seat) for seat in ("normal", "low")},
        strategy={"AS": _arms(*_AS), "AP": _arms(*_PUSH), "TP": _arms(*_PUSH),
                  "AC": _arms(0.188, -0.062, 1.456, 1.61, left=(0.031, -0.122, 1.491, 1.399))},
        seat_geometry=("butt", "thigh_r", "thigh_l"),
        legs=(("hip_flexion_r", "knee_angle_r", ("heel_r", "toe_medial_r", "toe_lateral_r")),
              ("hip_flexion_l", "knee_angle_l", ("heel_l", "toe_medial_l", "toe_lateral_l"))),
        ankles=("ankle_angle_r", "ankle_angle_l"),
        hands={"AP": _hands("armrest"), "TP": _hands("thigh")},
        # AP: armrests (0.60 m long) from 0.15 m behind to 0.45 m in front of the pelvis
        # origin's x range, tops 0.20 m above the seat, centres 0.30 m from the midline,
        # so the push-off hands (0.36 m forward on the normal seat, 0.41 m on the low one)
        # rest on them
        chair={"AP": {"armrests": True, "armrest_x": 0.15}},
        sources=_H1120_SOURCES),
}
