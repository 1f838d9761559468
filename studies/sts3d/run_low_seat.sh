#!/bin/sh
# The low seat in steps, for one strategy: stages/<S>_low_490, _465, _440 (each warm-started
# from the one before, the first from results/<S>_normal/best.par), with the stage
# scenarios' own [optimizer] settings (population 32, sigma 0.3, 25 generations; GENS
# overrides the generations), then <S>_low from the last stage's best; resumable (a
# finished stage ends at once):
#     sh studies/sts3d/run_low_seat.sh TP [GENS] [more stsbio optimize options]
# Run from the repository root; results in studies/sts3d/results/<S>_low_<mm> and <S>_low.
set -e
s=$1 gens=
shift
if [ $# -gt 0 ]; then gens="--max-generations $1"; shift; fi
d=studies/sts3d
for mm in 490 465 440; do
    python -m stsbio optimize "$d/stages/${s}_low_${mm}.toml" --out "$d/results/${s}_low_${mm}" \
        --seeds 1 --resume $gens "$@"
done
exec python -m stsbio optimize "$d/${s}_low.toml" --out "$d/results/${s}_low" \
    --init "$d/results/${s}_low_440/best.par" --seeds 1 --resume --popsize 32 --sigma 0.3 "$@"
