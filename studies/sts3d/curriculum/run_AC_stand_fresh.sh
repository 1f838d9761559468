#!/bin/sh
# The standing-balance stage, fifth round (AC_stand_fresh.toml).  Resumable.
exec python -m stsbio optimize studies/sts3d/curriculum/AC_stand_fresh.toml \
    --out studies/sts3d/results/AC_stand_fresh --seeds 1 --workers 2 --popsize 16 --sigma 0.5 --resume "$@"
