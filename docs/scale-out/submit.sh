#!/bin/bash
# Submit a sharded sweep: sweep.sbatch as an array of SHARDS tasks, and merge.sbatch as a job
# that runs once every task exited 0 (afterok) and is cancelled as soon as one did not
# (--kill-on-invalid-dep), instead of staying pending. Prints the two job IDs.
#   SHARDS=16 SHARED=/shared/quadctl/run-001 ./submit.sh [sbatch options for both jobs]
# Run it from the directory that is to hold logs/.
set -euo pipefail

: "${SHARDS:?set SHARDS to the number of shards, e.g. SHARDS=16 ./submit.sh}"
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p logs
array=$(sbatch --parsable --array=1-"$SHARDS" --export=ALL,SHARDS="$SHARDS" "$@" \
  "$here/sweep.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
  --export=ALL,SHARDS="$SHARDS" "$@" "$here/merge.sbatch")
echo "sweep array $array, merge ${merge%%;*}"
