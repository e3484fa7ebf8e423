#!/bin/sh
# The Monte-Carlo table of docs/experiments.md ("Monte-Carlo"): each of the six randomised
# sixteen-vehicle cases (Controllers 1, 3 and 5 with real thrust limits, with and without
# the safety filter) over seeds 1–200, each seed drawing the starts and the formation,
# each sweep printing the runs collision-free, crash-free, converged and ok and the worst
# closest approach.
#
#   sh sweeps/monte-carlo.sh                 # from the repository's root
#   SWARM=target/release/swarm JOBS=1 sh sweeps/monte-carlo.sh
#
# SWARM is the swarm command (default: `swarm` on the PATH, `cargo install --path
# supervisor`); JOBS the runs at once (default 2); OUT the output directory (default
# out/sweep/monte-carlo); SEEDS the seeds (default 1-200). Every run is deterministic:
# the same command gives the same results.csv.
set -eu

SWARM=${SWARM:-swarm}
JOBS=${JOBS:-2}
OUT=${OUT:-out/sweep/monte-carlo}
SEEDS=${SEEDS:-1-200}
CASES="mc-c1-16 mc-c1-16-safe mc-c3-16 mc-c3-16-safe mc-c5-16 mc-c5-16-safe"
mkdir -p "$OUT"

# Each sweep ends with its shares (count, share and 95 % Wilson interval of the runs
# collision-free, crash-free, converged and ok) and the worst closest approach, which
# sweep.json holds as `totals`; kept in OUT/CASE.txt.
for case in $CASES; do
    "$SWARM" sweep "scenarios/$case.toml" --seeds "$SEEDS" --jobs "$JOBS" --out "$OUT/$case" \
        >"$OUT/$case.txt"
    cat "$OUT/$case.txt"
done
