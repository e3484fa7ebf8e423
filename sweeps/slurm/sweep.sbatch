#!/bin/sh
# One shard of a swarm sweep per task of a Slurm job array. Copy it, or submit it as it is:
#
#   sbatch --array=0-9 sweeps/slurm/sweep.sbatch scenarios/c1-goal.toml \
#       --latency 0,5ms,10ms,20ms --loss 0,0.1,0.3 --seeds 1-10
#
# Task I of N runs `swarm sweep ARGS... --shard I/N --out $RESULTS/shard-I --resume`:
# the grid's points whose index modulo N is I. With --resume a task that Slurm requeues
# (preemption, a node failure, `scontrol requeue`) keeps the runs it had finished, and a
# task run twice does nothing twice. Merge the shards once every task has finished
# (sweeps/slurm/merge.sbatch, or sweeps/slurm/submit.sh, which submits both).
#
# SWARM is the swarm command (default `swarm` on the PATH); RESULTS the directory of the
# shards (default `results/<job id>`, relative to the submission directory).
#SBATCH --job-name=swarm-sweep
#SBATCH --cpus-per-task=2
#SBATCH --output=slurm-%A_%a.out
set -eu

: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=0-N}"
SWARM=${SWARM:-swarm}
RESULTS=${RESULTS:-results/${SLURM_ARRAY_JOB_ID}}
mkdir -p "$RESULTS"
exec "$SWARM" sweep "$@" \
    --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --out "$RESULTS/shard-$SLURM_ARRAY_TASK_ID" \
    --resume
