#!/bin/sh
# The planar study's optimization (issue 5), stage 2: dt 0.5 ms, warm-started from stage 1's
# best (results/H1120_normal_stage1, 1 ms).  Resumable: rerun the same command to continue.
exec python -m stsbio optimize studies/planar/H1120_normal.toml \
    --out studies/planar/results/H1120_normal --seeds 1 --workers 2 \
    --init studies/planar/results/H1120_normal_stage1/best.par --sigma 0.5 --resume "$@"
