#!/bin/sh
# The 3-D study's arms-crossed, normal-seat optimization: a curriculum of stages, each
# warm-started from the one before (every stage's command is below; each is resumable:
# rerun the same command to continue).  Each stage ran under the scenario as it was then:
# curriculum/runs/<stage>/scenario.toml; AC_normal.toml's measures changed for stage 10.
#
# 1. curriculum/AC_normal_late.toml: the fall test and the height measure from 2.2 s
#    (results/AC_normal_late; not committed, its best is init/AC_from_late.par with the
#    P1 duration moved from 2.0 to 1.2 s so the rise falls inside the 1.5 s window).
# 2. AC_normal.toml with two states (P1 lean, P2 rise-and-stand), from init/AC_from_late.par,
#    population 16: one candidate of generation 67 stood for 3 s but only by luck (it hops on
#    its heels; parameter changes of 1e-4 make it fall) and the population drifted to staying
#    seated, so the stage was stopped at generation 135.  Its stander is
#    init/AC_normal_stage1_best.par.
# 3. curriculum/AC_stand.toml: stand for 3 s from upright, a one-state controller P3 started
#    from stage 2's P2 (init/AC_stand_init.par, tools/make_state_inits.py stand).
# 4. AC_normal.toml with three states (P1 lean, P2 rise, P3 stand) from
#    init/AC_three_state.par (tools/make_state_inits.py three: stage 2's P1/P2, stage 3's P3,
#    P2 lasting 0.45 s: the stander's rise from the P1->P2 switch to upright), sigma 0.5
#    (results/AC_normal_stage4a): 143 generations; its best (fitness 10.4) rose and stood but
#    leaned forward at the end, used 3549 J and moved the crossed arms 26 deg.  Stages 2-4
#    ran with the weights of commit f0e0ce3 (studies/sts3d/base.toml there).
# 5. AC_normal.toml after raising the energy (Wang2012 1e-4 -> 2e-3 per J), balance
#    (100 -> 300) and AC arm-range (0.01 -> 0.1) weights, from stage 4's best
#    (init/AC_normal_stage4a_best.par), sigma 0.25 (results/AC_normal_stage5): the
#    population's median fell; stopped at generation 112.
# 6. curriculum/AC_stand_quiet.toml (run_AC_stand_quiet.sh): the standing stage again, from
#    stage 3's best, with a penalty on GRF below 0.7 BW (hopping); 180 generations.
# 7. AC_normal.toml with three states from init/AC_three_state_quiet.par (stage 4's P1/P2
#    and P2 duration 0.33 s, stage 6's P3), sigma 0.2; stopped at generation 308 (sigma 0.035).
# 8. curriculum/AC_normal_energy.toml (run_AC_normal_energy.sh): the energy weight raised,
#    from stage 7's best (init/AC_normal_stage7_best.par); stopped at generation 108 (the
#    energy fell by 2 %, sigma 0.1 -> 0.02).
set -e
# stage OUT INIT ARGS...: AC_normal.toml from init/INIT into results/OUT, resumable
stage() {
    out=$1 init=$2
    shift 2
    exec python -m stsbio optimize studies/sts3d/AC_normal.toml --out "studies/sts3d/results/$out" \
        --init "studies/sts3d/init/$init" --seeds 1 --workers 2 --resume "$@"
}
case "$1" in
--stage2)  shift; stage AC_normal_stage1 AC_from_late.par --popsize 16 --max-generations 135 "$@" ;;
--stage3)  shift; exec sh studies/sts3d/curriculum/run_AC_stand.sh "$@" ;;
--stage4)  shift; stage AC_normal_stage4a AC_three_state.par --popsize 16 --sigma 0.5 --max-generations 143 "$@" ;;
--stage5)  shift; stage AC_normal_stage5 AC_normal_stage4a_best.par --popsize 16 --sigma 0.25 --max-generations 112 "$@" ;;
--stage6)  shift; exec sh studies/sts3d/curriculum/run_AC_stand_quiet.sh "$@" ;;
--stage7)  shift; stage AC_normal_stage7 AC_three_state_quiet.par --popsize 16 --sigma 0.2 "$@" ;;
--stage10) shift; stage AC_normal_stage10 AC_normal_stage7_best.par --popsize 16 --sigma 0.15 "$@" ;;
--stage11) shift; exec sh studies/sts3d/curriculum/run_AC_stand_calm.sh "$@" ;;
--stage12) shift; exec sh studies/sts3d/curriculum/run_AC_stand_fresh.sh "$@" ;;
--stage13) shift; stage AC_normal_stage13 AC_three_state_calm.par --popsize 16 --sigma 0.15 "$@" ;;
--stage14) shift; stage AC_normal_stage14 AC_normal_stage13_best.par --popsize 24 --sigma 0.3 "$@" ;;
--stage22) shift; stage AC_normal_stage22 AC_normal_stage21_best.par --popsize 32 --sigma 0.15 "$@" ;;  # measures: curriculum/runs/AC_normal_stage22/scenario.toml
--stage21) shift; stage AC_normal_stage21 AC_normal_stage19_best.par --popsize 32 --sigma 0.15 "$@" ;;  # measures: curriculum/runs/AC_normal_stage21/scenario.toml
--stage20) shift; stage AC_normal_stage20 AC_normal_stage19_best.par --popsize 32 --sigma 0.25 "$@" ;;  # measures: curriculum/runs/AC_normal_stage20/scenario.toml
--stage19) shift; stage AC_normal_stage19 AC_normal_stage18_best.par --popsize 32 --sigma 0.25 "$@" ;;  # measures: curriculum/runs/AC_normal_stage19/scenario.toml
--stage18) shift; stage AC_normal_stage18 AC_normal_stage17_best.par --popsize 32 --sigma 0.25 "$@" ;;  # measures: curriculum/runs/AC_normal_stage18/scenario.toml
--stage17) shift; stage AC_normal_stage17 AC_normal_stage16_best.par --popsize 24 --sigma 0.2 "$@" ;;  # measures: curriculum/runs/AC_normal_stage17/scenario.toml
--stage16) shift; stage AC_normal_stage16 AC_normal_stage15_best.par --popsize 24 --sigma 0.3 "$@" ;;  # measures: curriculum/runs/AC_normal_stage16/scenario.toml
--stage15) shift; stage AC_normal_stage15 AC_normal_stage14_best.par --popsize 24 --sigma 0.25 "$@" ;;  # measures: curriculum/runs/AC_normal_stage15/scenario.toml
esac
# 15. (--stage15; stopped at generation 302, sigma 0.0045; best at 275: curriculum/runs/AC_normal_stage15,
#     init/AC_normal_stage15_best.par): the scenario's measures as committed, restarted from stage 14's
#     best (it stood until 2.8 s when sigma had collapsed to 0.009), sigma 0.25, population
#     24.  Stage 13 started from init/AC_three_state_calm.par (stage 7's P1/P2, stage 12's
#     quiet P3; P2.duration 0.31 s):
#     python tools/make_state_inits.py three studies/sts3d/init/AC_normal_stage7_best.par \
#         studies/sts3d/init/AC_stand_fresh_best.par studies/sts3d/init/AC_three_state_calm.par --p2-duration 0.31
# 16. (--stage16; stopped at generation 173, sigma 0.06): base.toml gained trunk_upright on
#     the lumbar joint (-20..10 deg from 2 s), GRF_peak weight 30 -> 60, the AC arm ranges
#     weight 1 -> 2; from stage 15's best (generation 275) with sigma 0.3.
# 17. (--stage17; stopped at generation 187, sigma 0.022): trunk_upright on the trunk's
#     global lean (pelvis tilt + lumbar + thorax; stage 16 tilted the pelvis back instead),
#     weight 0.02, from stage 16's best, sigma 0.2.
# 18. (--stage18; stopped at generation 207, sigma 0.022): trunk_upright weight 0.02 -> 0.1,
#     from stage 17's best, sigma 0.25, population 32.
# 19. (--stage19; stopped at generation 145, sigma 0.039): GRF_peak weight 60 -> 200, from
#     stage 18's best, sigma 0.25, population 32.
# 20. (--stage20; stopped at generation 82, never beating its start): SeatOffTime (seat-off
#     by 0.9 s, weight 100), from stage 19's best, sigma 0.25, population 32.
# 21. (--stage21; stopped at generation 236, sigma 0.04): SeatOffTime kept, plus
#     arms_on_legs (AC's forearms must not lean on the thighs, weight 300 per BW averaged),
#     from stage 19's best, sigma 0.15, population 32.
# 22. (--stage22; stopped at generation 109, sigma 0.031): arms_on_legs on the peak (above
#     0.02 BW, weight 100 per BW), from stage 21's best, sigma 0.15, population 32.
# 23. the AC_normal run: the new AC arm pose (stsbio/pose_recipes.py: forearms crossed close
#     to the chest, clear of the thighs in the deep lean; the arm ranges follow it), from
#     stage 22's best, sigma 0.15, population 32.
stage AC_normal AC_normal_stage22_best.par --popsize 32 --sigma 0.15 "$@"
