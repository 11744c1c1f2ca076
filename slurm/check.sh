#!/usr/bin/env bash
# `cargo xtask slurm-check`: a real Slurm run of a sweep on this machine (opt-in; never run
# by CI or `cargo test`). Needs root and Debian's slurm-wlm and munge packages
# (apt-get install -y slurm-wlm munge).
#
# In a fresh temporary folder it writes a single-node slurm.conf (localhost only, cgroup-free:
# proctrack/linuxproc, task/none, no accounting), starts munged (its own key and socket),
# slurmctld and slurmd as root on 127.0.0.1, submits SWEEP (default
# experiments/sweeps/smoke.toml) as an N-task array (default 3) plus the dependent merge job
# with slurm/submit.sh, waits (at most TIMEOUT s, default 300), runs the same sweep unsharded
# and checks that the merged cells.csv and manifest.json equal it byte for byte. The daemons
# are stopped on exit, whatever happens; the folder is kept on failure (its logs) and removed
# on success unless KEEP=1.
#
#   slurm/check.sh [SWEEP_FILE] [N]       (FURUTA=BINARY skips the cargo build)
set -euo pipefail
if [ $# -gt 2 ]; then
  echo "usage: $0 [SWEEP_FILE] [N]" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
sweep=$(realpath "${1:-$root/experiments/sweeps/smoke.toml}")
n=${2:-3}
timeout=${TIMEOUT:-300}
say() { echo "slurm-check: $*" >&2; }
case $n in
  '' | *[!0-9]* | 0) say "N must be a positive integer, got '$n'"; exit 2 ;;
esac
if [ -z "${FURUTA:-}" ]; then
  # Release, like `cargo xtask` itself (its build already holds experiments' release code).
  say "building furuta (cargo build --release -p experiments --features cli --bin furuta)"
  (cd "$root" && cargo build -q --release -p experiments --features cli --bin furuta)
  FURUTA=${CARGO_TARGET_DIR:-$root/target}/release/furuta
fi
furuta=$(realpath "$FURUTA")
for tool in munged mungekey slurmctld slurmd sbatch scontrol sinfo; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    say "$tool not found: apt-get install -y slurm-wlm munge"
    exit 2
  fi
done
if [ "$(id -u)" != 0 ]; then
  say "needs root (the daemons run as root on localhost)"
  exit 2
fi
free_port() {
  local p
  for p in "$@"; do
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
      echo "$p"
      return
    fi
  done
  return 1
}
ctld_port=$(free_port 16817 26817 36817) || { say "no free port for slurmctld"; exit 1; }
slurmd_port=$(free_port 16818 26818 36818) || { say "no free port for slurmd"; exit 1; }
tmp=$(mktemp -d /tmp/furuta-slurm-check.XXXXXX)
chmod 700 "$tmp"
mkdir -p "$tmp/state" "$tmp/spool" "$tmp/munge" "$tmp/out"
ok=0
cleanup() {
  set +e
  if [ -f "$tmp/slurm.conf" ]; then
    SLURM_CONF=$tmp/slurm.conf scontrol shutdown >/dev/null 2>&1
    for _ in $(seq 50); do
      pgrep -F "$tmp/slurmctld.pid" >/dev/null 2>&1 || pgrep -F "$tmp/slurmd.pid" >/dev/null 2>&1 || break
      sleep 0.2
    done
  fi
  for pid in "$tmp/slurmd.pid" "$tmp/slurmctld.pid" "$tmp/munge/munged.pid"; do
    [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null
  done
  if [ $ok = 1 ] && [ "${KEEP:-0}" != 1 ]; then
    rm -rf "$tmp"
  else
    say "kept $tmp (logs: slurmctld.log, slurmd.log, munge/munged.log, out/*.out)"
  fi
}
trap cleanup EXIT
say "folder $tmp; slurmctld on 127.0.0.1:$ctld_port, slurmd on 127.0.0.1:$slurmd_port"

# munge: its own key, socket, pid and log in the temporary folder.
mungekey --create --keyfile="$tmp/munge/munge.key" --force
chmod 600 "$tmp/munge/munge.key"
munged --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/munge.socket" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munge/munged.log" \
  --seed-file="$tmp/munge/munged.seed" --force
say "munged started (pid $(cat "$tmp/munge/munged.pid"))"

cpus=$(nproc)
cat > "$tmp/slurm.conf" <<CONF
# Written by slurm/check.sh: one node, localhost only, no cgroups, no accounting.
ClusterName=furutacheck
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=600
MailProg=/bin/true
NodeName=localhost NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=$cpus State=UNKNOWN
PartitionName=check Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$tmp/slurm.conf
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF" -N localhost
say "slurmctld and slurmd started"
deadline=$((SECONDS + timeout))
until sinfo -h -N -o '%T' 2>/dev/null | grep -Eq '^(idle|mixed|allocated)'; do
  if [ $SECONDS -ge $deadline ]; then
    say "the node did not come up within ${timeout} s"
    sinfo -N 2>&1 | sed 's/^/  /' >&2 || true
    exit 1
  fi
  sleep 1
done
say "node up: $(sinfo -h -N -o '%N %T %c CPUs')"

start=$SECONDS
submitted=$(FURUTA=$furuta "$here/submit.sh" "$sweep" "$tmp/out" "$n")
say "$submitted"
merge_job=$(echo "$submitted" | sed -n 's/.*merge job \([0-9]*\).*/\1/p')
while :; do
  state=$(scontrol show job "$merge_job" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1)
  case $state in
    COMPLETED) break ;;
    FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | DEADLINE | BOOT_FAIL)
      say "merge job $merge_job ended $state"
      scontrol show job 2>&1 | grep -E 'JobId|JobState|ExitCode' | sed 's/^/  /' >&2 || true
      exit 1 ;;
  esac
  if [ $SECONDS -ge $deadline ]; then
    say "timed out after ${timeout} s (merge job $merge_job: ${state:-unknown})"
    squeue 2>&1 | sed 's/^/  /' >&2 || true
    exit 1
  fi
  sleep 1
done
say "array and merge completed in $((SECONDS - start)) s"
for k in $(seq "$n"); do
  say "shard $k: $(grep -h 'cells done' "$tmp/out"/furuta-sweep-*_"$k".out || echo '?')"
done
"$furuta" sweep run "$sweep" --out "$tmp/unsharded" --quiet >/dev/null
for f in cells.csv manifest.json; do
  if ! cmp "$tmp/out/merged/$f" "$tmp/unsharded/$f"; then
    say "merged $f differs from the unsharded run"
    exit 1
  fi
done
cells=$(($(wc -l < "$tmp/unsharded/cells.csv") - 1))
say "OK: merged cells.csv and manifest.json ($cells cells, $n shards) equal the unsharded run byte for byte"
ok=1
