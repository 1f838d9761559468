"""What the muscles of the stsbio models do: the expected sign of each muscle group's moment
arm about each coordinate of its main function, and the range of motion a sit-to-stand uses.
Tables for :mod:`stsbio.model_check`."""
from __future__ import annotations

__all__ = ["FUNCTIONAL_RANGE_DEG", "MIN_COVERAGE", "EXPECTED_SIGN", "ROLE"]

# coordinate (without side) -> (min, max) deg: the range a sit-to-stand uses.  Hip: seated
# flexion up to ~60 deg plus trunk lean; knee: the low seat's ~95 deg flexion; lumbar and
# thorax: SCONE's STS measures (lumbar -60..0, thorax -15..15) with a margin; hip adduction
# and rotation: the few degrees a rise uses with a margin; shoulder and elbow: the arm
# strategies (arms crossed, arm swing, armrest and thigh push-off; thesis 3.3).
FUNCTIONAL_RANGE_DEG = {"hip_flexion": (-30.0, 100.0), "knee_angle": (-100.0, 0.0),
                        "ankle_angle": (-40.0, 30.0), "lumbar_extension": (-60.0, 30.0),
                        "thorax_extension": (-30.0, 30.0), "hip_adduction": (-20.0, 15.0),
                        "hip_rotation": (-20.0, 20.0), "arm_flex": (-30.0, 60.0),
                        "arm_add": (-45.0, 15.0), "arm_rot": (-30.0, 80.0),
                        "elbow_flex": (0.0, 130.0)}
MIN_COVERAGE = 0.9  # an expected sign must hold over this fraction of the sampled range

# muscle group (name without side, lower case) -> {coordinate without side: +1 / -1}
# OpenSim signs: hip_flexion + flexion, hip_adduction + adduction, knee_angle + extension,
# ankle_angle + dorsiflexion, arm_flex + flexion, arm_add + adduction, elbow_flex + flexion.
_HIP_FLEX = {"hip_flexion": +1}
_HIP_EXT = {"hip_flexion": -1}
EXPECTED_SIGN: dict[str, dict[str, int]] = {
    "iliac": _HIP_FLEX, "iliacus": _HIP_FLEX, "psoas": _HIP_FLEX, "iliopsoas": _HIP_FLEX,
    "gmax": _HIP_EXT, "glut_max": _HIP_EXT,
    "ham": {"hip_flexion": -1, "knee_angle": -1}, "hamstrings": {"hip_flexion": -1,
                                                                 "knee_angle": -1},
    "bfsh": {"knee_angle": -1}, "bifemsh": {"knee_angle": -1},
    "rf": {"hip_flexion": +1, "knee_angle": +1}, "rect_fem": {"hip_flexion": +1,
                                                              "knee_angle": +1},
    "vas": {"knee_angle": +1}, "vasti": {"knee_angle": +1},
    "gas": {"knee_angle": -1, "ankle_angle": -1}, "gastroc": {"knee_angle": -1,
                                                              "ankle_angle": -1},
    "sol": {"ankle_angle": -1}, "soleus": {"ankle_angle": -1},
    "ta": {"ankle_angle": +1}, "tib_ant": {"ankle_angle": +1},
    "gmed": {"hip_adduction": -1}, "amag": {"hip_adduction": +1},
    # upper limb (MCFB1; Gray's Anatomy functions, signs as measured by Ackland et al. 2008
    # for the shoulder and Murray et al. 1995 for the elbow)
    "del1": {"arm_flex": +1}, "del2": {"arm_add": -1}, "del3": {"arm_flex": -1},
    "supr": {"arm_add": -1}, "latd": {"arm_add": +1, "arm_flex": -1},
    "term": {"arm_add": +1, "arm_flex": -1}, "pecm1": {"arm_add": +1, "arm_flex": +1},
    "pecm2": {"arm_add": +1}, "corb": {"arm_flex": +1, "arm_add": +1},
    "tril": {"elbow_flex": -1, "arm_flex": -1}, "trilh": {"elbow_flex": -1},
    "bicl": {"elbow_flex": +1, "arm_flex": +1}, "bicb": {"elbow_flex": +1, "arm_flex": +1},
    "brach": {"elbow_flex": +1},
}
ROLE = {("hip_flexion", 1): "hip flexor", ("hip_flexion", -1): "hip extensor",
         ("knee_angle", 1): "knee extensor", ("knee_angle", -1): "knee flexor",
         ("ankle_angle", 1): "dorsiflexor", ("ankle_angle", -1): "plantarflexor",
         ("hip_adduction", 1): "hip adductor", ("hip_adduction", -1): "hip abductor",
         ("arm_flex", 1): "shoulder flexor", ("arm_flex", -1): "shoulder extensor",
         ("arm_add", 1): "shoulder adductor", ("arm_add", -1): "shoulder abductor",
         ("elbow_flex", 1): "elbow flexor", ("elbow_flex", -1): "elbow extensor"}
