#!/bin/bash
#SBATCH --job-name=quadctl-sweep
#SBATCH --cpus-per-task=8
#SBATCH --time=02:00:00
#SBATCH --output=logs/sweep-%A-%a.out
# One shard of a quadctl sweep per array task: array task i flies shard i/SHARDS.
#   all shards:       sbatch --array=1-16 --export=ALL,SHARDS=16 sweep.sbatch  (or submit.sh)
#   shard 7, again:   sbatch --array=7 --export=ALL,SHARDS=16 sweep.sbatch
# The shard count comes from SHARDS, never from the array's bounds, so a rerun of one task
# flies that task's shard of the whole sweep.
set -euo pipefail

: "${SHARDS:?set SHARDS to the number of shards: sbatch --export=ALL,SHARDS=16 ...}"
i=${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-$SHARDS}
if ! [[ $SHARDS =~ ^[1-9][0-9]*$ && $i -ge 1 && $i -le $SHARDS ]]; then
  echo "error: array task $i is not a shard of SHARDS=$SHARDS: use --array=1-$SHARDS" >&2
  exit 2
fi

QUADCTL=${QUADCTL:-quadctl}
# A directory every node sees (NFS, Lustre, GPFS); spec.toml and scenario.toml live there too.
SHARED=${SHARED:-/shared/quadctl/run-001}
SEEDS=${SEEDS:-1..1001}
MASSES=${MASSES:-0..4}
MASS_STEPS=${MASS_STEPS:-5}

# The sweep spreads its runs over a rayon pool: size it to the allocation, not the node.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

srun "$QUADCTL" sweep \
  --seeds "$SEEDS" --mass-variation "$MASSES" --mass-steps "$MASS_STEPS" \
  --spec "$SHARED/spec.toml" --scenario "$SHARED/scenario.toml" \
  --out "$SHARED/shards" --shard "$i/$SHARDS"
