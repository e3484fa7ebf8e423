#!/bin/sh
# The delay margins of the shipped controllers by bisection (`swarm margin`,
# docs/experiments.md): for each scenario of docs/communication.md's table, the command
# (and beacon) links and the perceived states, at loss 0, 0.1 and 0.3, seeds 1–3; writes
# OUT/<scenario>/<links>-loss-<p>/margin.json and the table OUT/margins.md.
#
#   sh sweeps/margins.sh                       # from the repository's root
#   SWARM=target/release/swarm JOBS=2 sh sweeps/margins.sh
#
# SWARM is the swarm command (default: `swarm` on the PATH); JOBS the runs at once
# (default 2); OUT the output directory (default out/margin/shipped). Deterministic: the
# same command gives the same table.
set -eu

SWARM=${SWARM:-swarm}
JOBS=${JOBS:-2}
OUT=${OUT:-out/margin/shipped}
mkdir -p "$OUT"
TABLE="$OUT/margins.md"

# row SCENARIO LABEL LINKS RANGE: one table row, a search per loss level.
row() {
    scenario=$1 label=$2 links=$3 range=$4
    line="| $scenario | $label |"
    for loss in 0 0.1 0.3; do
        dir="$OUT/$scenario/$(echo "$links" | tr , +)-loss-$loss"
        found=$("$SWARM" margin "scenarios/$scenario.toml" --links "$links" --loss "$loss" \
            --range "$range" --seeds 1-3 --jobs "$JOBS" --out "$dir" | sed -n 1p)
        runs=$(grep -o '"runs": [0-9]*$' "$dir/margin.json" | tail -n 1 | grep -o '[0-9]*$')
        # The first line ends "(3 seeds, resolution 2 ms): <margin>".
        [ "$runs" = 1 ] && word=run || word=runs
        line="$line ${found#*): } ($runs $word) |"
    done
    echo "$line" >> "$TABLE"
    echo "$line"
}

STATES=own_state,neighbour_state
{
    echo "| scenario | links | loss 0 | loss 0.1 | loss 0.3 |"
    echo "|---|---|---|---|---|"
} > "$TABLE"
row c1-goal command command 0,200ms
# Neighbour states older than the 0.1 s timeout are dropped: the search stops below it.
row c1-goal "own + neighbour state" "$STATES" 0,90ms
row c1-goal-setpoints command command 0,200ms
row c2-sine command command 0,50ms
row c2-sine "own + neighbour state" "$STATES" 0,50ms
row c3-sine command command 0,50ms
row c3-sine "own + neighbour state" "$STATES" 0,50ms
row c4-one-leader "command, beacon" command,beacon 0,50ms
row c4-one-leader "own + neighbour state" "$STATES" 0,50ms
row c5-goal "command, beacon" command,beacon 0,50ms
row c5-goal "own + neighbour state" "$STATES" 0,50ms
echo "wrote $TABLE"
