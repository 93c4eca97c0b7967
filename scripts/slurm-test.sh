#!/usr/bin/env bash
# The Slurm test: brings up a one-node Slurm cluster on this machine (Debian's slurm-wlm and
# munge, installed when missing; munged, slurmctld and slurmd started directly, no systemd,
# with a minimal configuration and all state in a temporary folder), submits a sharded
# `hopsim sweep` and a sharded `hopsim stability` with deploy/slurm/submit.sh (a job array
# and a dependent merge job each), waits for them, and checks that the merged files equal
# those of the unsharded runs byte for byte (cmp). Stops the daemons it started on exit.
#
# Needs root (to install packages and run slurmd). HOPSIM names the binary (default: the
# release build, built when missing). SLURM_TEST_TIMEOUT bounds the wait in seconds (600).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
start=$SECONDS
log() { echo "slurm-test: [$((SECONDS - start)) s] $*"; }

if [ "$(id -u)" != 0 ]; then
  echo "slurm-test: needs root (installs slurm-wlm and munge, runs slurmd)" >&2
  exit 1
fi
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
   ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  log "installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq slurm-wlm munge >/dev/null
fi

hopsim=${HOPSIM:-$repo/target/release/hopsim}
if [ ! -x "$hopsim" ]; then
  log "building hopsim"
  cargo build --release --quiet
fi
hopsim=$(cd "$(dirname "$hopsim")" && pwd)/$(basename "$hopsim")

tmp=$(mktemp -d /tmp/hopsim-slurm.XXXXXX)
chmod 755 "$tmp"
pids=()
cleanup() {
  status=$?
  # Stop what this script started, by pid, then remove its folder.
  for p in "${pids[@]}"; do
    kill "$p" 2>/dev/null || true
  done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do
      kill -0 "$p" 2>/dev/null || break
      sleep 0.1
    done
    kill -9 "$p" 2>/dev/null || true
  done
  if [ "$status" != 0 ]; then
    for f in "$tmp"/log/*.log "$tmp"/work/*.out; do
      [ -f "$f" ] || continue
      echo "----- $f (last lines)"
      tail -n 30 "$f"
    done
  fi
  rm -rf "$tmp"
  exit "$status"
}
trap cleanup EXIT
mkdir -p "$tmp"/{munge,state,spool,log,work,run}
chmod 700 "$tmp/munge"

# munge: its own key, socket and files, so that a munged already running is left alone.
key=$tmp/munge/munge.key
dd if=/dev/urandom of="$key" bs=1024 count=1 status=none
chmod 400 "$key"
socket=$tmp/munge/munge.socket
munged --force --foreground --key-file="$key" --socket="$socket" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/log/munged.log" \
  --seed-file="$tmp/munge/munged.seed" &
pids+=($!)
for _ in $(seq 100); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || { echo "slurm-test: munged did not start" >&2; exit 1; }
munge --socket="$socket" -n | unmunge --socket="$socket" >/dev/null
log "munged up"

# A free pair of ports (the default 6817/6818 may be taken by a real cluster).
port=$((20000 + RANDOM % 20000))
host=$(hostname -s 2>/dev/null || uname -n)
host=${host%%.*}
cpus=$(nproc)
conf=$tmp/slurm.conf
cat >"$conf" <<CONF
ClusterName=hopsimtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$conf

slurmctld -D -i -f "$conf" >"$tmp/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$conf" -N "$host" >"$tmp/log/slurmd.out" 2>&1 &
pids+=($!)
ready=
for _ in $(seq 120); do
  for p in "${pids[@]}"; do
    kill -0 "$p" 2>/dev/null || break 2
  done
  if sinfo -h -o '%T' 2>/dev/null | grep -Eq '^(idle|mixed|allocated)'; then
    ready=1
    break
  fi
  sleep 0.5
done
if [ -z "$ready" ]; then
  echo "slurm-test: the node did not come up:" >&2
  sinfo >&2 || true
  cat "$tmp/log/slurmctld.out" "$tmp/log/slurmd.out" >&2 || true
  exit 1
fi
log "slurmctld and slurmd up ($(sinfo -h -o '%N %T %c CPUs'))"

# The runs: grids whose cell counts do not divide evenly into the shards.
work=$tmp/work
cd "$work"
scenario=$repo/scenarios/seyfarth2002.toml
sweep_args=(sweep "$scenario" --axis leg.k_kn_per_m=10:40:7 --axis leg.alpha0_deg=62:74:5
  --axis start.apex_speed_m_s=4:6:3 --criterion steps --steps 12)
stab_args=(stability "$scenario" --k-kn 10:40:7 --alpha0-deg 60:76:9 --criterion both
  --dynamics all)
export HOPSIM=$hopsim
# Each run in its own folder: a merge job merges every run it finds in its folder.
read -r sweep_array sweep_merge < <("$repo/deploy/slurm/submit.sh" 4%2 "$work/sweep-sharded/seyfarth2002" \
  "${sweep_args[@]}" --out "$work/sweep-sharded")
read -r stab_array stab_merge < <("$repo/deploy/slurm/submit.sh" 3 "$work/stab-sharded/seyfarth2002" \
  "${stab_args[@]}" --out "$work/stab-sharded")
log "submitted: sweep array $sweep_array + merge $sweep_merge, stability array $stab_array + merge $stab_merge"

# Meanwhile, the unsharded runs.
"$hopsim" "${sweep_args[@]}" --out "$work/sweep-whole" --quiet >/dev/null
"$hopsim" "${stab_args[@]}" --out "$work/stab-whole" --quiet >/dev/null

timeout=${SLURM_TEST_TIMEOUT:-600}
jobs="$sweep_array,$sweep_merge,$stab_array,$stab_merge"
waited=0
while [ -n "$(squeue -h -j "$jobs" -o '%i' 2>/dev/null)" ]; do
  if [ "$waited" -ge "$timeout" ]; then
    echo "slurm-test: jobs still queued or running after ${timeout} s:" >&2
    squeue >&2 || true
    exit 1
  fi
  sleep 1
  waited=$((waited + 1))
done
log "all jobs left the queue"
for j in "$sweep_array" "$sweep_merge" "$stab_array" "$stab_merge"; do
  states=$(scontrol -o show job "$j" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sort -u | tr '\n' ' ')
  if [ "$states" != "JobState=COMPLETED " ]; then
    echo "slurm-test: job $j: ${states:-unknown state}" >&2
    exit 1
  fi
done

# The merged files equal the unsharded runs', byte for byte (plots included).
n=0
for run in sweep stab; do
  for f in "$work/$run-whole"/seyfarth2002/*; do
    cmp "$f" "$work/$run-sharded/seyfarth2002/$(basename "$f")"
    n=$((n + 1))
  done
done
[ "$n" -ge 10 ] || { echo "slurm-test: only $n files to compare" >&2; exit 1; }
parts=$(ls "$work"/*-sharded/seyfarth2002/*.part-*-of-*.json | wc -l)
log "ok: $n merged files equal the unsharded runs' (from $parts shard manifests)"
