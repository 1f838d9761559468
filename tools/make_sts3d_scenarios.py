"""Write the 3-D study's 12 scenarios (4 strategies x 3 conditions) from studies/sts3d/base.toml,
and the stage scenarios in stages/: the arm searches (<S>_<condition>_arms.toml, ARM_SEARCH)
and the low seat in steps (<S>_low_<mm>.toml, LOW_SEAT_STEPS).

    python tools/make_sts3d_scenarios.py

Conditions (thesis 3.6): ``normal`` seat; ``low`` seat (10 cm lower, its own seated pose,
a fall test from 2.0 s and a forward-pelvis lean range); ``unloaded`` knees (normal seat
plus a knee joint load penalty on the peak: |F|/BW above 3 BW, squared, KNEE_LOAD).  All
charge the lowest pelvis height from 1.5 s (STANDS_THROUGH) and a GRF peak above 1.75 BW
(GRF_LIMIT).
Strategies (3.3): AC keeps the arms crossed with arm range measures (within 10 deg of the
seated AC angles; the report accepts 15) and must not lean on the legs; AS swings the
arms forward (shoulder-flexion, elbow and humerus-rotation ranges) without touching the
legs; AP keeps its hands on the armrests until seat-off; TP has no arm measures.  Each
constant below says which run taught it (studies/sts3d/curriculum/runs/README.md).  As in
the thesis, the low-seat and unloaded runs warm-start from the normal-seat solution of
their strategy (``init = results/<S>_normal/best.par``), so run the normal ones first
(``stsbio study --optimize`` does that).
"""
from __future__ import annotations

import math
from pathlib import Path

from stsbio.poses import seated_pose
from stsbio.scenario import load_scenario
from stsbio.scenario.spec import DEFAULTS as SCENARIO_DEFAULTS
from stsbio.study.acceptance import STAND_FROM, STAND_HEIGHT

HERE = Path(__file__).resolve().parents[1] / "studies" / "sts3d"
STRATEGIES = ("AC", "AS", "AP", "TP")
CONDITIONS = ("normal", "low", "unloaded")
ARM_DOFS = ("arm_flex", "arm_add", "arm_rot", "elbow_flex")
#: the report accepts +-15 deg; the measure's window is narrower to leave a margin.  The
#: humerus rotation's is narrower still: holding the seated arm angles, run 5's best lean
#: keeps the forearms 17-53 mm off the thighs, but its humeri rotated out 13-17 deg as the
#: trunk leant, lowering the forearms onto the opposite thighs (0.08-0.17 BW)
AC_ARM_HALF_RANGE_DEG = {"arm_flex": 10.0, "arm_add": 10.0, "arm_rot": 5.0, "elbow_flex": 10.0}
#: per deg^2 outside the range (time-averaged): the AC arms drifted 26 deg at 0.01 and
#: their elbows 29 deg at 0.1 (curriculum stage 7); at 1.0 an elbow still moved 16 deg (stage 15)
AC_ARM_WEIGHT = 2.0
#: the humerus rotation's, 10 times more: at 2.0 run 7 (129 generations) still rotated the
#: humeri out 7-13 deg through the lean (the range cost 15-20, the thigh contact 220).  At
#: 20 (run 8, 30 generations) they still rotated out up to 12 deg and pressed harder
#: (0.18 BW): the seated pose clears the thighs by only 16 mm in the deepest lean, about
#: 4 deg of humerus rotation for a 25 cm forearm (tools/arm_thigh_clearance.py)
AC_ARM_WEIGHTS = {"arm_rot": 20.0}
#: ... and the largest excursion (deg^2 beyond +-13 deg, aggregate max): AC's arm-search
#: runs 5 and 5b (395 generations) stood with arms crossed on average but one arm angle
#: 18-19 deg away from the seated one for a moment, which the time-average charged 2-26
AC_ARM_PEAK_HALF_RANGE_DEG = 13.0
AC_ARM_PEAK_WEIGHT = 5.0
#: per-strategy controller settings over base.toml's.  AC: three states (lean, rise, stand),
#: warm-started from the curriculum (curriculum/runs/README.md): stage 7's lean and rise
#: states with stage 12's quiet stand state (tools/make_state_inits.py three).
#: AS, AP, TP start from the AC rise of stage 22 (its trunk and seat-off are better than
#: stage 15's): with it AS stands until 2.5 s with the shoulders flexing 14 deg, TP until
#: 2.1 s (stage 15's: 2.5 s, 2.3 s; the stage 7 controller fell at 1.9-2.2 s in all three);
#: AP falls at 1.5 s with either (stage 15's until 1.6 s).
#: TP starts from AS stage 2's rise instead: it stands until 2.5 s on TP (curriculum/runs).
#: AP starts from TP's solution (hands already on a support): from the AC rise and AS
#: stage 2 its hands slid off the armrests within 0.06 s (about 0.04 BW on each) and it was
#: still seated at 1.5 s, so every candidate ended at the fall test with nearly equal scores.
CONTROLLER = {s: {"states": ["P1", "P2", "P3"], "init": init} for s, init in (
    ("AC", "init/AC_three_state_calm.par"), ("AS", "init/AC_normal_stage22_best.par"),
    ("AP", "results/TP_normal/best.par"), ("TP", "init/AS_normal_stage2_best.par"))}
#: AC's arms hold per-side parameters (see REWEIGHED_STAGES, "sided"): its solutions'
#: .par files name them so, and a symmetric controller would not read them
CONTROLLER["AC"]["per_side_limbs"] = ["upper"]
#: AP's hands stay on the armrests until seat-off: at least 0.05 BW on each (the report's
#: "uses the hands"), time-averaged shortfall per BW over 0-1.2 s (0.04 BW short throughout
#: costs 12 per arm).  As the thesis's arm range measures (3.5), a help to find solutions.
#: Stage 1 (weight 300) stood by generation 10 but with its hands off the armrests from
#: 0.1 s on (15 per arm) and its forearms on the thighs instead; stage 2 weighs it 10 times
#: more (AP_ON_ARMRESTS_WEIGHT).
AP_ON_ARMRESTS_WEIGHT = 3000.0
AP_ON_ARMRESTS = [{"type": "ContactForce", "name": f"hand_on_armrest_{s}",
                   "pairs": [f"armrest_{s}"], "min_bw": 0.05, "max_bw": math.inf,
                   "stop_time": 1.2, "weight": AP_ON_ARMRESTS_WEIGHT} for s in "rl"]
#: AP keeps its forearms off the thighs too (NO_PUSH at AS's weight): from TP_normal with
#: its arms' antagonist and trunk feedback off, the arm search (results/AP_normal_quiet)
#: kept 0.07-0.29 BW on each armrest but leaned up to 1.15 BW per arm on the thighs, which
#: is TP's strategy.
#: AP rises later than TP at first: a fall test from 1.5 s ended its warm starts seated
AP_FALL_AFTER = 2.0  # s
#: AC's crossed forearms, and AS's swinging arms, must not lean on the thighs: AC's stage 19
#: best pushed 0.6 BW with its left forearm at seat-off, AS's stage 2 0.29 BW per arm
#: (counted as push-off by the report).  The peak above 0.02 BW, per BW (averaged at
#: weight 300, AC stage 21, a 0.7 BW peak cost only 8).
#: AC's arm-search runs (curriculum/runs/AC_normal_arms_run1) kept 0.18 BW per arm on the
#: thighs at weight 100 (29 of 188), so AC's weighed 3 times more, as AS's; at 300 runs 5
#: and 5b still leaned 0.08-0.17 BW on them (50 of 190), a cheap push-off, so 2000
AC_NO_PUSH_WEIGHT = 2000.0
NO_PUSH = {"type": "ContactForce", "name": "arms_on_legs",
              "pairs": ["arm_body_r", "arm_body_l"], "exclude": ["torso"], "max_bw": 0.02,
              "aggregate": "max", "weight": 100.0}
#: AS swings the arms forward while it rises.  From the AC rise, stage 1 of AS_normal stood
#: at generation 39 with the shoulders flexing only 7 deg (the report asks >= 10) and the
#: humerus rotating in until a wrist met the opposite thigh; so, as the thesis did for its
#: first runs (3.5: range measures on the arm joints "to increase the speed of finding
#: solutions"), AS has shoulder-flexion ranges around seat-off (per deg^2 below, averaged
#: over the window).
#: Stage 3 showed why AS's forearms met the thighs: from the AC rise, the humeri rotated in
#: 70-90 deg, folding the forearms across the belly (AC's habit); so the humerus rotation is
#: kept within 30 deg of AS's seated 0 (its seated pose, thesis 3.3) too (weight 0.02 per
#: deg^2: 53 per arm for stage 3's best).  Stage 4 (214 generations) still rotated them in
#: 50-66 deg (10 per arm) and touched the opposite thigh with 0.137 BW per arm (20), a
#: small share of its fitness (136); stage 5 weighs both 5 and 3 times more
#: (AS_ROT_WEIGHT, AS_NO_PUSH_WEIGHT).
#: Stage 5 (50 generations) was no better, and with the arm muscles passive the forearms
#: drop onto the thighs: arms held at 90 deg elbows over the lap reach the thighs in the
#: lean.  Stage 6 asks for the swing of the experiments instead (thesis Figure 3: the
#: shoulders flex forward through the lean): arm_flex >= 40 deg with the elbows opened to
#: <= 45 deg over the lean and seat-off (AS_SWING_DEG, AS_REACH_ELBOW_DEG), which puts the
#: hands ahead of the knees, clear of the thighs.
AS_ROT_WEIGHT = 0.1
AS_NO_PUSH_WEIGHT = 300.0
AS_SWING_DEG = 40.0
AS_REACH_ELBOW_DEG = 45.0
AS_SWING = [m for s in "rl" for m in (
    {"type": "DofRange", "name": f"arm_swing_{s}", "dof": f"arm_flex_{s}",
     "min_deg": AS_SWING_DEG, "start_time": 0.6, "stop_time": 1.3, "weight": 0.2},
    {"type": "DofRange", "name": f"arm_reach_{s}", "dof": f"elbow_flex_{s}",
     "max_deg": AS_REACH_ELBOW_DEG, "start_time": 0.6, "stop_time": 1.3, "weight": 0.1},
    {"type": "DofRange", "name": f"arm_rot_{s}_range", "dof": f"arm_rot_{s}",
     "min_deg": -30.0, "max_deg": 30.0, "weight": AS_ROT_WEIGHT})]
LOW_FALL_AFTER = 2.0  # s
#: the low seat's lean: TP_low runs 1-2 (189 generations) bent the lumbar spine to -78 deg
#: but tilted the pelvis back (25 -> 34 deg) instead of forward, hips held at 51-58 deg, and
#: fell backwards off a late knee extension.  TP_normal's solution tilts the pelvis from 30
#: to -25 deg through the lean; so low-seat scenarios ask for a forward pelvis over the lean
#: and seat-off (pelvis_tilt <= 0 deg over 0.7-1.3 s, per deg^2, averaged), a range measure
#: of the kind the thesis used "to increase the speed of finding solutions" (3.5).
LOW_LEAN = {"type": "DofRange", "name": "low_seat_lean", "dof": "pelvis_tilt",
            "max_deg": 0.0, "start_time": 0.7, "stop_time": 1.3, "weight": 0.1}
#: knee unloading (thesis 3.6: "an additional penalty measure ... to penalize knee joint
#: load"; its form is not given): the peak above 3 BW, squared.  Time-averaged (weight 10)
#: it cost 19 for TP_normal's rise and, in 40 generations of TP_unloaded, lowered the peak
#: only from 8.24 to 7.75 BW (-6 %): the load is above 3 BW only around seat-off.  On the
#: peak at weight 2 per knee (83 of 171 for TP_unloaded run 1's best), 75 generations
#: lowered it to 7.56 BW (-8 %); run 2, from run 1's best, weighs it 5 times more.
KNEE_LOAD = {"type": "JointLoad", "name": "knee_load", "joints": ["knee_r", "knee_l"],
             "max_bw": 3.0, "squared_penalty": 1.0, "aggregate": "max", "weight": 10.0}

#: rises trade height for their other terms (a slower rise lowers the knee load):
#: AS_unloaded run 2 reached 6.03 BW (-26 %) with its pelvis dipping to 0.860 m after 1.5 s,
#: which base.toml's time-averaged PelvisHeight (weight 300) charged only 0.7, and the AC
#: arm-search run's best dipped to 0.866 m.  So every scenario also charges the lowest
#: height from 1.5 s (aggregate max), aimed 1.5 cm above the report's 0.88 m: 3.5 cm short
#: costs 105.  (The shipped TP_normal and AS_normal were optimized before it; their run
#: folders keep their own scenarios.)
STANDS_THROUGH = {"type": "PelvisHeight", "name": "stands_through", "min_height": 0.895,
                  "start_time": 1.5, "aggregate": "max", "weight": 3000.0}

#: base.toml's GRF_peak (above 1.5 BW, weight 200) charges 1.84 BW only 8 more than the
#: report's limit of 1.8 BW, and the AC and AP arm searches stalled at 1.84-1.85 BW; so
#: every scenario also charges the peak above 1.75 BW steeply (1.84 BW costs 90).
GRF_LIMIT = {"type": "GroundReactionForce", "name": "GRF_limit", "max_bw": 1.75,
             "aggregate": "max", "weight": 1000.0}


def scenario(base, strategy: str, condition: str):
    seat = "low" if condition == "low" else "normal"
    measures = list(base.measures)
    if strategy == "AC":
        q = seated_pose("MCFB1", "AC", seat)
        for side in "rl":
            for d in ARM_DOFS:
                c = f"{d}_{side}"
                a = math.degrees(q[c])
                measures.append({"type": "DofRange", "dof": c,
                                 "weight": AC_ARM_WEIGHTS.get(d, AC_ARM_WEIGHT),
                                 "min_deg": round(a - AC_ARM_HALF_RANGE_DEG[d], 1),
                                 "max_deg": round(a + AC_ARM_HALF_RANGE_DEG[d], 1)})
                measures.append({"type": "DofRange", "name": f"{c}_peak", "dof": c,
                                 "weight": AC_ARM_PEAK_WEIGHT, "aggregate": "max",
                                 "min_deg": round(a - AC_ARM_PEAK_HALF_RANGE_DEG, 1),
                                 "max_deg": round(a + AC_ARM_PEAK_HALF_RANGE_DEG, 1)})
    if strategy == "AS":
        measures += [dict(m) for m in AS_SWING]
    if strategy == "AP":
        measures += [dict(m) for m in AP_ON_ARMRESTS]
    if strategy in ("AC", "AS", "AP"):   # every arm strategy but TP keeps off the legs
        measures.append(dict(NO_PUSH, weight=AC_NO_PUSH_WEIGHT if strategy == "AC"
                             else AS_NO_PUSH_WEIGHT))
    if condition == "unloaded":
        measures.append(dict(KNEE_LOAD))
    measures.append(dict(STANDS_THROUGH))
    measures.append(dict(GRF_LIMIT))
    controller = dict(CONTROLLER.get(strategy, {}))
    init = controller.get("init", base["controller"]["init"])
    controller["init"] = init if condition == "normal" else f"results/{strategy}_normal/best.par"
    sim = {}
    if condition == "low":
        # from the low seat a warm-started rise is first too slow to be up by 1.5 s; a fall
        # test from 1.5 s then ends every candidate at 1.5 s, seated, with nearly the same
        # score (TP_low's first run: 71 generations at 305-355, no gradient towards rising).
        # From 2.0 s, late rises are scored by how far below the height target they are.
        sim = {"fall_after": LOW_FALL_AFTER}
        measures.append(dict(LOW_LEAN))
    if strategy == "AP":
        sim = {"fall_after": max(AP_FALL_AFTER, sim.get("fall_after", 0.0))}
    return base.with_changes(name=f"{strategy}_{condition}", chair={"seat": seat},
                             simulation=sim,
                             pose={"strategy": strategy, "seat": seat},
                             controller=controller, measures=measures)


#: arm-search stages (stages/<S>_normal_arms.toml): the normal scenario, but the search
#: stds come from the init .par, whose arm parameters tools/make_arm_search_init.py widens
#: AP_unloaded too: its knee load came down only where the arms push harder (the thesis's
#: AP had the lowest knee load), and from AP_normal its run stalled at 7.34 BW (-5 %)
ARM_SEARCH = (("AC", "normal"), ("AS", "normal"), ("AP", "normal"), ("AP", "unloaded"))


def arm_search(sc):
    return sc.with_changes(name=f"{sc.name}_arms", controller={
        "use_init_std": True, "init": f"../init/{sc.name}_arms.par"})


#: one-state stages (stages/<scenario>_<stage>.toml): the scenario with some measures
#: reweighed, searching some controller states from an init .par (init/<scenario>_<stage>.par,
#: written by tools/make_state_search_init.py), every other parameter held.  For a rise that
#: is right but for one part: "stand" searches the stand state (P3) for the end posture,
#: "rise" the rise state (P2, where the knee load peaks, at seat-off), "lean" the seated
#: state (P1), "armhold" only the arm muscles of P1 and P2, "armstand" those and the stand
#: state (which can rebalance what the arms change).  Which stage each run used and what it
#: gave: curriculum/runs/README.md (AP_unloaded's "stand" then "rise" made its solution;
#: searching everything with the trunk weighed 10x had found nothing better).
STATE_STAGES = {"AP_unloaded": {"stand": {"trunk_upright": 3.0},
                                "rise": {"trunk_upright": 3.0, "knee_load": 30.0}},
                "AC_normal": {"armhold": {}, "lean": {}, "stand": {"trunk_upright": 3.0},
                              "armstand": {"trunk_upright": 3.0}},
                "TP_low_440": {"stand": {"trunk_upright": 3.0}},
                "AP_low_490": {"stand": {"trunk_upright": 3.0}},
                "AP_low_465": {"stand": {"trunk_upright": 3.0}},
                "TP_low_465": {"stand": {"trunk_upright": 3.0}},
                "AS_low_465": {"stand": {"trunk_upright": 3.0}}}


#: seat-robust stages (stages/<scenario>_<stage>.toml): the low step's scenario scored on
#: several seats at once (``[chair] seat_heights``, fitness their mean), from
#: init/<scenario>_<stage>.par.  TP's 0.465 m rise (stand stage) fell from 7.5 mm lower;
#: 0.465-0.44 m at once kept only 0.465 m standing (73 generations), hence 7.5 mm first.
ROBUST_STAGES = {"TP_low_440": {"robust": (0.465, 0.4525, 0.44)},
                 "TP_low_465": {"robust2": (0.465, 0.4575)}}


#: the seat-robust ladders (stages/<S>_low_r<0.1 mm>.toml): strategy -> (seats, start).
#: Each step is scored on its own seat (the nominal one, first) and the one above, 7.5 mm
#: apart (0.465 and 0.4575 m stood together after 16 generations of TP_low_465_robust2,
#: where 0.465-0.44 m at once had not), warm-started from the step before; the first
#: seat is the start's own (TP: TP_low_465_robust2's; AP, AS: the 0.49 m step's stand
#: stage).  Below 0.435 m the steps are 3.75 mm, then 3 mm apart (TP: 0.4275 m still fell
#: after 100 generations from 0.435 m).  run_low_seat_robust.sh runs TP's.
_BELOW_435 = (0.43125, 0.4275, 0.42375, 0.42, 0.417, 0.414)
ROBUST_LADDERS = {
    "TP": ((0.4575, 0.45, 0.4425, 0.435) + _BELOW_435,
           "../results/TP_low_465_robust2/best.par"),
    "AP": ((0.49, 0.4825, 0.475, 0.4675, 0.46, 0.4525, 0.445, 0.4375) + _BELOW_435,
           "../init/AP_low_490_stand_best.par"),
    "AS": ((0.49, 0.4825, 0.475, 0.4675, 0.46, 0.4525, 0.445, 0.4375) + _BELOW_435,
           "../init/AS_low_490_stand_best.par"),
    # AC: from AC_low_490's best (every parameter from AC_normal's solution; committed as
    # init/AC_low_490_best.par, which the ladder's first run started from); its next 2.5 cm
    # step (AC_low_465, 27 generations) found nothing that stood
    "AC": ((0.49, 0.4825, 0.475, 0.4675, 0.46, 0.4525, 0.445, 0.4375) + _BELOW_435,
           "../results/AC_low_490/best.par")}
ROBUST_LADDER_OPTIMIZER = {"popsize": 32, "sigma": 0.3, "max_generations": 20}
#: below 0.435 m, searching every parameter of a TP step for 30-100 generations found
#: nothing that stood, where the stand state alone (0.43125 m), or the rise and stand
#: states together (0.4275 m), stood within 20: every step also has these state stages,
#: which tools/run_seat_ladder.py searches first ("stand": P3, "risestand": P2 and P3);
#: "restand" (P3 again) after everything was searched (0.42 m: no fall, but the pelvis sank
#: to 0.748 m, until the stand state alone was searched again)
#: ladder stage name -> the controller states it searches
LADDER_STAGES = {"stand": ("P3",), "risestand": ("P2", "P3"), "restand": ("P3",)}
STATE_STAGES.update({f"{s}_low_r{round(h * 10000)}": {stage: {"trunk_upright": 3.0}
                                                      for stage in LADDER_STAGES}
                     for s, (seats, _) in ROBUST_LADDERS.items() for h in seats[1:]
                     if s != "TP" or h < 0.435})
STATE_STAGES["AS_low_490"] = {"stand": {"trunk_upright": 3.0}}

#: hold stages (stages/<step>_hold.toml): a step's stand stage simulated to ``duration`` s
#: instead of 3 s, so that its measures (no fall, pelvis height, mass centre over the feet)
#: also score the second after the study's window.  TP_low_r4140's restand best passed
#: every check at 0.414 m but ended leaning back, the feet ahead of the hips, and fell at
#: 3.19 s: within 3 s nothing scored the fall in progress.  To 4 s ("hold": 25 generations
#: of P3 kept only the 0.417 m seat standing) and to 3.5 s ("hold35": 17, the same).  Its
#: mass centre passed behind the feet from 2.2 s (24 cm behind their middle at 3 s) while
#: BalanceOverFeet, averaged from seat-off (1.2 s), charged only a few cm: "balance" adds
#: the same measure from 2 s on, weighed 10x (P3: 19 generations, no better than its
#: start); "risebalance" searches the rise state with it (22: the same); "balance3" is
#: "balance" in the study's 3 s (best at generation 16 of 28: stands to 3 s on both seats
#: but falls at 3.21 s).  "capture" charges Hof's extrapolated mass centre (position plus
#: velocity / omega0) outside the feet from 2 s, which sees a fall in progress by 3 s
#: (from balance3's best: generation 11 of 26 halved it, 8.0 -> 3.8 cm, with a 2.5 BW GRF
#: spike; the population then drifted off); "risecapture" searches the rise state with it
#: (60 generations, best 130.0 at 55: stands to 3 s, falls at 3.89 s as TP_normal does at
#: 3.88 s, but the pelvis is 0.875 m at 1.5 s, not 0.88); "riselift" weighs the lowest
#: pelvis height 3x more (60 generations, best 229.7 at 35: 0.876 m); "leanlift" searches
#: the seated state P1 (the lean that the rise's momentum comes from) with those weights.
#: risecapture resumed to 120 generations passed every check (best 98.5 at 118) but hops:
#: its feet leave the ground for 43 ms at the end of the rise; "noflight" adds a floor on
#: the vertical GRF (the largest shortfall below 0.05 BW from 0.5 s, weighed 3000; it
#: charges any flight the same, 75: 33 generations cut it to 14.5 ms, then nothing);
#: "ground" charges the flight's length instead (FlightTime, 5000 per s: 43 ms = 217).
#: ground's best (resumed to 171 generations) kept a 17.5-18 ms flight while it improved
#: the rest; "ground2" weighs the flight 4x more (20000 per s) from that best.
#: step -> stage name -> (the states searched, duration s, measures added, weights changed)
BALANCE_LATE = {"type": "BalanceOverFeet", "name": "balance_late", "start_time": 2.0,
                "weight": 3000.0}
CAPTURE_LATE = dict(BALANCE_LATE, name="capture_late", extrapolated=True)
GRF_FLOOR = {"type": "GroundReactionForce", "name": "GRF_floor", "min_bw": 0.05,
             "max_bw": float("inf"), "start_time": 0.5, "aggregate": "max", "weight": 3000.0}
FLIGHT = {"type": "FlightTime", "name": "flight", "start_time": 0.5, "weight": 5000.0}
#: the trunk motors' targets in the stand state: searched with std 0.05 rad, not their
#: template's 0.001 (tools/run_seat_ladder.py's state stages; AP_unloaded_stand)
TRUNK_STDS = {"P3.lumbar_extension.P0": 0.05, "P3.thorax_extension.P0": 0.05}


def vas_scale(f: float) -> dict:
    """A ``[search] scale`` table: the rise state's VAS pre-activation and gains times f
    (the unloaded chains' hand change)."""
    return {r"^P2\.VAS\.(C0|KL|KV|KF)$": f}


HOLD_STAGES = {"TP_low_r4140": {
    "hold": (("P3",), 4.0, (), {}), "hold35": (("P3",), 3.5, (), {}),
    "balance": (("P3",), 3.5, (BALANCE_LATE,), {}),
    "risebalance": (("P2", "P3"), 3.5, (BALANCE_LATE,), {}),
    "balance3": (("P3",), 3.0, (BALANCE_LATE,), {}),
    "capture": (("P3",), 3.0, (CAPTURE_LATE,), {}),
    "risecapture": (("P2", "P3"), 3.0, (CAPTURE_LATE,), {}),
    "riselift": (("P2", "P3"), 3.0, (CAPTURE_LATE,), {"stands_through": 9000.0}),
    "leanlift": (("P1",), 3.0, (CAPTURE_LATE,), {"stands_through": 9000.0}),
    "noflight": (("P2", "P3"), 3.0, (CAPTURE_LATE, GRF_FLOOR), {}),
    "ground": (("P2", "P3"), 3.0, (CAPTURE_LATE, FLIGHT), {}),
    "ground2": (("P2", "P3"), 3.0, (CAPTURE_LATE, dict(FLIGHT, weight=20000.0)), {})}}


#: timing stages (stages/<step>_<stage>.toml): only the states' durations searched (template
#: std 0.05 s), declared in [search] (no start file): risecapture's best rose 5 mm short of
#: 0.88 m at 1.5 s, and riselift (P2 + P3 with the height weighed 3x) found no faster
#: rise in 60 generations; one seat-off 10-20 ms earlier would (13 generations: the
#: population collapsed onto the start, 230.2, every sample the same rise: the states
#: switch on the 1 ms control step).  step -> stage -> start
TIMING_STAGES = {"TP_low_r4140": {"timing": "../init/TP_low_r4140_risecapture_best.par"}}


#: strategy transfers (stages/<S>_<condition>_from_<T>.toml): strategy S's scenario warm-
#: started from strategy T's rise, with the arms searched (AP_normal came from TP_normal's
#: solution this way, AP_normal_quiet_run1).  On the low seat, on the seats where T's rise
#: stands, with T's hold-stage measures (trunk upright weighed 3, the extrapolated mass
#: centre over the feet from 2 s, the flight as ground2 weighs it): AP's own seat ladder
#: (0.4825 m, P3: 40 generations) found nothing that stood.  AC from AS_normal: holding
#: AC's seated arm angles through AS_normal's, TP_normal's or AP_normal's rise keeps the
#: forearms at least 32, 43 or 47 mm off the thighs (tools/arm_thigh_clearance.py, "all arm"), where the AC
#: curriculum's deeper leans (lumbar -68...-85 deg) put them inside the thighs; AS_normal's
#: rise is the one without a hand push.  Its arms are the AC curriculum's best
#: (AC_ARMS: AC_normal_stand_run1, arms within their ranges): AS_normal's own arm reflexes
#: on the crossed pose rotate the humeri 120 deg (fitness 247822; AC's arms: 6374, falling
#: backwards at 1.6 s, the crossed arms' mass further back than the swinging ones').
#: Searching every parameter from there (sigma 0.3, 48 generations): every candidate fell;
#: the mass centre moves back from seat-off (1.08 s) on, so only the rise and stand states
#: are searched, as the seat ladder's "risestand" stages.
AC_ARMS = "../init/AC_normal_stand_best.par"
#: AS_low from AP_low_from_TP_run4's best ("AP"), the low-seat rise that stood (0.882 m)
#: with no arm support at all: replayed with AS's seated arms it rose to 0.867 m and fell
#: back onto the seat at 1.9 s, the shoulders still (+2 deg); AS_normal's arm reflexes on it
#: (arms_from) swung them 29 deg but hit the thighs (0.33 BW) and fell too.
#: (S, condition, T) -> (the seats (None: the scenario's), start, the [search] section:
#: AP's arms quieted as AP_normal's were, the others' searched as AS_normal's)
_LOW_SEATS = [0.414, 0.417]
#: AC from TP: the crossed arms' per-side parameters searched (every state), the rise held.
#: On the low seat the arms are those that came off the thighs on TP_unloaded's rise
#: (AC_normal_from_TP_unloaded_run1): TP_low's rise with them reaches 0.882 m, the right
#: forearm 1.2 BW on the thigh, falling at 2.0 s.  Searching the arms alone from there
#: (AC_low_from_TP_run1, 18 generations) kept the forearm on the thigh (0.96 BW): TP_low's
#: rise needs its hands' 0.6 BW, so every parameter is searched (as AP_low_from_TP's run 2
#: found a low-seat rise with no arm support from TP_low's).  AS_low's rise with these arms
#: throws the right arm about (its rotation up to 170 deg past the crossed band), falling
#: (AC_low_from_TP_run2, 25 generations: nothing stood, the forearm 0.5 BW on the thigh).
#: AC_low_from_AP: every parameter searched from AP_low_from_TP_run4's best (the low-seat
#: rise that stood with no arm support) with AC_normal_sided_run1's arms, the start of the
#: nine (AP_low's, TP_low's or that rise, with the AC curriculum's, AC_normal's or the
#: sided run's arms) that scored best (15458; AP_low's solution with the curriculum's 25973)
AC_TP_ARMS = "../init/AC_normal_from_TP_unloaded_run1_best.par"
_AC_ARM_SEARCH = {"arms_from": AC_ARMS, "arm_states": ["P1", "P2", "P3"], "arm_std": 0.1}
#: AC_unloaded from AC_normal's best: the rise and stand states, the trunk targets, the
#: per-side arms (std 0.05)
_AC_UNLOADED_SEARCH = {"states": ["P2", "P3"], "std": TRUNK_STDS,
                       "arm_states": ["P1", "P2", "P3"], "arm_std": 0.05}
TRANSFER_STAGES = {("AP", "low", "TP"): (_LOW_SEATS, "../init/TP_low_r4140_ground2_best.par",
                                         {"quiet_arms": True, "arm_std": 0.1}),
                   ("AS", "low", "TP"): (_LOW_SEATS, "../init/TP_low_r4140_ground2_best.par",
                                         {"arm_std": 0.1}),
                   ("AS", "low", "AP"): (_LOW_SEATS, "../init/AP_low_from_TP_run4_best.par",
                                         {"arm_std": 0.1}),
                   ("AC", "normal", "AS"): (None, "../results/AS_normal/best.par",
                                            {"arm_std": 0.1, "arms_from": AC_ARMS,
                                             "states": ["P2", "P3"], "std": TRUNK_STDS}),
                   ("AC", "normal", "AS_low"): (None, "../results/AS_low/best.par",
                                                {"arm_std": 0.1, "arms_from": AC_ARMS,
                                                 "states": ["P2", "P3"],
                                                 "std": TRUNK_STDS}),
                   ("AC", "normal", "TP_unloaded"): (None, "../results/TP_unloaded/best.par",
                                                     _AC_ARM_SEARCH),
                   ("AC", "normal", "TP"): (None, "../results/TP_normal/best.par",
                                            _AC_ARM_SEARCH),
                   ("AC", "unloaded", "TP_unloaded"): (
                       None, "../init/AC_normal_from_TP_unloaded_run1_best.par",
                       _AC_UNLOADED_SEARCH),
                   ("AC", "low", "TP"): (_LOW_SEATS, "../init/TP_low_r4140_ground2_best.par",
                                         {"arms_from": AC_TP_ARMS, "arm_std": 0.1}),
                   ("AC", "low", "AP"): (_LOW_SEATS, "../init/AP_low_from_TP_run4_best.par",
                                         {"arms_from": "../init/AC_normal_sided_run1_best.par",
                                          "arm_std": 0.1})}
TRANSFER_OPTIMIZER = {"popsize": 32, "sigma": 0.3, "max_generations": 100}
#: the crossed arms' peak-deviation measures (AC's "keeps the arms crossed" reads the largest)
_AC_ARM_PEAKS = {f"{d}_{s}_peak": 50.0 for d in ARM_DOFS for s in "rl"}
#: AC's transfers charge each arm's leg contact on its own (ARM_ON_LEGS, TRANSFER_ADDED)
#: instead of both arms' sum, and the lowest pelvis 9000
_AC_TRANSFER_WEIGHTS = {"arms_on_legs": None, "stands_through": 9000.0}
#: measure weights changed: AS_low_from_TP_run1 (60 generations at arms_on_legs' 300 per
#: BW) stood by pushing 1.5 BW on the thighs, TP's strategy; a term that must reach zero
#: has to dominate the fitness while it is not zero (TP_low's flight, ground2).  AP from
#: TP_low (AP_low_from_TP_run1, 16 generations at 300 per BW) went the same way: forearms
#: 0.8-0.9 BW on the thighs, the hands off the armrests; at 3000 (run 2, 85 generations)
#: its best stood from 0.417 m with no arm support at all (each hand's armrest shortfall
#: cost 75), so the hands on the armrests weighed 10x more (run 3, from run 2's best: by
#: generation 29 it stood from both seats, pushing 0.25 BW per armrest, with the pelvis
#: 0.79 m at 1.5 s); run 4, from run 3's best, weighed them as AP_normal does again and
#: the lowest pelvis height 3x (as riselift did): by generation 21 it stood at 0.882 m,
#: with the hands off the armrests; run 5, from run 4's best, weighs both.  AS from AP's
#: run 4 (no arm support): the lowest pelvis height as run 4 weighed it, the arm swing
#: (squared shortfall below 40 deg, deg^2) 5x AS_normal's 0.2, so that still arms (3900
#: deg^2, 3900 per arm and seat) cost about what a fall does
TRANSFER_WEIGHTS = {("AS", "low", "TP"): {"arms_on_legs": 3000.0},
                    ("AC", "normal", "AS_low"): {"arms_on_legs": 20000.0,
                                                 "stands_through": 9000.0},
                    ("AC", "normal", "TP_unloaded"): _AC_TRANSFER_WEIGHTS,
                    ("AC", "normal", "TP"): _AC_TRANSFER_WEIGHTS,
                    ("AC", "low", "TP"): _AC_TRANSFER_WEIGHTS,
                    ("AC", "low", "AP"): _AC_TRANSFER_WEIGHTS,
                    ("AC", "unloaded", "TP_unloaded"): dict(
                        _AC_TRANSFER_WEIGHTS, trunk_upright=30.0, **_AC_ARM_PEAKS),
                    ("AS", "low", "AP"): {"arms_on_legs": 3000.0, "stands_through": 9000.0,
                                          "arm_swing_r": 1.0, "arm_swing_l": 1.0},
                    ("AP", "low", "TP"): {"arms_on_legs": 3000.0, "stands_through": 9000.0,
                                    "hand_on_armrest_r": 30000.0,
                                    "hand_on_armrest_l": 30000.0}}
#: each arm's contact with the legs on its own (per-side arms: AC_normal_sided)
ARM_ON_LEGS = tuple({"type": "ContactForce", "name": f"arm_on_legs_{s}",
                     "pairs": [f"arm_body_{s}"], "exclude": ["torso"], "max_bw": 0.01,
                     "aggregate": "max", "weight": 20000.0} for s in "rl")
#: measures added to a transfer.  AC from AS_low: its first run (44 generations, P2 and P3
#: searched) converged on a rise that stands at 0.94 m by 1.4 s and falls backwards from
#: 1.6 s (the mass centre's x 0.10 m at 1.4 s, -0.25 m at 2.2 s), every candidate the
#: same fall; the extrapolated mass centre over the feet from 1.5 s
#: scores how far a fall has gone
TRANSFER_ADDED = {("AC", "normal", "AS_low"): (dict(CAPTURE_LATE, name="capture",
                                                    start_time=1.5),),
                  ("AC", "normal", "TP_unloaded"): ARM_ON_LEGS,
                  ("AC", "normal", "TP"): ARM_ON_LEGS, ("AC", "low", "TP"): ARM_ON_LEGS,
                  ("AC", "low", "AP"): ARM_ON_LEGS,
                  ("AC", "unloaded", "TP_unloaded"): ARM_ON_LEGS}
#: refined transfers (stages/<S>_<condition>_from_<T>_<stage>.toml): the transfer stage from
#: one of its bests, only part of the controller searched, some measures reweighed or added.
#: AP_low_from_TP_run5's best (101 generations, none better in its last 66) failed only
#: "stands" (the pelvis 0.877 m at 1.5 s, still rising: the rise 10-20 ms late) and "uses
#: the hands" (0.041 BW per arm, the hands resting 0.03-0.04 BW on the armrests while
#: seated): "push" searches the arms' seated and rise reflexes, the states' durations and
#: the stand state (the trunk targets too), its arms no longer quieted (they are run 5's).
#: By generation 19 it stood (0.883 m) but pushed less (0.033 BW): the time-averaged
#: armrest terms ask for a lean all the seated while, not the peak the check reads; "peak"
#: adds the filtered peak (ContactForce peak = true; 0.06 BW asked, 0.05 checked) from 0.9 s
#: (the report takes it from the rise's start, 0.8 s; the hands landing on the armrests at
#: 0 s already pass 0.06), weighed as the time-averaged terms were, which are weighed as
#: AP_normal weighs them.
#: AS_low_from_AP_run1's best (247 generations, none better in its last 70) swings the
#: arms 26 deg and stands, but the pelvis is 0.864 m after 1.5 s: "stand" searches the rise
#: and stand states, the state durations and the trunk targets, the height weighed 3x.
#: By generation 5 it stood (0.89 m), by 31 passed every check but "flexes the shoulders"
#: (+5 deg from the rise's start): its arms swing to 40 deg while still seated (0-0.7 s,
#: the seated state) and the check reads the gain from the movement's onset (0.68 s); the
#: swing term (at least 40 deg from 0.6 s) is met by a swing made before it.  "swing" asks
#: the arms to stay below 15 deg until 0.7 s as well, searching the seated state's arm
#: muscles with the rise and stand states: by generation 2 every candidate fell (the seated
#: swing is what moves the mass centre forward over the feet; lowering the seated state's
#: DEL1 and CORB pre-activations by 0.03 alone fell at 2.2 s).  "lift" instead asks the
#: arms for more during the rise, at least 55 deg from 1.1 to 1.4 s (40 at its start),
#: searching the stand stage's states.  Its best (60 generations) passes every check but
#: "stands upright" (-30.x deg at 3 s, 30 allowed): "upright" searches the stand state
#: alone with the trunk's end posture weighed 10x.
#: (S, condition, T) -> stage -> (start, [search], sigma, weights, measures added)
#: the measures added, one per arm (name_r, name_l)
ARM_STILL = tuple({"type": "DofRange", "name": f"arm_still_{s}", "dof": f"arm_flex_{s}",
                   "max_deg": 15.0, "stop_time": 0.7, "weight": 3.0} for s in "rl")
ARM_LIFT = tuple({"type": "DofRange", "name": f"arm_lift_{s}", "dof": f"arm_flex_{s}",
                  "min_deg": 55.0, "start_time": 1.1, "stop_time": 1.4, "weight": 3.0}
                 for s in "rl")
ARMREST_PEAK = tuple({"type": "ContactForce", "name": f"armrest_peak_{s}",
                      "pairs": [f"armrest_{s}"], "min_bw": 0.06, "max_bw": float("inf"),
                      "start_time": 0.9, "stop_time": 1.6, "peak": True, "weight": 30000.0}
                     for s in "rl")
_DURATIONS = ["P1.duration", "P2.duration"]
_AP_PUSH_SEARCH = {"quiet_arms": False, "states": ["P3"], "arm_states": ["P1", "P2"],
                   "parameters": _DURATIONS, "std": TRUNK_STDS}
_AS_RISE_SEARCH = {"states": ["P2", "P3"], "parameters": _DURATIONS, "std": TRUNK_STDS,
                   "arm_std": 0.1}
_AS_HEIGHT = {"stands_through": 27000.0}
REFINED_TRANSFERS = {("AC", "unloaded", "TP_unloaded"): {
    # the shipped AC_unloaded (knee 6.49 BW, AC_normal's 6.86) with the rise's VAS x 0.8,
    # as the other unloaded chains halved them: on generation 34's best x 0.8 stood with
    # the knee measure's peak 7.9 instead of 8.3 BW.  Same objective as the run before.
    "vas": ("../init/AC_unloaded_from_TP_unloaded_run1_best.par",
            dict(_AC_UNLOADED_SEARCH, scale=vas_scale(0.8)), 0.2, {}, ()),
    # the "vas" stage's best (the shipped AC_unloaded, 6.23 BW) peaks at the state
    # transition alone (1.135 s; 2.5 BW at 1.1 s, 5.4 at 1.2 s, under 3 BW from 1.4 s): its
    # VAS x 0.9-0.8 by hand cut the peak only to 6.0 BW and sank the pelvis, so the lean and
    # rise states and their durations are searched with the knee penalty weighed 3x, the
    # stand state held (27 generations: nothing better than its start, almost every change
    # to the lean falling; curriculum/runs/README.md)
    "knee": ("../results/AC_unloaded/best.par",
             {"states": ["P1", "P2"], "parameters": _DURATIONS, "std": {}, "arm_std": 0.05},
             0.2,
             {"knee_load": 30.0}, ())},
                     ("AC", "low", "AP"): {
    # run 1's best rises to 0.886 m at 1.6 s and sinks from 1.7 s: the rise and stand
    # states, the durations and the trunk targets, the extrapolated mass centre over the
    # feet from 1.5 s
    "stand": ("../init/AC_low_from_AP_run1_best.par",
              dict(_AS_RISE_SEARCH, arm_std=0.05, arms_from=None),
              0.2, {}, (dict(CAPTURE_LATE, name="capture", start_time=1.5),))},
                     ("AP", "low", "TP"): {
    "push": ("../init/AP_low_from_TP_run5_best.par", _AP_PUSH_SEARCH, 0.2, {}, ()),
    "peak": ("../init/AP_low_from_TP_push_best.par", _AP_PUSH_SEARCH, 0.2,
             {"hand_on_armrest_r": 3000.0, "hand_on_armrest_l": 3000.0}, ARMREST_PEAK)},
    ("AS", "low", "AP"): {
    "stand": ("../init/AS_low_from_AP_run1_best.par", _AS_RISE_SEARCH, 0.2, _AS_HEIGHT, ()),
    "swing": ("../init/AS_low_from_AP_stand_best.par",
              dict(_AS_RISE_SEARCH, arm_states=["P1"]), 0.2, _AS_HEIGHT, ARM_STILL),
    "lift": ("../init/AS_low_from_AP_stand_best.par", _AS_RISE_SEARCH, 0.2, _AS_HEIGHT,
             ARM_LIFT),
    "upright": ("../init/AS_low_from_AP_lift_best.par", {"states": ["P3"], "std": TRUNK_STDS},
                0.2, dict(_AS_HEIGHT, trunk_upright=30.0), ARM_LIFT)}}


#: reweighed stages (stages/<scenario>_<stage>.toml): the scenario from a committed best,
#: every parameter searched (template stds), some measures weighed so that what must reach
#: zero dominates.  AC's curriculum best (AC_normal_stand_run1) passes every check but AC's
#: "does not push off": its forearms rest 0.12 and 0.08 BW on the thighs through the lean
#: (arms_on_legs 276 of its 654 at 2000 per BW).  "clear" (every parameter, 100
#: generations) cut that only to 0.104 BW: its humeri rotate 14 deg out of the crossed pose
#: through the lean, and held at their seated rotation the forearms clear the thighs by
#: 17-36 mm (tools/arm_thigh_clearance.py), and it ends leaning 31 deg, its arms 15 deg off
#: the crossed pose; the arm pre-activations' template std is 0.01, so "hold" searches the
#: arm muscles alone (every state), std 0.1 as the transfers do, from the curriculum's best.
#: "hold" left the left forearm off its thigh (0.000 BW) and the right one on (0.098 BW):
#: one set of arm parameters holds two different postures (the right forearm crosses over
#: the left), and its humerus rotates 8 deg outwards through the lean while the left one
#: turns inwards to its 90 deg limit.  "sided" gives the arm muscles per-side parameters
#: ([controller] per_side_limbs; the legs and trunk stay symmetric), both sides starting
#: from the curriculum's best, and charges each arm's contact with the legs on its own.
#: (the per-side parameters are AC's controller's, CONTROLLER)
#: scenario -> stage -> (start, weights, sigma, the [search] section[, added measures]); a
#: weight of None drops the measure
REWEIGHED_STAGES = {"AC_normal": {
    "clear": ("../init/AC_normal_stand_best.par", {"arms_on_legs": 20000.0}, 0.15, {}),
    "hold": ("../init/AC_normal_stand_best.par", {"arms_on_legs": 20000.0}, 0.3,
             {"arm_states": ["P1", "P2", "P3"], "arm_std": 0.1}),
    "sided": ("../init/AC_normal_stand_best.par", _AC_TRANSFER_WEIGHTS, 0.3,
              {"arm_states": ["P1", "P2", "P3"], "arm_std": 0.1}, ARM_ON_LEGS)}}


def reweighed(measures, weights: dict) -> list:
    """``measures`` (scenario measure tables) with the named ones' weights replaced
    (None: left out); a measure without a name goes by its type (``Survival``), as the
    optimizer's results name it."""
    out = [dict(m, weight=weights.get(m.get("name", m["type"]), m["weight"]))
           for m in measures]
    return [m for m in out if m["weight"] is not None]


def reweighed_stage(sc, stage: str, start: str, weights: dict, sigma: float, search: dict,
                    added=()):
    measures = reweighed(sc.measures, weights) + [dict(m) for m in added]
    return sc.with_changes(name=f"{sc.name}_{stage}", measures=measures, search=dict(search),
                           controller={"init": start, "use_init_std": False},
                           optimizer=dict(TRANSFER_OPTIMIZER, sigma=sigma))


def transfer_stage(sc, key):
    """``sc`` (the condition's scenario) moved onto its TRANSFER_STAGES rise."""
    seats, start, search = TRANSFER_STAGES[key]
    source = key[2]
    changes, added, weights = {}, [], dict(TRANSFER_WEIGHTS.get(key, {}))
    if seats is not None:
        changes = {"chair": {"seat": "normal", "seat_heights": list(seats)},
                   "pose": {"seat": "normal"}}
        weights.setdefault("trunk_upright", 3.0)
        added = [dict(CAPTURE_LATE), dict(FLIGHT, weight=20000.0)]
    measures = reweighed(sc.measures, weights) + added + [
        dict(m) for m in TRANSFER_ADDED.get(key, ())]
    return sc.with_changes(
        name=f"{sc.name}_from_{source}", measures=measures,
        controller={"init": start, "use_init_std": False},
        search=dict(search), optimizer=TRANSFER_OPTIMIZER, **changes)


def refined_transfer(sc, key, stage: str, start: str, search: dict, sigma: float,
                     weights: dict, added=()):
    moved = transfer_stage(sc, key)
    measures = reweighed(moved.measures, weights) + [dict(m) for m in added]
    return moved.with_changes(name=f"{moved.name}_{stage}", search=dict(search),
                              measures=measures,
                              controller={"init": start},
                              optimizer=dict(TRANSFER_OPTIMIZER, sigma=sigma))


def timing_stage(sc, stage: str, start: str):
    held = hold_stage(sc, stage, 3.0, (CAPTURE_LATE,), {"stands_through": 9000.0})
    return held.with_changes(controller={"init": start, "use_init_std": False}, search={
        "parameters": [f"{s}.duration" for s in sc["controller"]["states"][:-1]]})


def hold_stage(sc, stage: str, duration: float, added=(), weights=None, states=()):
    """The step's state stage to ``duration`` s with ``added`` measures; ``states`` (and the
    trunk motors' targets, std 0.05, where P3 is searched) declared in ``[search]``: its
    start file (tools/make_state_search_init.py) holds the same stds, so the file now says
    what it searches."""
    held = state_stage(sc, stage, dict({"trunk_upright": 3.0}, **(weights or {})))
    trunk = TRUNK_STDS if "P3" in states else {}
    return held.with_changes(simulation={"duration": duration},
                             measures=list(held.measures) + [dict(m) for m in added],
                             search={"states": list(states), "std": dict(trunk)})


#: AC's ladder below 0.4825 m: the fall's time weighed 20x (Survival 6000).  Its steps' every
#: falling candidate scores the same stands_through (the whole shortfall), so the search
#: only sees when it falls through Survival's 300 per 3 s: at 0.4825 m one candidate of
#: generation 15 stood by chance (the population's median stayed near 3000, both seats
#: falling); at 0.475 m nothing in 50 generations, every best falling at 2.5 s.
LADDER_SURVIVAL = {"AC": (0.48, 6000.0)}
#: generations per step where a ladder's steps need more than ROBUST_LADDER_OPTIMIZER's
#: (``stsbio study --optimize`` runs each step for its own; AC_low_r4750 stood at 74)
LADDER_GENERATIONS = {"AC": 80}
#: (below this seat, sigma): AC's steps under 0.465 m search the legs and trunk alone from
#: a standing start, where sigma 0.3 stayed at 1236 for 15 generations (AC_low_r4600, a
#: restart) and 0.08-0.12 moved (runs 3-5; run 5 stood with the pelvis >= 0.895 m in 10)
LADDER_SIGMA = {"AC": (0.465, 0.1)}


#: AC's ladder below 0.465 m also charges a fall in progress (CAPTURE_LATE: the
#: extrapolated mass centre outside the feet from 2 s): AC_low_r4600's best after 130
#: generations survived to 3 s on both seats but was toppling as the simulation ended
#: (pelvis 0.943 m at 2.0 s, 0.805 m at 3.0 s), which no 3 s measure saw
LADDER_CAPTURE = {"AC": 0.465}
#: ... and searches the legs and trunk alone ([search] hold_arms: the crossed arms' 1380 of
#: 1814 parameters held): AC_low_r4600 searched whole stalled at 339.7 for 50 generations
#: (run 3); its legs and trunk alone went on from there (316.4 by generation 43)
LADDER_HOLD_ARMS = {"AC": 0.465}


def _ladder_measures(low, strategy: str, h: float) -> list:
    below, weight = LADDER_SURVIVAL.get(strategy, (0.0, None))
    measures = reweighed(low.measures, {"Survival": weight} if h < below else {})
    if h < LADDER_CAPTURE.get(strategy, 0.0):
        measures.append(dict(CAPTURE_LATE))
    return measures


#: {seat: start offsets}: after that step, a stage ``<step>_vas`` from its best with these
#: added to the start (``[search] shift``), the next step going on from it.  AC_low_r4600
#: (runs 1-4) stood 11 mm short with the rise's VAS at 0.87 while the knee flexors
#: co-contracted; the rise's constant VAS excitation + 0.2 stood within 10 generations with
#: the pelvis >= 0.895 m (run 5, curriculum/runs/README.md)
LADDER_SHIFT = {"AC": {0.46: {r"^P2\.VAS\.C0$": 0.2}}}
LADDER_SHIFT_OPTIMIZER = {"sigma": 0.08, "max_generations": 20}


def robust_ladder(low, strategy: str) -> list:
    seats, init = ROBUST_LADDERS[strategy]
    out, above = [], seats[0]
    for h in seats[1:]:
        name = f"{strategy}_low_r{round(h * 10000)}"
        held = h < LADDER_HOLD_ARMS.get(strategy, 0.0)
        out.append(low.with_changes(
            name=name, chair={"seat": "normal", "seat_heights": [h, above]},
            pose={"strategy": strategy, "seat": "normal"},
            controller={"init": init}, measures=_ladder_measures(low, strategy, h),
            search={"hold_arms": held}, optimizer=_ladder_optimizer(strategy, h)))
        init, above = f"../results/{name}/best.par", h
        offsets = LADDER_SHIFT.get(strategy, {}).get(h)
        if offsets:
            out.append(out[-1].with_changes(
                name=f"{name}_vas", controller={"init": init},
                search={"hold_arms": held, "shift": dict(offsets)},
                optimizer=dict(out[-1]["optimizer"], **LADDER_SHIFT_OPTIMIZER)))
            init = f"../results/{name}_vas/best.par"
    return out


#: the seat lowered under one running search ([seat_lowering], stsbio.scenario.seat_lowering)
#: from a ladder step that stood: strategy -> (that step's seat, its best).  AC's 0.4375 m
#: step fell in four runs (203 generations).  stages/<S>_low_lower.toml is the ladder's last
#: step on that one seat, lowered to the study's low seat, with the flight charged as
#: TP_low's ground2 stage did: AC_low_lower_run1 went down to 0.438 m by hopping off the
#: seat (17 ms off the ground, 2.8 BW on landing), where no ladder step had left the ground.
#: It goes down when 2 of 32 stand with the pelvis at least 0.80 m (run 1: 17 % of the
#: candidates did not fall but sank just below 0.85 m, and one standing candidate in 32 was
#: a chance), and finishes there with the study's 0.88 m.
SEAT_LOWERING = {"AC": (0.445, "../init/AC_low_r4450_best.par")}
SEAT_LOWERING_SETTINGS = {"to": 0.414, "step": 0.0005, "quorum": 0.05, "patience": 6,
                          "stand_height": 0.80, "finish_height": STAND_HEIGHT}


def seat_lowering(ladder_last, strategy: str):
    seat, init = SEAT_LOWERING[strategy]
    return ladder_last.with_changes(
        name=f"{strategy}_low_lower", chair={"seat_heights": None, "seat_height": seat},
        controller={"init": init}, seat_lowering=dict(SEAT_LOWERING_SETTINGS),
        optimizer={"max_generations": 2000},
        measures=list(ladder_last.measures) + [dict(FLIGHT, weight=20000.0)])


#: the seat lowered on with the feet drawn back ([pose] shank_back_deg), stage by stage:
#: strategy -> ((stage, start seat, start .par, shank_back_deg, sigma), ...), each stage
#: from the one before's lowest standing best on the seat it stood on.  AC_low_lower's best at
#: 0.4368 m slid its feet 6.5 cm back under the seat as it rose (heel 0.283 to 0.218 m from
#: 1.4 to 1.6 s) and then drifted backwards behind its heels; with the shanks turned back
#: 6 deg (4.5 cm) its lean, tuned to feet further forward, threw it forwards, so the first
#: stages start wider (sigma 0.3) on their seat before they lower it.  AC_low_feet (run 1)
#: stood from generation 65 and went 0.4368 -> 0.4187 m in 420 generations, the last 80 only 0.7 mm
#: (sigma down from 0.3 to 0.008; below, the rise jackknifed forwards: hip flexed 125 deg,
#: pelvis tilt -85 deg, while the knees straightened), so AC_low_feet2 drew the feet back
#: 3 deg more and started wide again: in 180 generations 6 single candidates stood, none
#: after generation 65, and the search settled where the rise falls (median fitness
#: 4820-4900 from generation 100); AC_low_feet was resumed instead (FEET_BACK_FINAL).
#: Resumed, AC_low_feet crept on to 0.41806 m by generation 585 (0.15 mm in its last 80,
#: sigma 0.008), so AC_low_feet3 restarts it there with the feet as they were and sigma
#: 0.1, between run 1's collapsed spread and the 0.3 that lost feet2's stand: it stood
#: again from generation 51 and went 0.41806 -> 0.41519 m by 333 (sigma 0.0035 by 349),
#: so AC_low_feet4 restarts it the same way from there: 2 of 32 stood at generation 58, and it
#: reached the study's 0.414 m at generation 88 (the pelvis 0.849 m at 1.5 s: no finish yet).
FEET_BACK = {"AC": (("feet", 0.4368, "../init/AC_low_lower_run4_best.par", 6.0, 0.3),
                    ("feet2", 0.41874, "../init/AC_low_feet_run1_best.par", 9.0, 0.3),
                    ("feet3", 0.41806, "../init/AC_low_feet_run1_gen565_best.par", 6.0, 0.1),
                    ("feet4", 0.41519, "../init/AC_low_feet3_run1_best.par", 6.0, 0.1),
                    ("feet5", 0.414, "../init/AC_low_feet4_run1_mean.par", 6.0, 0.1),
                    ("feet6", 0.414, "../init/AC_low_feet5_run1_mean.par", 6.0, 0.1))}
#: On 0.414 m AC_low_feet4 stood (27 of 32 by generation 209) but never finished: its
#: mean rose from the seat at 1.15 s and had the pelvis 0.848 m at 1.5 s, the 140 its
#: stands_through charged balanced against the 220 of capture_late.  An earlier P1 -> P2
#: transition alone falls backwards (0.05 s earlier: down by 2 s), so AC_low_feet5
#: restarts from feet4's mean (generation 212) with sigma 0.1 and stands_through charged
#: 10000 per m instead of 3000, to trade the late balance for the earlier rise.
#: It stood again from generation 46 (29 of 32 by 181) and its shortfall went 0.047 ->
#: 0.030 m by generation 170, with the seat left at 1.14 s all along (SeatOffTime 0.241)
#: and sigma 0.009: the rise got faster, not earlier.  Its mean moved 0.01 s earlier by
#: hand (P1.duration) falls backwards by 2.3 s; with the shanks 1 deg further back, forwards
#: by 2.8 s.  So AC_low_feet6 restarts from feet5's mean (generation 187) with sigma 0.1 and
#: SeatOffTime charged 1000 per s after 0.9 s instead of 100: to leave the seat earlier.
FEET_BACK_WEIGHTS = {("AC", "feet5"): {"stands_through": 10000.0},
                     ("AC", "feet6"): {"stands_through": 10000.0, "SeatOffTime": 1000.0}}
#: the stage whose finished best the final stage searches on the low seat
FEET_BACK_FINAL = {"AC": "feet6"}


def feet_back_lowerings(lowering, strategy: str) -> list:
    """FEET_BACK's stages: the seat-lowering stage from each start, the feet drawn back."""
    return [lowering.with_changes(
        name=f"{strategy}_low_{stage}", chair={"seat_height": seat}, controller={"init": init},
        pose={"shank_back_deg": shank}, optimizer={"sigma": sigma},
        measures=reweighed(lowering.measures, FEET_BACK_WEIGHTS.get((strategy, stage), {})))
        for stage, seat, init, shank, sigma in FEET_BACK[strategy]]


#: AC_low_feet6's finisher (generation 294) passed every report check but one: its trunk
#: ended 38 deg from upright (the report asks 30).  Searched on from it with sigma 0.02
#: (trunk_upright charged 20x, the finish charged), nearly every candidate fell (median
#: fitness 98000 for 14 generations, none better than the start).  By hand, the stand
#: state's thorax target 0.1 rad further back ends the trunk 20 deg forward, and with the
#: lumbar target 0.1 rad forward too 15 deg, the pelvis then at least 0.885 m (0.880
#: before): FEET_BACK_FINAL_SHIFT, declared in the final stage's [search].  The final
#: stage searches on from there with a sigma near the one feet6 ended with (0.0037),
#: trunk_upright charged 20x and the finish itself charged (0.88 m from 1.5 s, 0.1 per
#: mm short).
FEET_BACK_FINAL_SHIFT = {r"^P3\.thorax_extension\.P0$": 0.1,
                         r"^P3\.lumbar_extension\.P0$": -0.1}
FEET_BACK_FINAL_WEIGHTS = {"trunk_upright": 2.0}
FINISH = {"type": "PelvisHeight", "name": "finish", "min_height": STAND_HEIGHT,
          "start_time": STAND_FROM, "aggregate": "max", "weight": 100000.0}


def feet_back_final(feet_back):
    """The feet-back lowering's finisher on the study's low seat itself, its stand state's
    trunk targets shifted back, searched on with every measure of the lowering (the flight
    charged too), the trunk's uprightness and the finish charged more, no seat schedule."""
    measures = reweighed(feet_back.measures, FEET_BACK_FINAL_WEIGHTS) + [dict(FINISH)]
    return feet_back.with_changes(
        name=f"{feet_back.name}_final", chair={"seat": "low", "seat_height": None},
        seat_lowering=dict(SCENARIO_DEFAULTS["seat_lowering"]), measures=measures,
        controller={"init": f"../init/{feet_back.name}_run1_best.par"},
        search={"shift": dict(FEET_BACK_FINAL_SHIFT)},
        optimizer={"sigma": 0.005, "max_generations": 60})


def _ladder_optimizer(strategy: str, h: float) -> dict:
    below, sigma = LADDER_SIGMA.get(strategy, (0.0, None))
    out = dict(ROBUST_LADDER_OPTIMIZER, max_generations=LADDER_GENERATIONS.get(
        strategy, ROBUST_LADDER_OPTIMIZER["max_generations"]))
    return dict(out, sigma=sigma) if h < below else out


def robust_stage(sc, stage: str, heights):
    return sc.with_changes(name=f"{sc.name}_{stage}",
                           chair={"seat_height": None, "seat_heights": list(heights)},
                           controller={"init": f"../init/{sc.name}_{stage}.par"},
                           optimizer={"max_generations": 3000})


def state_stage(sc, stage: str, weights: dict):
    measures = reweighed(sc.measures, weights)
    return sc.with_changes(name=f"{sc.name}_{stage}", measures=measures, controller={
        "use_init_std": True, "init": f"../init/{sc.name}_{stage}.par"})


#: the low seat in steps (m, seat top; normal 0.514, low 0.414): TP_normal's solution fell
#: from a seat only 2.4 cm lower (0.49 m: fitness 551 against 94; 0.465 m: 1199), and three
#: TP_low runs warm-started straight from it (189 + 219 generations) rose too late and fell
#: backwards.  Stage scenarios stages/<S>_low_<mm>.toml are the low-seat scenario on a chair
#: of that height (the normal seated pose lowered onto it), each warm-started from the one
#: before (the first from <S>_normal's solution); studies/sts3d/run_low_seat.sh runs them
#: and then <S>_low from the last one's best.
LOW_SEAT_STEPS = (0.490, 0.465, 0.440)
#: each step's run (what run_low_seat.sh and ``stsbio study --optimize`` use)
LOW_SEAT_STEP_OPTIMIZER = {"popsize": 32, "sigma": 0.3, "max_generations": 25}


def low_seat_steps(low, strategy: str) -> list:
    out, init = [], f"../results/{strategy}_normal/best.par"
    for h in LOW_SEAT_STEPS:
        name = f"{strategy}_low_{round(h * 1000)}"
        out.append(low.with_changes(
            name=name, chair={"seat": "normal", "seat_height": h},
            pose={"strategy": strategy, "seat": "normal"},
            controller={"init": init}, optimizer=LOW_SEAT_STEP_OPTIMIZER))
        init = f"../results/{name}/best.par"
    return out


def main() -> None:
    base = load_scenario(HERE / "base.toml")
    head = ("# {}: written by tools/make_sts3d_scenarios.py from base.toml; "
            "edit those, not this file.\n")

    def write(sc, folder):
        out = folder / f"{sc.name}.toml"
        out.parent.mkdir(exist_ok=True)
        out.write_text(head.format(sc.name) + sc.to_toml())
        print(out)
        for stage, weights in STATE_STAGES.get(sc.name, {}).items():
            write(state_stage(sc, stage, weights), HERE / "stages")
        for stage, heights in ROBUST_STAGES.get(sc.name, {}).items():
            write(robust_stage(sc, stage, heights), HERE / "stages")
        for stage, (states, duration, added, weights) in HOLD_STAGES.get(sc.name, {}).items():
            write(hold_stage(sc, stage, duration, added, weights, states), HERE / "stages")
        for stage, start in TIMING_STAGES.get(sc.name, {}).items():
            write(timing_stage(sc, stage, start), HERE / "stages")
    for s in STRATEGIES:
        for c in CONDITIONS:
            sc = scenario(base, s, c)
            write(sc, HERE)
            if (s, c) in ARM_SEARCH:
                write(arm_search(sc), HERE / "stages")
            for stage, args in REWEIGHED_STAGES.get(sc.name, {}).items():
                write(reweighed_stage(sc, stage, *args), HERE / "stages")
            for key in (k for k in TRANSFER_STAGES if k[:2] == (s, c)):
                write(transfer_stage(sc, key), HERE / "stages")
                for stage, args in REFINED_TRANSFERS.get(key, {}).items():
                    write(refined_transfer(sc, key, stage, *args), HERE / "stages")
            if c == "low":
                for st in low_seat_steps(sc, s):
                    write(st, HERE / "stages")
                if s in ROBUST_LADDERS:
                    for st in robust_ladder(sc, s):
                        write(st, HERE / "stages")
                    if s in SEAT_LOWERING:
                        lowering = seat_lowering(st, s)
                        write(lowering, HERE / "stages")
                        if s in FEET_BACK:      # derived from the lowering stage
                            feet = feet_back_lowerings(lowering, s)
                            for stage in feet:
                                write(stage, HERE / "stages")
                            final = f"{s}_low_{FEET_BACK_FINAL[s]}"
                            write(feet_back_final(next(x for x in feet if x.name == final)),
                                  HERE / "stages")


if __name__ == "__main__":
    main()
