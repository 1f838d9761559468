#!/bin/sh
# The normal-seat optimization of one arm strategy (AS, AP or TP; AC has run_AC_normal.sh),
# from the scenario's initial guess (the AC rise, tools/make_sts3d_scenarios.py), resumable:
#     sh studies/sts3d/run_normal.sh AS [more stsbio optimize options]
# Run from the repository root; results in studies/sts3d/results/<S>_normal.
# AS: stage 1 (curriculum/runs/AS_normal_stage1; stopped at generation 45) stood but hardly
# swung the arms; stage 2 (curriculum/runs/AS_normal_stage2; stopped at generation 113) added
# the arm-swing ranges (tools/make_sts3d_scenarios.py AS_SWING):
#     sh studies/sts3d/run_normal.sh AS --init studies/sts3d/init/AS_normal_stage1_best.par
# and pushed off the thighs at seat-off (0.29 BW per arm); stage 3 (stopped at generation 58)
# added NO_PUSH:
#     sh studies/sts3d/run_normal.sh AS --init studies/sts3d/init/AS_normal_stage2_best.par
# stage 4 (curriculum/runs/AS_normal_stage4; stopped at generation 214) added the
# humerus-rotation ranges (AS_SWING):
#     sh studies/sts3d/run_normal.sh AS --init studies/sts3d/init/AS_normal_stage3_best.par
# stage 5 weighs the rotation ranges and arms_on_legs more (AS_ROT_WEIGHT, AS_NO_PUSH_WEIGHT):
#     sh studies/sts3d/run_normal.sh AS --init studies/sts3d/init/AS_normal_stage4_best.par \
#         --workers 1 --sigma 0.08
# AP: stage 1 from TP_normal's solution (AP_normal.toml's init), hands held on the armrests
# (AP_ON_ARMRESTS), fall test from 2.0 s:
#     sh studies/sts3d/run_normal.sh AP --workers 1 --sigma 0.1
# TP: from AS stage 2's best, TP_normal.toml's init (it stands until 2.5 s on TP, the AC rise
# of stage 22 until 2.1 s); the run was started with the same init given explicitly:
#     sh studies/sts3d/run_normal.sh TP --init studies/sts3d/init/AS_normal_stage2_best.par
set -e
s=$1
shift
exec python -m stsbio optimize "studies/sts3d/${s}_normal.toml" --out "studies/sts3d/results/${s}_normal" \
    --seeds 1 --workers 2 --resume --popsize 32 --sigma 0.15 "$@"
