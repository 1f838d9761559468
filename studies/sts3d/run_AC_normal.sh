#!/bin/sh
# The 3-D study's arms-crossed, normal-seat optimization.  Warm start: init/AC_from_late.par,
# the best of the late-start first stage (curriculum/AC_normal_late.toml) with its P1
# duration moved from 2.0 s to 1.2 s so the rise falls inside the thesis's 1.5 s window.
# Population 16 (with 10 the step size collapsed on falling candidates).  Resumable: rerun
# the same command to continue.
exec python -m stsbio optimize studies/sts3d/AC_normal.toml --init studies/sts3d/init/AC_from_late.par \
    --out studies/sts3d/results/AC_normal --seeds 1 --workers 2 --popsize 16 --resume "$@"
