#!/bin/sh
# Joins the shards of a swarm sweep that sweeps/slurm/sweep.sbatch ran, once every task
# has finished:
#
#   sbatch --dependency=afterok:<array job id> --export=ALL,RESULTS=results/<array job id> \
#       sweeps/slurm/merge.sbatch
#
# writes $RESULTS/merged: results.csv (exactly the one the unsharded sweep writes),
# sweep.json and the heat maps. SWARM is the swarm command (default `swarm`).
#SBATCH --job-name=swarm-merge
#SBATCH --output=slurm-%j.out
set -eu

SWARM=${SWARM:-swarm}
: "${RESULTS:?the shards' directory, as sweep.sbatch wrote them}"
exec "$SWARM" sweep merge "$RESULTS"/shard-* --out "$RESULTS/merged"
