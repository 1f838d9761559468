#!/bin/sh
# The standing-balance stage, second round (AC_stand_quiet.toml).  Resumable.
exec python -m stsbio optimize studies/sts3d/curriculum/AC_stand_quiet.toml \
    --out studies/sts3d/results/AC_stand_quiet --seeds 1 --workers 2 --popsize 16 --sigma 0.2 --resume "$@"
