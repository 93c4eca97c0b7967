#!/usr/bin/env bash
# One shard of a hopsim sweep or stability run, as a task of a Slurm job array: runs
#   hopsim COMMAND SCENARIO [ARGS...] --shard slurm --quiet
# so that task I of an array of N (`sbatch --array=1-N`) computes the I-th of N slices of the
# cells and writes its part files and manifest into the run's output folder (DIR/NAME/).
# Use submit.sh, which also queues the merge; or by hand:
#   sbatch --array=1-16%4 deploy/slurm/shard.sbatch sweep run.toml --axis leg.K=10:40:301 \
#          --axis leg.alpha0_deg=60:80:201 --criterion steps --out results
# HOPSIM names the binary (default: hopsim on PATH). The environment is exported to the task.
#SBATCH --job-name=hopsim-shard
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=hopsim-shard-%A_%a.out
set -euo pipefail
hopsim=${HOPSIM:-hopsim}
# One rayon thread per allocated CPU.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "$hopsim" "$@" --shard slurm --quiet
