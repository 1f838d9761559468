#!/bin/sh
# The 3-D study's first optimization: arms crossed, normal seat, from the thesis 3.3 initial
# guess (init/MCFB1_init.par).  Resumable: rerun the same command to continue.
exec python -m stsbio optimize studies/sts3d/AC_normal.toml \
    --out studies/sts3d/results/AC_normal --seeds 1 --workers 2 --resume "$@"
