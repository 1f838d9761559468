#!/bin/sh
# The standing-balance stage (AC_stand.toml).  Resumable: rerun the same command to continue.
exec python -m stsbio optimize studies/sts3d/curriculum/AC_stand.toml \
    --out studies/sts3d/results/AC_stand --seeds 1 --workers 2 --popsize 16 --resume "$@"
