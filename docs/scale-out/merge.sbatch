#!/bin/bash
#SBATCH --job-name=quadctl-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=logs/merge-%j.out
# The shards of sweep.sbatch into SHARED/results/sweep.csv: submit it with
# --dependency=afterok:<array> (submit.sh does), the same SHARDS and the same SHARED.
set -euo pipefail

: "${SHARDS:?set SHARDS to the number of shards: sbatch --export=ALL,SHARDS=16 ...}"
QUADCTL=${QUADCTL:-quadctl}
SHARED=${SHARED:-/shared/quadctl/run-001}

# Globbing only sweep-*-of-SHARDS.csv keeps the shards of a sweep with another n out.
"$QUADCTL" merge --out "$SHARED/results" "$SHARED"/shards/sweep-*-of-"$SHARDS".csv
