#!/bin/sh
# The planar study's optimization (issue 5), stage 3: dt 0.5 ms, pelvis height aimed at 0.90 m,
# warm-started from stage 2's best (results/H1120_normal_stage2; stage 1 before it).
# Resumable: rerun the same command to continue.
exec python -m stsbio optimize studies/planar/H1120_normal.toml \
    --out studies/planar/results/H1120_normal --seeds 1 --workers 2 \
    --init studies/planar/results/H1120_normal_stage2/best.par --sigma 0.3 --resume "$@"
