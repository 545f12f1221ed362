#!/usr/bin/env bash
# A real Slurm to test the sharded sweep against: brings up a one-node Slurm
# cluster on this machine (Debian's slurm-wlm and munge; slurmctld and slurmd
# on localhost, as root, every file under one scratch directory), submits a
# small sweep with scripts/slurm/submit.sh (a job array of shards and the
# merge job after it), waits, and compares the merged tables with the same
# sweep in one process, byte for byte. Tears the cluster down at the end,
# whatever happened.
# Usage: scripts/slurm/local-cluster-test.sh [SHARDS]   (default 3; needs root)
set -euo pipefail
shards=${1:-3}
cd "$(dirname "$0")/../.."
root=$PWD
[ "$(id -u)" = 0 ] || { echo "$0: run as root (it starts Slurm's daemons)" >&2; exit 2; }
if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
  apt-get update -q > /dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge > /dev/null
fi
cargo build --release -q -p runner
runner=$root/target/release/runner

work=$(mktemp -d /tmp/shrec10-slurm.XXXXXX)
host=$(hostname -s)
cpus=$(nproc)
memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
mkdir -p "$work"/{state,spool,munge,run}
teardown() {
  set +e
  for pidfile in "$work"/run/slurmd.pid "$work"/run/slurmctld.pid "$work"/run/munged.pid; do
    [ -f "$pidfile" ] && kill "$(cat "$pidfile")" 2> /dev/null
  done
  sleep 1
  pkill -f "$work" 2> /dev/null
  rm -rf "$work"
}
trap teardown EXIT

# munge with its own key, socket and pid file.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
socket=$work/run/munge.socket
munged --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/run/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munge.seed"

cat > "$work/slurm.conf" <<CONF
ClusterName=shrec10test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=26817
SlurmdPort=26818
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld
slurmd
for _ in $(seq 60); do
  sinfo -h -o %T 2> /dev/null | grep -qE '^(idle|mixed|allocated)' && break
  sleep 1
done
sinfo

# The sweep: two creatures, three classes at strengths 1-2, three methods.
data=$work/data
for shape in 1:biped 2:quadruped; do
  "$runner" generate --creature "${shape#*:}" --vertices 2000 --id "${shape%%:*}" --out "$data" > /dev/null
done
options=(--data "$data" --classes isometry,noise,holes --strengths 1,2 --methods sm1,lb2,fm)
start=$(date +%s)
ids=$(RUNNER=$runner scripts/slurm/submit.sh "$shards" "$work/slurm-results" "${options[@]}" -- --cpus-per-task=1 --mem=1G)
echo "submitted: $ids"
for _ in $(seq 900); do
  [ -z "$(squeue -h -o %i)" ] && break
  sleep 2
done
echo "the cluster's jobs took $(( $(date +%s) - start )) s"
cat "$work"/slurm-results/logs/*.out
"$runner" "${options[@]}" --quiet --out "$work/one-process"
status=0
for t in tables.md tables.csv tables.tex tables.json; do
  if cmp -s "$work/slurm-results/$t" "$work/one-process/$t"; then
    echo "$t: the same as the one-process sweep"
  else
    echo "$t: differs from the one-process sweep" >&2
    status=1
  fi
done
[ -f "$work/slurm-results/report.html" ] || { echo "no report" >&2; status=1; }
if [ $status -ne 0 ]; then tail -20 "$work"/slurmctld.log "$work"/slurmd.log >&2; fi
[ $status -eq 0 ] && echo "local cluster test: passed ($shards shards)"
exit $status
