"""Readable source tables of the MCFB1 model (right side; the left side mirrors z).

Every number here is a fact taken from a cited source (or a stated derivation); the
builder (build_mcfb1.py) turns them into osim_models/MCFB1.osim.  Units: m, kg, rad.

Frames (OpenSim conventions, x forward, y up, z to the right):
* pelvis, femur, tibia, calcn, lumbar, thorax: the frames of osim_models/H1120_planar.osim
  (H1120 = gait10dof18musc / gait2392 anthropometry, 1.80 m), so H1120's path points,
  joint offsets and contact spheres are used as they are.
* humerus: origin at the glenohumeral (GH) centre, y along the shaft (arm26 r_humerus).
* forearm: the ulna, radius and hand as one body, origin at the elbow centre, y along the
  forearm, held at 90 deg pronation (palm facing the thigh when the arm hangs).
* "gh" points: on the thorax, relative to the GH centre, thorax axes, standing pose.
"""
from __future__ import annotations

# ------------------------------------------------------------------ anthropometry
HEIGHT = 1.80  # m, thesis 3.1
MASS = 75.0  # kg, thesis 3.1
# arm26 / Rajagopal2016 upper limbs describe a 1.70 m subject (Rajagopal et al. 2016:
# 1.70 m, 75 kg); lengths scaled by 1.80/1.70, masses by the model's mass scale
ARM_LENGTH_SCALE = 1.80 / 1.70

# H1120 segments (hfd H1120_STW_normalseat_10MPa.hfd; = gait2392 / Rajagopal2016 masses):
# name: (mass, mass_center in the body frame, principal inertia Ixx Iyy Izz about the COM)
H1120_BODIES = {
    "pelvis": (11.777, (-0.0707, 0.0, 0.0), (0.1028, 0.0871, 0.0579)),
    "femur": (9.3014, (0.0, -0.17, 0.0), (0.1339, 0.0351, 0.1412)),
    "tibia": (3.7075, (0.0, -0.1867, 0.0), (0.0504, 0.0051, 0.0511)),
    "calcn": (1.25, (0.1, 0.03, 0.0), (0.0014, 0.0039, 0.0041)),
    # lumbar Ixx raised to 0.09843 for Simbody's triangle inequality (as H1120_planar.osim)
    "lumbar": (8.0194, (0.0, 0.0954, 0.0), (0.09843, 0.17696, 0.078535)),
    # thorax incl. head and both arms (H1120 has no arm bodies); the builder removes the arms
    "thorax_with_arms": (26.2172, (0.0, 0.262, 0.0), (0.86464, 0.57853, 0.83937)),
}

# Rajagopal2016.osim upper-limb segments (1.70 m): mass, COM y in the segment frame, inertia
RAJAGOPAL_ARM = {
    "humerus": (2.0325, -0.164502, (0.011946, 0.004121, 0.013409)),
    "ulna": (0.6075, -0.120525, (0.002962, 0.000618, 0.003213)),
    "radius": (0.6075, -0.120525, (0.002962, 0.000618, 0.003213)),
    "hand": (0.4575, -0.068095, (0.000892, 0.000547, 0.00134)),
}
# along the forearm (1.70 m): the radius frame 0.013 m below the elbow (Rajagopal
# radioulnar joint), the wrist 0.2358 m below that (radius_hand joint)
RADIUS_OFFSET_Y = -0.013007
WRIST_Y = -0.013007 - 0.235841

# ------------------------------------------------------------------------- joints
# H1120_planar.osim joint frames (parent offset, child offset), right side
HIP_IN_PELVIS = (-0.0707, -0.0661, 0.0835)
KNEE_IN_FEMUR = (0.0, -0.396, 0.0)
ANKLE_IN_TIBIA = (0.0, -0.43, 0.0)
ANKLE_IN_CALCN = (0.04877, 0.04195, -0.00792)
LUMBAR_IN_PELVIS = (-0.1007, 0.0815, 0.0)
THORAX_IN_LUMBAR = (-0.013, 0.156, 0.0)
STANDING_PELVIS_TY = 0.94905  # feet flat on the floor, all angles 0 (H1120_planar)
HEAD_TOP_IN_THORAX = (0.0, 0.61345, 0.0)  # 1.80 m above the floor when standing
# Rajagopal2016 acromial joint: (0.003155, 0.3715, 0.17) from the back joint (= our lumbar
# joint, the same pelvis point) in the 1.70 m torso; scaled 1.80/1.70 and expressed in the
# thorax frame (thorax joint 0.013 back, 0.156 up from the lumbar joint)
_S = ARM_LENGTH_SCALE
GH_IN_THORAX = (0.003155 * _S + 0.013, 0.3715 * _S - 0.156, 0.17 * _S)
# arm26 r_elbow location in r_humerus (1.70 m), scaled
ELBOW_IN_HUMERUS = (0.0061 * _S, -0.2904 * _S, -0.0123 * _S)
ARM26_SHOULDER_IN_BASE = (-0.017545, -0.007, 0.17)

# coordinate ranges (deg) and joint-limit (ligament) ranges (deg)
# (coordinate, range, limits or None)
RANGES_DEG = {
    "hip_flexion": ((-60, 120), (-30, 120)),  # H1120
    "hip_adduction": ((-50, 30), (-30, 20)),  # Rajagopal2016 range; limits Kapandji
    "hip_rotation": ((-45, 45), (-40, 40)),
    "knee_angle": ((-120, 10), (-120, -5)),  # H1120
    "ankle_angle": ((-60, 60), (-60, 25)),  # H1120
    "lumbar_extension": ((-90, 90), (-90, 90)),  # H1120
    "thorax_extension": ((-90, 90), (-90, 90)),  # H1120
    "arm_flex": ((-90, 180), (-60, 150)),  # Rajagopal2016 range -90..90 widened
    "arm_add": ((-180, 90), (-120, 40)),
    "arm_rot": ((-90, 90), (-90, 90)),  # Rajagopal2016
    "elbow_flex": ((0, 150), (0, 150)),  # Rajagopal2016 0..150
}
LIMIT_STIFFNESS_PER_RAD = 500.0  # N*m/rad, thesis 3.1 ("500", ligaments)

# ------------------------------------------------------------------- contact geometry
# thesis 3.1 radii; positions: H1120 (heel, butt), Rajagopal2016 RTOE/RMT5 markers (toes)
SPHERES = {  # name: (body, location, radius); "_s" = side suffix
    "butt": ("pelvis", (-0.0807, -0.04, 0.0), 0.12),  # H1120 butt
    "heel_s": ("calcn", (0.015, 0.015, -0.005), 0.03),  # H1120 r_heel
    # first and fifth metatarsal heads; bottoms level with the heel's (flat foot)
    "toe_medial_s": ("calcn", (0.175, 0.005, -0.025), 0.02),
    "toe_lateral_s": ("calcn", (0.145, 0.005, 0.045), 0.02),
    "wrist_s": ("forearm", (0.0, WRIST_Y * _S, 0.0), 0.02),
}
CAPSULES = {  # name: (body, centre, radius, half_length); along the body's y axis
    "thigh_s": ("femur", (0.0, -0.12, 0.0), 0.06, 0.075),  # thesis: 15 cm long, r 6 cm
    "shank_s": ("tibia", (0.0, -0.2, 0.0), 0.045, 0.13),
    "upper_arm_s": ("humerus", (0.0, -0.15, 0.0), 0.035, 0.11),
    "forearm_s": ("forearm", (0.0, -0.13, 0.0), 0.03, 0.09),
}
TORSO_CAPSULE = ("thorax", (0.04, 0.17, 0.0), 0.11, 0.10)  # chest: front at x = +0.15
