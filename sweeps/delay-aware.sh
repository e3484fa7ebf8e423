#!/bin/sh
# The delay-aware safety filter's grid (docs/scenarios.md, "Safety that survives the
# links"): neighbour states at latency {0, 30, 60, 90} ms × jitter {0, 30 ms} ×
# loss {0, 0.3}, over random starts (seeds), for
#   - the crossing: mc-c1-16-delay, sixteen vehicles from random starts to random goals;
#   - the swap: mc-swap-16-delay, sixteen vehicles across an 8 m circle from seeded
#     starts and goals, and its eight- (8 m circle) and 24-vehicle (12 m circle) sizes;
# each with the delay-aware barrier and, as the negative control, its plain twin (the
# same file without `[safety_filter.delay_aware]`: today's barrier on the same links).
#
#   sh sweeps/delay-aware.sh                   # from the repository's root
#   SEEDS=1-200 CONTROL_SEEDS=1-20 SWARM=target/release/swarm JOBS=2 sh sweeps/delay-aware.sh
#
# SWARM is the swarm command (default: `swarm` on the PATH); JOBS the runs at once
# (default 2); SEEDS the random starts of the delay-aware grids (default 1-25),
# CONTROL_SEEDS those of the plain twins (default 1-5); SIZES the swap's sizes (default
# "8 16 24"); OUT the output directory (default out/sweep/delay-aware). Deterministic:
# the same command gives the same results.csv files.
set -eu

SWARM=${SWARM:-swarm}
JOBS=${JOBS:-2}
SEEDS=${SEEDS:-1-25}
CONTROL_SEEDS=${CONTROL_SEEDS:-1-5}
SIZES=${SIZES:-8 16 24}
OUT=${OUT:-out/sweep/delay-aware}
mkdir -p "$OUT"

# $1 without its delay-aware table, named $2.
plain() {
    sed '/^\[safety_filter.delay_aware\]/,/^max_age_s/d' "$1" | sed "s/^name = .*/name = \"$2\"/"
}

# The swap of $1 vehicles on a circle of $2 m, named $3.
swap() {
    sed -e "s/^count = 16/count = $1/" -e "s/^radius_m = 8.0/radius_m = $2/" \
        -e "s/semi_x_m = -8.0, semi_y_m = -8.0/semi_x_m = -$2, semi_y_m = -$2/" \
        -e "s/^name = .*/name = \"$3\"/" scenarios/mc-swap-16-delay.toml
}

grid() {
    scenario=$1 seeds=$2
    name=$(basename "$scenario" .toml)
    "$SWARM" sweep "$scenario" --links neighbour_state --latency 0,30ms,60ms,90ms \
        --jitter 0,30ms --loss 0,0.3 --seeds "$seeds" --jobs "$JOBS" --out "$OUT/$name"
}

plain scenarios/mc-c1-16-delay.toml mc-c1-16-plain > "$OUT/mc-c1-16-plain.toml"
grid scenarios/mc-c1-16-delay.toml "$SEEDS"
grid "$OUT/mc-c1-16-plain.toml" "$CONTROL_SEEDS"
for n in $SIZES; do
    # Neighbours on the circle stay 2.5 m apart with both 0.3 m displacements.
    case $n in
        24) radius=12.0 ;;
        *) radius=8.0 ;;
    esac
    swap "$n" "$radius" "mc-swap-$n-delay" > "$OUT/mc-swap-$n-delay.toml"
    plain "$OUT/mc-swap-$n-delay.toml" "mc-swap-$n-plain" > "$OUT/mc-swap-$n-plain.toml"
    grid "$OUT/mc-swap-$n-delay.toml" "$SEEDS"
    grid "$OUT/mc-swap-$n-plain.toml" "$CONTROL_SEEDS"
done
