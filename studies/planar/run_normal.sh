#!/bin/sh
# The planar study's optimization (issue 5), resumable: rerun the same command to continue.
exec python -m stsbio optimize studies/planar/H1120_normal.toml \
    --out studies/planar/results/H1120_normal --seeds 1 --workers 2 --resume "$@"
