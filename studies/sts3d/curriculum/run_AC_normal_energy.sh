#!/bin/sh
# Stage 8 of the AC curriculum (AC_normal_energy.toml).  Resumable.
exec python -m stsbio optimize studies/sts3d/curriculum/AC_normal_energy.toml \
    --out studies/sts3d/results/AC_normal_energy --seeds 1 --workers 2 --popsize 16 --sigma 0.1 --resume "$@"
