#!/bin/sh
# The normal-seat optimization of one arm strategy (AS, AP or TP; AC has run_AC_normal.sh),
# from the scenario's initial guess (the AC rise, tools/make_sts3d_scenarios.py), resumable:
#     sh studies/sts3d/run_normal.sh AS [more stsbio optimize options]
# Run from the repository root; results in studies/sts3d/results/<S>_normal.
set -e
s=$1
shift
exec python -m stsbio optimize "studies/sts3d/${s}_normal.toml" --out "studies/sts3d/results/${s}_normal" \
    --seeds 1 --workers 2 --resume --popsize 32 --sigma 0.15 "$@"
