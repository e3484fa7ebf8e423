#!/bin/sh
# The delay margins of the shipped controllers (docs/communication.md, "What the shipped controllers
# tolerate"): six sweeps over the command and beacon links, five over the perception
# links (own_state, neighbour_state), then the margins per loss level and the heat maps
# docs/communication.md shows, copied to docs/figures/.
#
#   sh sweeps/delay-margins.sh                 # from the repository's root
#   SWARM=target/release/swarm JOBS=2 sh sweeps/delay-margins.sh
#
# SWARM is the swarm command (default: `swarm` on the PATH, `cargo install --path
# supervisor`); JOBS the runs at once (default 2); OUT the output directory (default
# out/sweep/delay-margins). Every run is deterministic: the same command gives the same
# results.csv.
set -eu

SWARM=${SWARM:-swarm}
JOBS=${JOBS:-2}
OUT=${OUT:-out/sweep/delay-margins}
LOSS=0,0.1,0.3
SEEDS=1-3

# sweep DIR SCENARIO LATENCIES [swarm sweep options...]
sweep() {
    dir=$1 scenario=$2 latency=$3
    shift 3
    "$SWARM" sweep "scenarios/$scenario.toml" --latency "$latency" --loss "$LOSS" \
        --seeds "$SEEDS" --jobs "$JOBS" --out "$OUT/$dir/$scenario" "$@"
}

# Latencies, finer where a margin lies. A command is applied at the first 2 ms control
# tick at or after its arrival (a state perceived likewise), so 1 ms acts as 2 ms, 3 ms
# as 4 ms.
C1=0,1ms,2ms,5ms,10ms,20ms,50ms,100ms,150ms,200ms
C2=0,1ms,2ms,5ms,10ms,20ms,30ms,40ms,50ms
C3=$C2
C4=0,1ms,2ms,5ms,10ms,20ms,50ms
C5=0,1ms,2ms,3ms,5ms,7ms,10ms,20ms,50ms
# What a vehicle perceives: a neighbour older than 0.1 s (comm.neighbour_timeout_s) is
# no longer perceived, so c1-goal's perception sweep stops below it.
C1_PERCEPTION=0,1ms,2ms,5ms,10ms,20ms,50ms,70ms,90ms

# Commands and beacons (c1-goal, c2-sine, c3-sine have no beacons); c1-goal-setpoints is
# c1-goal's law sending thrust-attitude setpoints to the onboard loop (docs/setpoints.md).
sweep links c1-goal "$C1"
sweep links c1-goal-setpoints "$C1"
sweep links c2-sine "$C2"
sweep links c3-sine "$C3"
sweep links c4-one-leader "$C4"
sweep links c5-goal "$C5"

# Own and neighbours' states, the other channels perfect.
PERCEPTION="--links own_state,neighbour_state"
sweep perception c1-goal "$C1_PERCEPTION" $PERCEPTION
sweep perception c2-sine "$C2" $PERCEPTION
sweep perception c3-sine "$C3" $PERCEPTION
sweep perception c4-one-leader "$C4" $PERCEPTION
sweep perception c5-goal "$C5" $PERCEPTION

# The margin at each loss level: the largest latency up to which every run (every seed)
# is ok — no collision, nothing crashed, final error within expect.final_position_error_m
# (results.csv's `ok`) — then the first latency where a run is not, and any larger one
# where every run is ok again. "none": the smallest latency fails already.
margins() {
    awk -F, 'NR > 1 {
        key = $3; lat = $1 * 1000
        if (!(key in seen)) { seen[key] = 1; order[++n] = key }
        if (!((key, lat) in bad)) bad[key, lat] = 0
        if ($10 != "true") bad[key, lat] = 1
        if (!(lat in known)) { known[lat] = 1; sorted[++m] = lat }
    }
    END {
        for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++)
            if (sorted[j] < sorted[i]) { t = sorted[i]; sorted[i] = sorted[j]; sorted[j] = t }
        for (k = 1; k <= n; k++) {
            key = order[k]; margin = "none"; fails = ""; again = ""
            for (i = 1; i <= m; i++) {
                l = sorted[i]
                if (fails == "" && !bad[key, l]) margin = l " ms"
                else if (fails == "") fails = l " ms"
                else if (!bad[key, l]) again = again " " l
            }
            line = sprintf("  loss %-4s %-7s", key ":", margin)
            if (fails != "") line = line " (fails at " fails
            if (again != "") line = line "; ok again at" again " ms"
            if (fails != "") line = line ")"
            print line
        }
    }' "$1"
}
{
    for dir in links perception; do
        echo "$dir:"
        for scenario in c1-goal c1-goal-setpoints c2-sine c3-sine c4-one-leader c5-goal; do
            [ -f "$OUT/$dir/$scenario/results.csv" ] || continue
            echo "  $scenario"
            margins "$OUT/$dir/$scenario/results.csv"
        done
    done
} | tee "$OUT/margins.txt"

mkdir -p docs/figures
cp "$OUT/links/c5-goal/min_distance.png" docs/figures/c5-goal-min-distance.png
cp "$OUT/links/c4-one-leader/final_error.png" docs/figures/c4-one-leader-final-error.png
cp "$OUT/perception/c3-sine/final_error.png" docs/figures/c3-sine-perception-final-error.png
