#!/bin/sh
# Submits a swarm sweep to Slurm as a job array of TASKS shards and, after them, the
# merge; prints the merge job's id. From the repository's root:
#
#   TASKS=10 sh sweeps/slurm/submit.sh scenarios/c1-goal.toml \
#       --latency 0,5ms,10ms,20ms --loss 0,0.1,0.3 --seeds 1-10
#
# The merged directory is results/<array job id>/merged (RESULTS sets the shards'
# directory instead). SWARM is the swarm command every task runs (default `swarm`);
# TASKS the shards (default 4). Extra sbatch options (a partition, an account, a time
# limit) go in SBATCH_OPTIONS, e.g. SBATCH_OPTIONS="--partition=short --time=1:00:00".
set -eu

here=$(dirname "$0")
TASKS=${TASKS:-4}
export SWARM=${SWARM:-swarm}
# shellcheck disable=SC2086 # SBATCH_OPTIONS is a list of options
array=$(sbatch --parsable ${SBATCH_OPTIONS:-} --array="0-$((TASKS - 1))" \
    --export=ALL${RESULTS:+,RESULTS=$RESULTS} "$here/sweep.sbatch" "$@")
array=${array%%;*}
results=${RESULTS:-results/$array}
# shellcheck disable=SC2086
sbatch --parsable ${SBATCH_OPTIONS:-} --dependency="afterok:$array" \
    --export="ALL,RESULTS=$results" "$here/merge.sbatch"
