#!/usr/bin/env bash
# Merges the shards of a hopsim run once they are all done: `hopsim merge DIR`, DIR being the
# run's output folder (DIR/NAME/ of the shards' --out DIR). Queued by submit.sh with
# --dependency=afterok on the array, so it starts only when every shard has succeeded.
#SBATCH --job-name=hopsim-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=hopsim-merge-%j.out
set -euo pipefail
hopsim=${HOPSIM:-hopsim}
exec "$hopsim" merge "$1"
