#!/bin/sh
# The standing-balance stage, fourth round (AC_stand_calm.toml).  Resumable.
exec python -m stsbio optimize studies/sts3d/curriculum/AC_stand_calm.toml \
    --out studies/sts3d/results/AC_stand_calm --seeds 1 --workers 2 --popsize 16 --sigma 0.1 --resume "$@"
