#!/usr/bin/env bash
# `maif report` on a real single-node Slurm: this test configures and starts munged, slurmctld and slurmd
# (Debian's) in a temporary directory on free ports, submits app/slurm/maif_report_slurm.sh as a 4-shard
# array plus its dependent merge job, waits for both, checks that the merged report equals a local
# unsharded run byte for byte (run_log.json, the wall times, aside), and stops the daemons it started.
#   test_report_slurm.sh MAIF_EXE SOURCE_DIR
# The report is `--quick --only bias,imagine` (4 episodes, one per shard) to keep CI time small.
set -euo pipefail
maif=$1 src=$2
for tool in munged slurmctld slurmd sbatch squeue sinfo scontrol; do
  command -v "$tool" >/dev/null || { echo "test_report_slurm: $tool not installed (.ci/setup installs it)" >&2; exit 1; }
done

t=$(mktemp -d /tmp/maif_slurm_test.XXXXXX)
chmod 0755 "$t"
pids=()
cleanup() {
  local status=$?
  if [ -n "${SLURM_CONF:-}" ]; then scontrol shutdown >/dev/null 2>&1 || true; fi
  for f in "$t/slurmd.pid" "$t/slurmctld.pid" "$t/munge/munged.pid"; do
    [ -f "$f" ] && kill "$(cat "$f")" 2>/dev/null || true
  done
  sleep 1
  for f in "$t/slurmd.pid" "$t/slurmctld.pid" "$t/munge/munged.pid"; do
    [ -f "$f" ] && kill -9 "$(cat "$f")" 2>/dev/null || true
  done
  if [ $status -ne 0 ]; then
    for log in "$t"/*.log "$t"/munge/*.log "$t"/slurm/slurm-*.log; do
      [ -f "$log" ] && { echo "== $log"; tail -n 20 "$log"; }
    done
  fi
  rm -rf "$t"
  exit $status
}
trap cleanup EXIT

# munge: a fresh key, its own socket.
mkdir -m 0700 "$t/munge"
dd if=/dev/urandom of="$t/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$t/munge/munge.key"
munged --force --key-file "$t/munge/munge.key" --socket "$t/munge/munge.socket" --pid-file "$t/munge/munged.pid" \
  --log-file "$t/munge/munged.log" --seed-file "$t/munge/munged.seed"

# Slurm: one node (this machine, 2 CPUs), one partition, no accounting, no cgroups.
port=$((20000 + RANDOM % 20000))
node=$(hostname -s)
mkdir -p "$t/state" "$t/spool"
cat >"$t/slurm.conf" <<EOF
ClusterName=maiftest
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$t/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$t/state
SlurmdSpoolDir=$t/spool
SlurmctldPidFile=$t/slurmctld.pid
SlurmdPidFile=$t/slurmd.pid
SlurmctldLogFile=$t/slurmctld.log
SlurmdLogFile=$t/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
NodeName=$node CPUs=$(nproc) State=UNKNOWN
PartitionName=maiftest Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$t/slurm.conf"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 60); do
  state=$(sinfo -h -n "$node" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 1
done
[ "$state" = idle ] || { echo "test_report_slurm: node not idle after 60 s (state '$state')" >&2; exit 1; }

# The local reference run and the array.
"$maif" report --quick --only bias,imagine --jobs 2 --no-progress --out "$t/local" >/dev/null
submitted=$(bash "$src/app/slurm/maif_report_slurm.sh" --maif "$maif" --out "$t/slurm" --shards 4 --cpus 1 -- \
              --quick --only bias,imagine)
echo "test_report_slurm: submitted $submitted"
merge_id=${submitted##* }
for _ in $(seq 600); do
  [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -o %i)" ] || { echo "test_report_slurm: jobs still queued after 600 s" >&2; squeue >&2; exit 1; }
[ -f "$t/slurm/report/report.html" ] || { echo "test_report_slurm: merge job $merge_id wrote no report" >&2; exit 1; }
for k in 0 1 2 3; do
  [ -f "$t/slurm/shard-$k/manifest.json" ] || { echo "test_report_slurm: shard $k did not run" >&2; exit 1; }
done
diff -r -x run_log.json "$t/local" "$t/slurm/report" >"$t/diff.txt" ||
  { echo "test_report_slurm: merged report differs from the local run:" >&2; head -n 20 "$t/diff.txt" >&2; exit 1; }
echo "test_report_slurm: 4-shard array + merge equals the local run byte for byte ($(find "$t/local" -type f | wc -l) files)"
