#!/bin/sh
# The seat-robust ladder below 0.465 m for one strategy (tools/make_sts3d_scenarios.py
# ROBUST_LADDER): stages/<S>_low_r4500, _r4425, _r4350, each scored on the seat above and its
# own (`[chair] seat_heights`), each warm-started from the one before (the first from
# results/<S>_low_465_robust2/best.par), with the stage scenarios' [optimizer] settings
# (population 32, sigma 0.3, 20 generations; GENS overrides the generations); then
# tools/run_seat_ladder.py from 0.43125 m down to 0.414 m (each step's stand state first,
# each run until it stands).  Resumable:
#     sh studies/sts3d/run_low_seat_robust.sh TP [GENS] [more stsbio optimize options]
# Run from the repository root; results in studies/sts3d/results/<S>_low_r<0.1 mm>[_stand].
set -e
s=$1 gens=
shift
if [ $# -gt 0 ]; then gens="--max-generations $1"; shift; fi
d=studies/sts3d
for h in 4500 4425 4350; do
    python -m stsbio optimize "$d/stages/${s}_low_r${h}.toml" --out "$d/results/${s}_low_r${h}" \
        --seeds 1 --resume $gens "$@"
done
python tools/run_seat_ladder.py "$s" --from 4312 --init "$d/results/${s}_low_r4350/best.par"
