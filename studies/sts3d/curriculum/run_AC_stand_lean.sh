#!/bin/sh
# The standing-balance stage, third round (AC_stand_lean.toml): energy on.  Resumable.
exec python -m stsbio optimize studies/sts3d/curriculum/AC_stand_lean.toml \
    --out studies/sts3d/results/AC_stand_lean --seeds 1 --workers 2 --popsize 16 --sigma 0.3 --resume "$@"
