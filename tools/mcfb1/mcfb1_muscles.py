"""MCFB1 muscle tables: properties (thesis Tables A2 and A3) and paths (right side).

Properties: (max_isometric_force N, optimal_fiber_length m, tendon_slack_length m,
pennation_angle rad), exactly the thesis's Appendix A tables.

Path points: (frame, (x, y, z)).  Frames: the H1120 bodies ("pelvis", "femur", "tibia",
"calcn", "lumbar"), "humerus" and "forearm" (MCFB1 frames, see mcfb1_tables), "gh" (on the
thorax, relative to the glenohumeral centre, thorax axes) and "arm26_base" (a point of
arm26's base body: made relative to arm26's shoulder, scaled 1.80/1.70, then put on the
thorax like "gh").  Points on "humerus_a26"/"forearm_a26" are arm26 r_humerus /
r_ulna_radius_hand points (1.70 m), scaled 1.80/1.70.  A 4th element ("cond", coordinate,
lo, hi) makes a ConditionalPathPoint (active for lo <= q <= hi, rad).
"""
from __future__ import annotations

from stsbio.control.pathways import LOWER_LIMB_GROUPS, UPPER_LIMB_GROUPS

# ------------------------------------------------------------ Table A3 (lower limb)
LEG_PROPERTIES = {
    "GMED": (1999, 0.0733, 0.066, 0.3578),
    "AMAG": (1544, 0.087, 0.06, 0.0872665),
    "ILIAC": (1148, 0.1066, 0.0934, 0.279914),
    "PSOAS": (1302, 0.1169, 0.197, 0.215525),
    "GMAX": (2108, 0.147, 0.127, 0.0),
    "HAM": (2310, 0.0976, 0.325, 0.202458),
    "BFSH": (511.2, 0.1103, 0.1, 0.214675),
    "RF": (1169, 0.114, 0.305, 0.0872665),
    "VAS": (5169, 0.0993, 0.123, 0.0631),
    "GAS": (1954, 0.051, 0.39, 0.172788),
    "SOL": (3123, 0.05, 0.25, 0.436332),
    "TA": (905, 0.098, 0.223, 0.0872665),
}
# ------------------------------------------------------------ Table A2 (upper limb)
ARM_PROPERTIES = {
    "CORB": (208.2, 0.0932, 0.08, 0.471239),
    "TRIL": (771.8, 0.134, 0.19, 0.20944),
    "TRILH": (1435, 0.1138, 0.098, 0.15708),
    "BICL": (525.1, 0.1157, 0.285, 0.0),
    "BICB": (316.8, 0.1321, 0.1923, 0.0),
    "BRACH": (1177.37, 0.0858, 0.0535, 0.0),
    "DEL1": (707.7, 0.094, 0.086, 0.0872665),
    "DEL2": (1324.4, 0.0949, 0.072, 0.0872665),
    "DEL3": (2597.8, 0.0748, 0.065, 0.0872665),
    "LATD": (786.8, 0.2656, 0.0945, 0.0),
    "PECM1": (571.2, 0.183, 0.043, 0.0),
    "PECM2": (683.2, 0.15, 0.026, 0.0),
    "TERM": (851.2, 0.121, 0.026, 0.0),
    "SUPR": (869.4, 0.0591, 0.064, 0.0),
}

# Rajagopal2016 hip centre in the pelvis (its pelvis frame is H1120's); GMED and AMAG pelvis
# points are moved with the hip centre: p_H1120 = p_Raj - HIP_RAJ + HIP_H1120
HIP_RAJAGOPAL = (-0.056276, -0.07849, 0.07726)

# ------------------------------------------------------------------- leg paths
LEG_PATHS = {
    # H1120 (hfd points converted to OpenSim frames, as in H1120_planar.osim)
    "HAM": [("pelvis", (-0.12596, -0.10257, 0.06944)), ("tibia", (-0.028, -0.02, 0.02943)),
            ("tibia", (-0.021, -0.04, 0.0343))],
    "BFSH": [("femur", (0.005, -0.2111, 0.0234)), ("tibia", (-0.028, -0.02, 0.02943)),
             ("tibia", (-0.021, -0.04, 0.0343))],
    "GMAX": [("pelvis", (-0.1349, 0.0176, 0.0563)), ("pelvis", (-0.1376, -0.052, 0.0914)),
             ("femur", (-0.0426, -0.053, 0.0293)), ("femur", (-0.0156, -0.1016, 0.0419))],
    "ILIAC": [("pelvis", (-0.0674, 0.0365, 0.0854)), ("pelvis", (-0.03, -0.01, 0.081)),
              ("femur", (0.025, -0.035, 0.008)), ("femur", (-0.0193, -0.0621, 0.0129))],
    "PSOAS": [("lumbar", (0.015, 0.08, 0.02)), ("pelvis", (-0.03, -0.01, 0.07)),
              ("femur", (0.025, -0.035, 0.0038)), ("femur", (-0.0188, -0.0597, 0.0104))],
    "RF": [("pelvis", (-0.0295, -0.0311, 0.0968)), ("femur", (0.038, -0.34, 0.004)),
           ("tibia", (0.038, 0.025, 0.0018))],
    "VAS": [("femur", (0.029, -0.1924, 0.031)), ("femur", (0.038, -0.34, 0.007)),
            ("tibia", (0.038, 0.025, 0.0018))],
    "GAS": [("femur", (-0.02, -0.388, -0.024)), ("calcn", (0.0, 0.031, -0.0053))],
    "SOL": [("tibia", (-0.0024, -0.1533, 0.0071)), ("calcn", (0.0, 0.031, -0.0053))],
    "TA": [("tibia", (0.0179, -0.1624, 0.0115)), ("tibia", (0.0329, -0.3951, -0.0177)),
           ("calcn", (0.1166, 0.0178, -0.0305))],
    # Rajagopal2016 glmed2_r (the middle of its three gluteus medius parts) and addmagMid_r
    # (the middle adductor magnus part); pelvis points marked "pelvis_raj" are moved
    "GMED": [("pelvis_raj", (-0.085, 0.0316, 0.0675)), ("femur", (-0.0258, -0.0058, 0.0527))],
    "AMAG": [("pelvis_raj", (-0.05266, -0.12075, 0.02854)),
             ("femur", (0.00242, -0.1624, 0.02922))],
}

# ------------------------------------------------------------------- arm paths
# Elbow muscles: arm26 (Holzbaur et al. 2005 via OpenSim's arm26.osim), TRIlong -> TRIL,
# TRIlat -> TRILH, BIClong -> BICL, BICshort -> BICB, BRA -> BRACH.  arm26 wraps TRI over
# a cylinder at the elbow, BIClong over the humeral head ellipsoid: stsbio has no wrapping,
# so the paths are the via points alone (the arm26 humeral via points already keep them off
# the joint centres); BRACH gets an anterior via point above the elbow (below).
ARM_PATHS = {
    "BICL": [("arm26_base", (-0.039235, 0.00347, 0.14795)),
             ("arm26_base", (-0.028945, 0.01391, 0.15639)),
             ("humerus_a26", (0.02131, 0.01793, 0.01028)),
             ("humerus_a26", (0.02378, -0.00511, 0.01201)),
             ("humerus_a26", (0.01345, -0.02827, 0.00136)),
             ("humerus_a26", (0.01068, -0.07736, -0.00165)),
             ("humerus_a26", (0.01703, -0.12125, 0.00024)),
             ("humerus_a26", (0.0228, -0.1754, -0.0063)),
             ("forearm_a26", (0.00751, -0.04839, 0.02179))],
    # BICB: arm26's second base point (below the coracoid tip) dropped: without the
    # scapula's upward rotation it made the short head a shoulder extensor above 20 deg
    "BICB": [("arm26_base", (0.004675, -0.01231, 0.13475)),
             ("humerus_a26", (0.01117, -0.07576, -0.01101)),
             ("humerus_a26", (0.01703, -0.12125, -0.01079)),
             ("humerus_a26", (0.0228, -0.1754, -0.0063)),
             ("forearm_a26", (0.00751, -0.04839, 0.02179))],
    "TRIL": [("arm26_base", (-0.05365, -0.01373, 0.14723)),
             ("humerus_a26", (-0.02714, -0.11441, -0.00664)),
             ("humerus_a26", (-0.03184, -0.22637, -0.01217)),
             ("humerus_a26", (-0.01743, -0.26757, -0.01208)),
             ("forearm_a26", (-0.0219, 0.01046, -0.00078))],
    "TRILH": [("humerus_a26", (-0.00599, -0.12646, 0.00428)),
              ("humerus_a26", (-0.02344, -0.14528, 0.00928)),
              ("humerus_a26", (-0.03184, -0.22637, -0.01217)),
              ("humerus_a26", (-0.01743, -0.26757, -0.01208)),
              ("forearm_a26", (-0.0219, 0.01046, -0.00078))],
    # arm26 BRA origin and insertion; via point 1.6 cm anterior of the distal humerus (the
    # brachialis lies on the anterior capsule of the elbow), keeps it a flexor at full
    # extension as measured (Murray et al. 1995: ~0.5-1 cm at 0 deg)
    "BRACH": [("humerus_a26", (0.0068, -0.1739, -0.0036)),
              ("humerus_a26", (0.0215, -0.2550, -0.0080)),
              ("forearm_a26", (-0.0032, -0.0239, 0.0009))],
    # Shoulder muscles: origins on the shoulder girdle (fixed to the thorax: the model has
    # no scapula/clavicle) and insertions on the humerus from the attachment descriptions of
    # Gray's Anatomy and the attachment-site data of van der Helm (1994) / Garner & Pandy
    # (2001) used by Seth et al. (2019) and Holzbaur et al. (2005), placed relative to the
    # GH centre of a 1.80 m male; straight lines (a via point where a muscle wraps).
    # DEL1: lateral third of the clavicle -> deltoid tuberosity (anterior part)
    "DEL1": [("gh", (0.04, 0.045, -0.03)), ("humerus", (0.012, -0.14, 0.012))],
    # DEL2: lateral border of the acromion -> deltoid tuberosity
    "DEL2": [("gh", (-0.005, 0.035, 0.02)), ("humerus", (0.005, -0.125, 0.014))],
    # DEL3: spine of the scapula -> deltoid tuberosity (posterior part)
    "DEL3": [("gh", (-0.045, 0.01, -0.035)), ("humerus", (-0.005, -0.11, 0.012))],
    # SUPR: supraspinous fossa -> superior facet of the greater tubercle (over the head)
    "SUPR": [("gh", (-0.04, 0.03, -0.10)), ("humerus", (0.005, 0.012, 0.025))],
    # CORB: coracoid process (arm26's BICshort origin) -> medial humeral shaft, mid-length
    "CORB": [("arm26_base", (0.004675, -0.01231, 0.13475)),
             ("humerus", (0.0, -0.13, -0.01))],
    # LATD: spinous processes T7-T12 / thoracolumbar fascia -> over the inferior angle of
    # the scapula (via) -> floor of the intertubercular groove
    "LATD": [("gh", (-0.09, -0.30, -0.15)), ("gh", (-0.07, -0.12, -0.07)),
             ("humerus", (0.01, -0.045, -0.005))],
    # PECM1: medial half of the clavicle -> lateral lip of the intertubercular groove
    "PECM1": [("gh", (0.07, -0.01, -0.16)), ("humerus", (0.015, -0.06, 0.005))],
    # PECM2: sternum (manubrium/body) -> lateral lip of the intertubercular groove
    "PECM2": [("gh", (0.08, -0.085, -0.17)), ("humerus", (0.015, -0.055, 0.005))],
    # TERM: inferior angle of the scapula -> medial lip of the intertubercular groove
    "TERM": [("gh", (-0.08, -0.12, -0.08)), ("humerus", (0.005, -0.05, -0.01))],
}

#: the muscle groups in the model's order: Table 1's rows (stsbio.control.pathways)
LEG_ORDER = LOWER_LIMB_GROUPS
ARM_ORDER = UPPER_LIMB_GROUPS
