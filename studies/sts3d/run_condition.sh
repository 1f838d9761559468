#!/bin/sh
# A low-seat or knee-unloading optimization of one strategy, warm-started from its
# normal-seat solution (the scenario's init: results/<S>_normal/best.par), resumable:
#     sh studies/sts3d/run_condition.sh TP unloaded [more stsbio optimize options]
# Run from the repository root; results in studies/sts3d/results/<S>_<condition>.
set -e
s=$1 c=$2
shift 2
exec python -m stsbio optimize "studies/sts3d/${s}_${c}.toml" --out "studies/sts3d/results/${s}_${c}" \
    --seeds 1 --resume --popsize 32 --sigma 0.1 "$@"
