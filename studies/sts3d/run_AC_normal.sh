#!/bin/sh
# The 3-D study's arms-crossed, normal-seat optimization, in two stages.
# Stage 1: from init/AC_from_late.par (the best of the late-start stage
#   curriculum/AC_normal_late.toml, its P1 duration moved from 2.0 s to 1.2 s so the rise
#   falls inside the thesis's 1.5 s window), population 16.  At generation 67 one candidate
#   stood for the whole 3 s (fitness 31.6); the population then drifted to staying seated,
#   so stage 1 was stopped at generation 124 and its standing candidate
#   (init/AC_normal_stage1_best.par) starts stage 2.
# Stage 2: from that candidate with sigma 0.3.  Resumable: rerun the same command to continue.
set -e
if [ "$1" = "--stage1" ]; then
    shift
    exec python -m stsbio optimize studies/sts3d/AC_normal.toml \
        --init studies/sts3d/init/AC_from_late.par --out studies/sts3d/results/AC_normal_stage1 \
        --seeds 1 --workers 2 --popsize 16 --max-generations 124 --resume "$@"
fi
exec python -m stsbio optimize studies/sts3d/AC_normal.toml \
    --init studies/sts3d/init/AC_normal_stage1_best.par --out studies/sts3d/results/AC_normal \
    --seeds 1 --workers 2 --popsize 16 --sigma 0.3 --resume "$@"
