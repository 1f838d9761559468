#!/bin/sh
# The 3-D study's first optimization: arms crossed, normal seat, warm-started from the planar
# study's solution (init/MCFB1_from_planar.par, see base.toml).  With the default population
# of 10, CMA-ES's step size collapsed within 300 generations on falling candidates, so this
# run uses 24.  Resumable: rerun the same command to continue.
exec python -m stsbio optimize studies/sts3d/AC_normal.toml \
    --out studies/sts3d/results/AC_normal --seeds 1 --workers 2 --popsize 24 --resume "$@"
