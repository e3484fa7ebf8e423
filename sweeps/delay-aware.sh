#!/bin/sh
# The delay-aware safety filter's grid (docs/safety.md): neighbour states at latency
# {0, 30, 60, 90} ms × jitter {0, 30 ms} × loss {0, 0.3}, over random starts (seeds), for
# mc-c1-16-delay (the delay-aware barrier) and its plain twin (the same file without
# `[safety_filter.delay_aware]`: today's barrier on the same links, the negative
# control), and for the antipodal swap of c1-crossing-16-safe with and without it.
#
#   sh sweeps/delay-aware.sh                   # from the repository's root
#   SEEDS=1-200 SWARM=target/release/swarm JOBS=2 sh sweeps/delay-aware.sh
#
# SWARM is the swarm command (default: `swarm` on the PATH); JOBS the runs at once
# (default 2); SEEDS the random starts (default 1-25; 1-200 is about 2.5 CPU hours);
# OUT the output directory (default out/sweep/delay-aware). Deterministic: the same
# command gives the same results.csv.
set -eu

SWARM=${SWARM:-swarm}
JOBS=${JOBS:-2}
SEEDS=${SEEDS:-1-25}
OUT=${OUT:-out/sweep/delay-aware}
mkdir -p "$OUT"

# The twins: the delay-aware table removed (plain), or added with the same links (swap).
sed '/^\[safety_filter.delay_aware\]/,/^max_age_s/d' scenarios/mc-c1-16-delay.toml \
    | sed 's/^name = .*/name = "mc-c1-16-delay-plain"/' > "$OUT/mc-c1-16-delay-plain.toml"
links='
[comm]
neighbour_timeout_s = 0.2
[comm.neighbour_state]
latency_s = 0.09
'
{ cat scenarios/c1-crossing-16-safe.toml; printf '%s' "$links"; } \
    | sed 's/^name = .*/name = "c1-crossing-16-plain"/' > "$OUT/c1-crossing-16-plain.toml"
{ cat scenarios/c1-crossing-16-safe.toml; printf '%s' "$links"; \
    printf '\n[safety_filter.delay_aware]\nmax_age_s = 0.2\n'; } \
    | sed 's/^name = .*/name = "c1-crossing-16-delay"/' > "$OUT/c1-crossing-16-delay.toml"

grid() {
    scenario=$1 seeds=$2
    name=$(basename "$scenario" .toml)
    "$SWARM" sweep "$scenario" --links neighbour_state --latency 0,30ms,60ms,90ms \
        --jitter 0,30ms --loss 0,0.3 --seeds "$seeds" --jobs "$JOBS" --out "$OUT/$name"
}

grid scenarios/mc-c1-16-delay.toml "$SEEDS"
grid "$OUT/mc-c1-16-delay-plain.toml" "$SEEDS"
grid "$OUT/c1-crossing-16-delay.toml" 1
grid "$OUT/c1-crossing-16-plain.toml" 1
