#!/usr/bin/env bash
# Queues a sharded hopsim run on Slurm: a job array of SHARDS tasks (at most THROTTLE at once
# when given) that run deploy/slurm/shard.sbatch, then a merge job that waits for all of
# them (--dependency=afterok:ARRAY) and writes the unsharded files into MERGE_DIR.
#
#   deploy/slurm/submit.sh SHARDS[%THROTTLE] MERGE_DIR COMMAND SCENARIO [ARGS...]
#   deploy/slurm/submit.sh 64%16 results/seyfarth2002 stability scenarios/seyfarth2002.toml \
#       --k-kn 5:50:451 --alpha0-deg 50:80:301 --out results
#
# MERGE_DIR is the run's output folder: OUT/NAME for `--out OUT` and the scenario's name.
# Prints the two job ids ("ARRAY MERGE"). Extra sbatch options (partition, account, time
# limit) go in SBATCH_ARGS, e.g. SBATCH_ARGS="--partition=short --time=01:00:00".
set -euo pipefail
if [ $# -lt 4 ]; then
  sed -n '2,13p' "$0" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
shards=$1 merge_dir=$2
shift 2
count=${shards%%\%*}
throttle=
[ "$shards" != "$count" ] && throttle="%${shards#*%}"
case $count in '' | *[!0-9]* | 0)
  echo "submit.sh: SHARDS must be a positive integer (optionally %THROTTLE), got '$shards'" >&2
  exit 2 ;;
esac
# shellcheck disable=SC2086
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array="1-${count}${throttle}" "$here/shard.sbatch" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency="afterok:${array}" --kill-on-invalid-dep=yes \
  "$here/merge.sbatch" "$merge_dir")
merge=${merge%%;*}
echo "$array $merge"
